//! The formatter's round trip on random programs: a random syntax tree
//! (of the shapes the parser makes) is printed in the canonical layout,
//! parsed back to the same tree (spans aside), and formatting the printed
//! text changes nothing.

use std::rc::Rc;

use proptest::prelude::*;
use rsx::ast::*;
use rsx::source::{FileId, Span};

fn sp() -> Span {
    Span::default()
}

fn ex(kind: ExprKind) -> Expr {
    Expr { kind, span: sp() }
}

fn st(kind: StmtKind) -> Stmt {
    Stmt { kind, span: sp() }
}

fn id(name: &str) -> Ident {
    Ident {
        name: name.to_string(),
        span: sp(),
    }
}

fn name() -> impl Strategy<Value = String> {
    prop::sample::select(vec!["a", "b", "speed", "x1", "_t", "nod"]).prop_map(str::to_string)
}

/// Field names may be keywords.
fn field() -> impl Strategy<Value = String> {
    prop::sample::select(vec!["x", "end", "if", "to", "move", "len"]).prop_map(str::to_string)
}

fn string() -> impl Strategy<Value = String> {
    "[a-z \"\\\\\n\t\r\u{0}\u{1}#;:é😀]{0,6}"
}

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        Just(0.5),
        Just(-2.25),
        Just(1e300),
        Just(-0.0),
    ]
}

fn leaf() -> impl Strategy<Value = Expr> {
    prop_oneof![
        Just(ex(ExprKind::Nil)),
        any::<bool>().prop_map(|b| ex(ExprKind::Bool(b))),
        any::<i64>().prop_map(|n| ex(ExprKind::Int(n))),
        (0i64..100).prop_map(|n| ex(ExprKind::Int(n))),
        Just(ex(ExprKind::Int(i64::MIN))),
        float().prop_map(|x| ex(ExprKind::Float(x))),
        string().prop_map(|s| ex(ExprKind::Str(s))),
        name().prop_map(|n| ex(ExprKind::Name(n))),
    ]
}

fn binop() -> impl Strategy<Value = BinOp> {
    prop::sample::select(vec![
        BinOp::Add,
        BinOp::Sub,
        BinOp::Mul,
        BinOp::Div,
        BinOp::FloorDiv,
        BinOp::Mod,
        BinOp::Eq,
        BinOp::Ne,
        BinOp::Lt,
        BinOp::Le,
        BinOp::Gt,
        BinOp::Ge,
        BinOp::And,
        BinOp::Or,
    ])
}

/// A minus before a number literal is part of it: the parser never makes
/// `-` of an int (but the smallest) or of a float.
fn negatable(e: &Expr) -> bool {
    match e.kind {
        ExprKind::Int(n) => n == i64::MIN,
        ExprKind::Float(_) => false,
        _ => true,
    }
}

fn expr_with(stmts: BoxedStrategy<Vec<Stmt>>) -> impl Strategy<Value = Expr> {
    leaf().prop_recursive(3, 24, 4, move |inner| {
        let kv = (inner.clone(), inner.clone());
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(|xs| ex(ExprKind::List(xs))),
            prop::collection::vec(kv, 0..3).prop_map(|kvs| ex(ExprKind::Map(kvs))),
            inner
                .clone()
                .prop_map(|x| ex(ExprKind::Unary(UnOp::Not, Box::new(x)))),
            inner
                .clone()
                .prop_filter("a literal takes its minus", negatable)
                .prop_map(|x| ex(ExprKind::Unary(UnOp::Neg, Box::new(x)))),
            (binop(), inner.clone(), inner.clone()).prop_map(|(op, a, b)| ex(ExprKind::Binary(
                op,
                Box::new(a),
                Box::new(b)
            ))),
            (inner.clone(), prop::collection::vec(inner.clone(), 0..3))
                .prop_map(|(f, args)| ex(ExprKind::Call(Box::new(f), args))),
            (inner.clone(), inner.clone()).prop_map(|(a, i)| ex(ExprKind::Index(Box::new(a), Box::new(i)))),
            (inner.clone(), field()).prop_map(|(a, f)| ex(ExprKind::Field(Box::new(a), id(&f)))),
            (prop::collection::vec(name(), 0..3), stmts.clone()).prop_map(|(ps, body)| ex(ExprKind::Func(
                Rc::new(FuncDef {
                    name: None,
                    params: ps.iter().map(|p| id(p)).collect(),
                    body,
                    span: sp(),
                })
            ))),
        ]
    })
}

/// How tightly an expression's printed form holds (as the printer sees it).
fn lvl(e: &Expr) -> u8 {
    match &e.kind {
        ExprKind::Binary(op, ..) => prec(*op),
        ExprKind::Unary(UnOp::Not, _) => 3,
        ExprKind::Unary(UnOp::Neg, _) => 7,
        ExprKind::Int(n) if *n < 0 => 7,
        ExprKind::Float(x) if x.is_sign_negative() => 7,
        _ => 8,
    }
}

/// Whether the printed form of `e` starts with `(` or `[`: after a servo
/// list that would read as a call or an index of its last servo.
fn starts_with_bracket(e: &Expr) -> bool {
    let mut cur = e;
    loop {
        match &cur.kind {
            ExprKind::List(_) => return true,
            // A looser operand on the left gets parentheses.
            ExprKind::Binary(op, l, _) => {
                if lvl(l) < prec(*op) {
                    return true;
                }
                cur = l;
            }
            ExprKind::Call(f, _) | ExprKind::Index(f, _) | ExprKind::Field(f, _) => {
                if lvl(f) < 8 {
                    return true;
                }
                cur = f;
            }
            _ => return false,
        }
    }
}

fn prec(op: BinOp) -> u8 {
    match op {
        BinOp::Or => 1,
        BinOp::And => 2,
        BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => 4,
        BinOp::Add | BinOp::Sub => 5,
        _ => 6,
    }
}

/// A repeat count: it must start with a value (`nod 2`, `nod x + 1`,
/// `nod -2`), not with a bracket or an operator.
fn count(e: BoxedStrategy<Expr>) -> impl Strategy<Value = Expr> {
    let start = prop_oneof![
        any::<i64>().prop_map(|n| ex(ExprKind::Int(n))),
        (0.0f64..1e9).prop_map(|x| ex(ExprKind::Float(x))),
        string().prop_map(|s| ex(ExprKind::Str(s))),
        name().prop_map(|n| ex(ExprKind::Name(n))),
        any::<bool>().prop_map(|b| ex(ExprKind::Bool(b))),
    ];
    prop_oneof![
        start.clone(),
        (
            start,
            prop::sample::select(vec![BinOp::Add, BinOp::Mul, BinOp::Or]),
            e
        )
            .prop_map(|(a, op, b)| ex(ExprKind::Binary(op, Box::new(a), Box::new(b)))),
    ]
}

fn servos(e: BoxedStrategy<Expr>) -> impl Strategy<Value = ServoList> {
    prop_oneof![
        Just(ServoList::All(sp())),
        prop::collection::vec(e, 1..3).prop_map(ServoList::List),
    ]
}

fn robot(e: BoxedStrategy<Expr>) -> impl Strategy<Value = RobotStmt> {
    let value = e
        .clone()
        .prop_filter("not a bracket after a servo list", |v| !starts_with_bracket(v));
    let pos = prop_oneof![
        prop::sample::select(vec![PosWord::Minpos, PosWord::Maxpos, PosWord::Initpos]).prop_map(Ok),
        e.clone().prop_map(Err),
    ];
    let group = (servos(e.clone()), any::<bool>(), pos).prop_map(|(servos, by, value)| MoveGroup {
        servos,
        target: match value {
            Ok(w) => Target::Word(w, WordAt { span: sp(), by }),
            Err(v) if by => Target::By(v),
            Err(v) => Target::To(v),
        },
        at: sp(),
    });
    let prop_cmd = prop::sample::select(vec![
        PropCmd::Maxspd,
        PropCmd::Accel,
        PropCmd::Decel,
        PropCmd::Accdec,
        PropCmd::Minpos,
        PropCmd::Maxpos,
        PropCmd::Initpos,
        PropCmd::P0pos,
    ]);
    let setting = prop_oneof![
        Just(Setting::Default(sp())),
        value.clone().prop_map(Setting::Value)
    ];
    prop_oneof![
        (any::<bool>(), prop::collection::vec(group, 1..4))
            .prop_map(|(jump, groups)| RobotStmt::Move { jump, groups }),
        (prop_cmd, servos(e.clone()), setting).prop_map(|(prop, servos, value)| RobotStmt::Prop {
            prop,
            servos,
            value
        }),
        (
            prop::sample::select(vec![SwitchCmd::Invert, SwitchCmd::Power, SwitchCmd::Digout]),
            servos(e.clone()),
            value
        )
            .prop_map(|(cmd, list, value)| RobotStmt::Switch { cmd, list, value }),
        e.prop_map(RobotStmt::Wait),
        Just(RobotStmt::Restart),
    ]
}

fn target(e: BoxedStrategy<Expr>) -> impl Strategy<Value = Expr> {
    prop_oneof![
        name().prop_map(|n| ex(ExprKind::Name(n))),
        (e.clone(), e.clone()).prop_map(|(a, i)| ex(ExprKind::Index(Box::new(a), Box::new(i)))),
        (e, field()).prop_map(|(a, f)| ex(ExprKind::Field(Box::new(a), id(&f)))),
    ]
}

/// An expression statement: a bare name is a `Bare` statement instead.
fn not_a_name(e: &Expr) -> bool {
    !matches!(e.kind, ExprKind::Name(_))
}

fn simple_stmt(e: BoxedStrategy<Expr>) -> impl Strategy<Value = Stmt> {
    prop_oneof![
        e.clone()
            .prop_filter("a name is a bare statement", not_a_name)
            .prop_map(|x| st(StmtKind::Expr(x))),
        (name(), prop::option::of(e.clone())).prop_map(|(n, value)| st(StmtKind::Let {
            name: id(&n),
            value,
            constant: false
        })),
        (name(), e.clone()).prop_map(|(n, v)| st(StmtKind::Let {
            name: id(&n),
            value: Some(v),
            constant: true
        })),
        (target(e.clone()), e.clone()).prop_map(|(target, value)| st(StmtKind::Assign { target, value })),
        Just(st(StmtKind::Break)),
        Just(st(StmtKind::Continue)),
        prop::option::of(e.clone()).prop_map(|x| st(StmtKind::Return(x))),
        name().prop_map(|n| st(StmtKind::Import(ImportTarget::Module(id(&n))))),
        string().prop_map(|s| st(StmtKind::Import(ImportTarget::File(s, sp())))),
        (name(), prop::option::of(count(e.clone())))
            .prop_map(|(n, count)| st(StmtKind::Bare { name: id(&n), count })),
        robot(e).prop_map(|r| st(StmtKind::Robot(r))),
        Just(st(StmtKind::Pause)),
    ]
}

fn block_stmt(e: BoxedStrategy<Expr>, body: BoxedStrategy<Vec<Stmt>>) -> impl Strategy<Value = Stmt> {
    prop_oneof![
        (
            prop::collection::vec((e.clone(), body.clone()), 1..3),
            prop::option::of(body.clone())
        )
            .prop_map(|(arms, otherwise)| st(StmtKind::If { arms, otherwise })),
        (e.clone(), body.clone()).prop_map(|(cond, body)| st(StmtKind::While { cond, body })),
        (
            name(),
            e.clone(),
            e.clone(),
            prop::option::of(e.clone()),
            body.clone()
        )
            .prop_map(|(v, from, to, step, body)| st(StmtKind::ForRange {
                var: id(&v),
                from,
                to,
                step,
                body
            })),
        (name(), e, body.clone()).prop_map(|(v, iter, body)| st(StmtKind::ForIn {
            var: id(&v),
            iter,
            body
        })),
        (name(), prop::collection::vec(name(), 0..3), body.clone()).prop_map(|(n, ps, body)| st(
            StmtKind::Func(Rc::new(FuncDef {
                name: Some(id(&n)),
                params: ps.iter().map(|p| id(p)).collect(),
                body,
                span: sp(),
            }))
        )),
        (name(), body.clone()).prop_map(|(n, body)| st(StmtKind::Macro(Rc::new(MacroDef {
            name: id(&n),
            body,
            span: sp()
        })))),
        (body.clone(), prop::option::of(name()), body).prop_map(|(body, var, handler)| st(StmtKind::Try {
            body,
            var: var.map(|v| id(&v)),
            handler
        })),
    ]
}

fn program() -> impl Strategy<Value = Vec<Stmt>> {
    // Bodies of functions in expressions: simple statements over leaves.
    let leaf_body = prop::collection::vec(simple_stmt(leaf().boxed()), 0..3).boxed();
    let e = expr_with(leaf_body).boxed();
    let simple_body = prop::collection::vec(simple_stmt(e.clone()), 0..3).boxed();
    let nested = prop::collection::vec(
        prop_oneof![3 => simple_stmt(e.clone()), 1 => block_stmt(e.clone(), simple_body)],
        0..3,
    )
    .boxed();
    prop::collection::vec(
        prop_oneof![2 => simple_stmt(e.clone()), 1 => block_stmt(e, nested)],
        0..5,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn printed_trees_parse_back_and_format_to_themselves(block in program()) {
        let text = rsx::fmt::print_tree(&block);
        let parsed = rsx::parser::parse(&text, FileId(0));
        prop_assert!(parsed.diags.is_empty(), "{:?}\n{}", parsed.diags, text);
        let want = rsx::fmt::shape::shape(&block, None);
        let got = rsx::fmt::shape::shape(&parsed.block, None);
        prop_assert_eq!(got, want, "\n{}", text);
        let again = rsx::fmt::format_source(&text, rsx::fmt::Kind::Rsx);
        prop_assert_eq!(again.as_deref(), Ok(text.as_str()));
    }
}
