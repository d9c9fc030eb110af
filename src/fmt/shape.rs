//! The shape of a syntax tree: the tree without its spans, as a flat list
//! of nodes in prefix order (each with its number of children, so two
//! lists are equal exactly when the trees are). The formatter compares
//! the shape of what it read with the shape of what it wrote: equal
//! shapes mean the same program. Built with an explicit stack, since a
//! flat chain of a million terms is a tree a million levels deep.
//!
//! Given the text, the shape also holds the two things the resolver reads
//! from it: names as spelled (diagnostics quote them so) and whether a
//! repeat count was written with a `+` (`x +1`, with `x` a variable, is an
//! addition; `x 1` is an error).

use crate::ast::{
    Block, Expr, ExprKind, Ident, ImportTarget, MoveGroup, RobotStmt, ServoList, Setting, Stmt, StmtKind,
    Target,
};
use crate::source::Span;

enum Node<'a> {
    Block(&'a [Stmt]),
    Stmt(&'a Stmt),
    Expr(&'a Expr),
    OptExpr(Option<&'a Expr>),
    Servos(&'a ServoList),
    Group(&'a MoveGroup),
}

/// The shape of `block`; with `text` (the text it was parsed from), names
/// as spelled and signed counts too.
pub fn shape(block: &Block, text: Option<&str>) -> Vec<String> {
    let t = Text(text);
    let mut out = Vec::new();
    let mut stack = vec![Node::Block(block)];
    while let Some(node) = stack.pop() {
        // Children are pushed in reverse so they come out in order.
        let mut kids: Vec<Node> = Vec::new();
        let tag = match node {
            Node::Block(stmts) => {
                kids.extend(stmts.iter().map(Node::Stmt));
                format!("block {}", stmts.len())
            }
            Node::OptExpr(e) => match e {
                Some(e) => {
                    kids.push(Node::Expr(e));
                    "some".to_string()
                }
                None => "none".to_string(),
            },
            Node::Servos(ServoList::All(_)) => "all".to_string(),
            Node::Servos(ServoList::List(xs)) => {
                kids.extend(xs.iter().map(Node::Expr));
                format!("servos {}", xs.len())
            }
            Node::Group(g) => {
                kids.push(Node::Servos(&g.servos));
                match &g.target {
                    Target::Word(w, at) => format!("group {} {}", at.by, w.text()),
                    Target::To(e) | Target::By(e) => {
                        kids.push(Node::Expr(e));
                        format!("group {} expr", g.target.relative())
                    }
                }
            }
            Node::Stmt(s) => stmt(s, &t, &mut kids),
            Node::Expr(e) => expr(e, &t, &mut kids),
        };
        out.push(tag);
        stack.extend(kids.into_iter().rev());
    }
    out
}

/// The text a tree came from, if known.
struct Text<'s>(Option<&'s str>);

impl Text<'_> {
    fn at(&self, span: Span) -> &str {
        self.0.and_then(|t| t.get(span.range())).unwrap_or("")
    }

    /// A name as the resolver quotes it.
    fn spelled<'n>(&'n self, name: &'n str, span: Span) -> &'n str {
        let s = self.at(span);
        if s.eq_ignore_ascii_case(name) {
            s
        } else {
            name
        }
    }

    fn id<'n>(&'n self, id: &'n Ident) -> &'n str {
        self.spelled(&id.name, id.span)
    }
}

fn stmt<'a>(s: &'a Stmt, t: &Text, kids: &mut Vec<Node<'a>>) -> String {
    match &s.kind {
        StmtKind::Expr(e) => {
            kids.push(Node::Expr(e));
            "expr".into()
        }
        StmtKind::Let {
            name,
            value,
            constant,
        } => {
            kids.push(Node::OptExpr(value.as_ref()));
            format!("let {} {constant}", t.id(name))
        }
        StmtKind::Assign { target, value } => {
            kids.push(Node::Expr(target));
            kids.push(Node::Expr(value));
            "assign".into()
        }
        StmtKind::If { arms, otherwise } => {
            for (c, b) in arms {
                kids.push(Node::Expr(c));
                kids.push(Node::Block(b));
            }
            if let Some(b) = otherwise {
                kids.push(Node::Block(b));
            }
            format!("if {} {}", arms.len(), otherwise.is_some())
        }
        StmtKind::While { cond, body } => {
            kids.push(Node::Expr(cond));
            kids.push(Node::Block(body));
            "while".into()
        }
        StmtKind::ForRange {
            var,
            from,
            to,
            step,
            body,
        } => {
            kids.push(Node::Expr(from));
            kids.push(Node::Expr(to));
            kids.push(Node::OptExpr(step.as_ref()));
            kids.push(Node::Block(body));
            format!("for {} =", t.id(var))
        }
        StmtKind::ForIn { var, iter, body } => {
            kids.push(Node::Expr(iter));
            kids.push(Node::Block(body));
            format!("for {} in", t.id(var))
        }
        StmtKind::Break => "break".into(),
        StmtKind::Continue => "continue".into(),
        StmtKind::Return(e) => {
            kids.push(Node::OptExpr(e.as_ref()));
            "return".into()
        }
        StmtKind::Func(f) => {
            kids.push(Node::Block(&f.body));
            let params: Vec<&str> = f.params.iter().map(|p| t.id(p)).collect();
            let name = f.name.as_ref().map_or("", |n| t.id(n));
            format!("func {name} ({})", params.join(","))
        }
        StmtKind::Macro(m) => {
            kids.push(Node::Block(&m.body));
            format!("macro {}", t.id(&m.name))
        }
        StmtKind::Import(ImportTarget::Module(m)) => format!("import module {}", t.id(m)),
        StmtKind::Import(ImportTarget::File(f, _)) => format!("import file {f:?}"),
        StmtKind::Try { body, var, handler } => {
            kids.push(Node::Block(body));
            kids.push(Node::Block(handler));
            format!("try {:?}", var.as_ref().map(|v| t.id(v)))
        }
        StmtKind::Bare { name, count } => {
            kids.push(Node::OptExpr(count.as_ref()));
            let plus = count
                .as_ref()
                .is_some_and(|c| matches!(c.kind, ExprKind::Int(_)) && t.at(c.span).starts_with('+'));
            format!("bare {} {plus}", t.id(name))
        }
        StmtKind::Robot(r) => match r {
            RobotStmt::Move { jump, groups } => {
                kids.extend(groups.iter().map(Node::Group));
                format!("move {jump} {}", groups.len())
            }
            RobotStmt::Prop { prop, servos, value } => {
                kids.push(Node::Servos(servos));
                match value {
                    Setting::Default(_) => format!("prop {} default", prop.text()),
                    Setting::Value(e) => {
                        kids.push(Node::Expr(e));
                        format!("prop {} expr", prop.text())
                    }
                }
            }
            RobotStmt::Switch { cmd, list, value } => {
                kids.push(Node::Servos(list));
                kids.push(Node::Expr(value));
                format!("switch {}", cmd.text())
            }
            RobotStmt::Wait(e) => {
                kids.push(Node::Expr(e));
                "wait".into()
            }
            RobotStmt::Restart => "restart".into(),
        },
        StmtKind::Pause => "pause".into(),
        StmtKind::Error => "error".into(),
    }
}

fn expr<'a>(e: &'a Expr, t: &Text, kids: &mut Vec<Node<'a>>) -> String {
    match &e.kind {
        ExprKind::Nil => "nil".into(),
        ExprKind::Bool(b) => format!("bool {b}"),
        ExprKind::Int(n) => format!("int {n}"),
        // The bits: -0.0 and 0.0 are different literals.
        ExprKind::Float(x) => format!("float {:x}", x.to_bits()),
        ExprKind::Str(s) => format!("str {s:?}"),
        ExprKind::Name(n) => format!("name {}", t.spelled(n, e.span)),
        ExprKind::List(xs) => {
            kids.extend(xs.iter().map(Node::Expr));
            format!("list {}", xs.len())
        }
        ExprKind::Map(kvs) => {
            for (k, v) in kvs {
                kids.push(Node::Expr(k));
                kids.push(Node::Expr(v));
            }
            format!("map {}", kvs.len())
        }
        ExprKind::Unary(op, x) => {
            kids.push(Node::Expr(x));
            format!("unary {op:?}")
        }
        ExprKind::Binary(op, a, b) => {
            kids.push(Node::Expr(a));
            kids.push(Node::Expr(b));
            format!("binary {op:?}")
        }
        ExprKind::Call(f, args) => {
            kids.push(Node::Expr(f));
            kids.extend(args.iter().map(Node::Expr));
            format!("call {}", args.len())
        }
        ExprKind::Index(a, i) => {
            kids.push(Node::Expr(a));
            kids.push(Node::Expr(i));
            "index".into()
        }
        ExprKind::Field(a, f) => {
            kids.push(Node::Expr(a));
            format!("field {}", t.id(f))
        }
        ExprKind::Func(f) => {
            kids.push(Node::Block(&f.body));
            let params: Vec<&str> = f.params.iter().map(|p| t.id(p)).collect();
            format!("lambda ({})", params.join(","))
        }
        ExprKind::Error => "error".into(),
    }
}
