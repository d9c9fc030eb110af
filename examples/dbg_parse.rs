fn main() {
    let src = std::env::args().nth(1).unwrap();
    let p = rsx::parser::parse(&src, rsx::source::FileId(0));
    let mut m = rsx::source::SourceMap::new();
    m.add("t.rsx", None, src.as_str());
    print!("{}", rsx::diag::render_to_string(&m, &p.diags));
    println!("{:#?}", p.block);
}
