//! `not` as a value (`print(not x)`, `let b = not a`), which the VM runs
//! as its own instruction: in a condition, `not` only turns a jump round,
//! so the operators' differential test (`vm::differential_tests`), whose
//! `not` is in an `if`, does not run it. Every kind of value, truthy and
//! not, in a register and from a global.

#[test]
fn not_gives_the_opposite_of_a_values_truth() {
    let values = [
        ("nil", "true"),
        ("false", "true"),
        ("true", "false"),
        ("0", "true"),
        ("7", "false"),
        ("0.0", "true"),
        ("-2.5", "false"),
        ("\"\"", "true"),
        ("\"a\"", "false"),
        ("[]", "true"),
        ("[0]", "false"),
        ("{}", "true"),
        ("{\"k\": 1}", "false"),
    ];
    let mut text = String::from("let g = nil\nfunc f(a)\n  let b = not a\n  return b\nend\n");
    for (v, _) in values {
        text.push_str(&format!("g = {v}\nprint(f({v}), not g, not not g)\n"));
    }
    let (code, out, err) = crate::run::run_captured("not.rsx", text);
    assert_eq!(code, 0, "{err}");
    let want: String = values
        .iter()
        .map(|(_, not)| {
            let again = if *not == "true" { "false" } else { "true" };
            format!("{not} {not} {again}\n")
        })
        .collect();
    assert_eq!(out, want);
}
