//! The formatter's rules, one by one.

use super::{format_source, Kind};

fn fmt(src: &str) -> String {
    match format_source(src, Kind::Rsx) {
        Ok(s) => s,
        Err(d) => panic!("does not format: {d:?}\n{src}"),
    }
}

#[test]
fn spaces_and_indentation() {
    assert_eq!(
        fmt("let  x=1+2*3\nif x>1 then print( x ,2) end"),
        "let x = 1 + 2 * 3\nif x > 1 then\n  print(x, 2)\nend\n"
    );
}
