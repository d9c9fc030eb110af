//! The chumsky combinators of the grammar (see `grammar/rsx.ebnf`).

use std::cell::Cell;
use std::rc::Rc;

use chumsky::input::{MappedInput, Stream, ValueInput};
use chumsky::prelude::*;

use crate::ast::*;
use crate::lexer::Token;
use crate::source::{FileId, Span};
use crate::vocab::words::Verb;

type Extra<'t> = extra::Err<Rich<'t, Token, SimpleSpan>>;

/// The tokens of one parse, owned by the input: a parser for them borrows
/// nothing, so one parser serves every parse of its thread.
pub type Tokens = MappedInput<'static, Token, SimpleSpan, Stream<std::vec::IntoIter<(Token, SimpleSpan)>>>;

thread_local! {
    /// The file the running parse reads (the spans it makes name it).
    static FILE: Cell<FileId> = Cell::new(FileId::default());
    /// The grammar, built once per thread. Its recursive rules refer to
    /// each other through chumsky's reference-counted `Recursive` (a cycle
    /// that is never freed: chumsky issue #486), so a parser built for each
    /// parse left about 19 KB behind every time (a REPL line, an editor's
    /// keystroke in the language server). Built once, it is one parser a
    /// thread, kept for the thread's life.
    static PROGRAM: Boxed<'static, 'static, Tokens, Block, Extra<'static>> = program().boxed();
}

/// Parses `tokens` of `file`, with this thread's parser.
pub fn parse_program(
    tokens: Vec<(Token, SimpleSpan)>,
    eoi: SimpleSpan,
    file: FileId,
) -> (Option<Block>, Vec<Rich<'static, Token, SimpleSpan>>) {
    FILE.with(|f| f.set(file));
    let input: Tokens = Stream::from_iter(tokens).map(eoi, |(t, s)| (t, s));
    PROGRAM.with(|p| p.parse(input).into_output_errors())
}

/// Separates a custom error's message from its hint.
pub const HINT: &str = "\nhint: ";

/// The labels of what the parser expected that the error hints look for
/// (chumsky's `Rich` errors carry a label only as its text: one constant
/// for the grammar that labels and the hint that looks, so they cannot
/// drift apart).
pub mod label {
    pub const NAME: &str = "a name";
    pub const FIELD_NAME: &str = "a field name";
    pub const EXPRESSION: &str = "an expression";
    pub const MOVE_TYPE: &str = "`to` or `by` (Rascal: \"Move type required: to, by.\")";
}

/// Tokens a statement may never swallow one by one while recovering from an
/// error: separators and the words that close or continue a block (and
/// opening brackets, which are skipped as a whole group).
const STOP: [Token; 9] = [
    Token::Newline,
    Token::Semi,
    Token::End,
    Token::Else,
    Token::Elseif,
    Token::Catch,
    Token::LParen,
    Token::LBracket,
    Token::LBrace,
];

pub fn program<'t, I>() -> impl Parser<'t, I, Block, Extra<'t>>
where
    I: ValueInput<'t, Token = Token, Span = SimpleSpan>,
{
    let sp = move |s: SimpleSpan| Span::new(FILE.with(Cell::get), s.start, s.end);

    let sep = select! { Token::Newline => (), Token::Semi => () }.labelled("end of statement");

    let ident = select! { Token::Ident(name) => name }
        .map_with(move |name, e| Ident {
            name,
            span: sp(e.span()),
        })
        .labelled(label::NAME);

    // After `.` or as a map key, keywords are names too (`m.to`, `{end: 1}`).
    // (A filter, so that anything else is reported as the token it is.)
    let field_name = any()
        .filter(|t: &Token| matches!(t, Token::Ident(_)) || t.keyword_text().is_some())
        .map_with(move |t: Token, e| {
            let name = match t {
                Token::Ident(n) => n,
                other => other.keyword_text().unwrap_or_default().to_string(),
            };
            Ident {
                name,
                span: sp(e.span()),
            }
        })
        .labelled(label::FIELD_NAME);

    let mut stmt = Recursive::<chumsky::recursive::Indirect<'t, '_, I, Stmt, Extra<'t>>>::declare();
    let mut expr = Recursive::<chumsky::recursive::Indirect<'t, '_, I, Expr, Extra<'t>>>::declare();
    let mut primary = Recursive::<chumsky::recursive::Indirect<'t, '_, I, Expr, Extra<'t>>>::declare();

    // Skipping text while recovering from an error: a bracketed group is
    // skipped whole, to its closing bracket, or to the end of its line
    // where it was left open (the layout keeps a line end inside brackets
    // only there), or to the end of the text. A block inside it (a
    // `func ... end` passed as an argument) is skipped whole too: its lines
    // do end.
    let mut group = Recursive::<chumsky::recursive::Indirect<'t, '_, I, (), Extra<'t>>>::declare();
    let mut block_skip = Recursive::<chumsky::recursive::Indirect<'t, '_, I, (), Extra<'t>>>::declare();
    let opening = select! { Token::LParen => (), Token::LBracket => (), Token::LBrace => () };
    let closing = select! { Token::RParen => (), Token::RBracket => (), Token::RBrace => () };
    let block_word = any().filter(|t: &Token| t.opens_block()).ignored();
    block_skip.define(
        block_word
            .then(choice((block_skip.clone(), group.clone(), none_of([Token::End]).ignored())).repeated())
            .then(just(Token::End).ignored().or(end()))
            .ignored(),
    );
    group.define(
        opening
            .then(
                choice((
                    group.clone(),
                    block_skip.clone(),
                    none_of([Token::RParen, Token::RBracket, Token::RBrace, Token::Newline]).ignored(),
                ))
                .repeated(),
            )
            .then(closing.or(just(Token::Newline).ignored().rewind()).or(end()))
            .ignored(),
    );
    let skip_unit = choice((group.clone(), none_of(STOP).ignored())).boxed();

    // A statement that failed to parse: skipped to the end of its line.
    let recovery = skip_unit
        .clone()
        .repeated()
        .at_least(1)
        .map_with(move |_, e| Stmt {
            kind: StmtKind::Error,
            span: sp(e.span()),
        });

    let mut block = Recursive::<chumsky::recursive::Indirect<'t, '_, I, Block, Extra<'t>>>::declare();

    // Errors in and after the body of a block statement are reported and
    // parsed past without failing the statement: a failed statement is
    // parsed once more by the error recovery around it, so a block that
    // failed after its body would be parsed twice per level of nesting.
    //
    // The first line (`if COND then`, `while COND do`, ...): when it fails,
    // the rest of the line is skipped and the body is still parsed as the
    // statement's block (with its own errors), so its `end` is not
    // reported as misplaced either.
    let header_skip = skip_unit.clone().repeated().boxed();

    // An `else`, `elseif` or `catch` part where the statement has none: it
    // is reported, and skipped with its line and its block.
    let (parts_skip, parts_block) = (header_skip.clone(), block.clone());
    let misplaced_part = move |words: &'static [Token]| {
        one_of(words)
            .then(parts_skip.clone())
            .then(parts_block.clone())
            .ignored()
            .repeated()
            .at_least(1)
    };
    const PARTS: &[Token] = &[Token::Else, Token::Elseif, Token::Catch];
    const IF_PARTS: &[Token] = &[Token::Else, Token::Elseif];

    // The `end` of a block (statement or `func ... end` expression). When
    // the text ends first, that is reported and the block taken as closed
    // (so an `if` cut off in its `else` is one error, not also a misplaced
    // `else`); misplaced parts before it are reported and skipped.
    let block_end = just(Token::End)
        .ignored()
        .recover_with(via_parser(
            // (The end of the text first: a failed try adds to what the
            // error says was expected.)
            end().or(misplaced_part(PARTS)
                .then(just(Token::End).ignored().or(end()))
                .ignored()),
        ))
        .boxed();

    // A closing bracket. When the text ends first, that is reported and the
    // bracket taken as closed, like a missing `end` (and for the same
    // reason: what the text ends inside never fails, so it is parsed once).
    // The reports at the end of the text are merged into one.
    let closer = |t: Token| just(t).ignored().recover_with(via_parser(end()));

    // The `catch` of a `try`; when the text ends first or the block ends
    // with `end`, that is reported and the handler taken as empty.
    let catch_word = just(Token::Catch)
        .ignored()
        .recover_with(via_parser(choice((
            end(),
            just(Token::End).ignored().rewind(),
            misplaced_part(IF_PARTS)
                .then(choice((
                    just(Token::Catch).ignored(),
                    just(Token::End).ignored().rewind(),
                    end(),
                )))
                .ignored(),
        ))))
        .boxed();

    block.define(
        sep.repeated().ignore_then(
            stmt.clone()
                .recover_with(via_parser(recovery.clone()))
                .separated_by(sep.repeated().at_least(1))
                .allow_trailing()
                .collect::<Vec<_>>(),
        ),
    );

    let params = ident
        .separated_by(just(Token::Comma))
        .allow_trailing()
        .collect::<Vec<_>>()
        .delimited_by(just(Token::LParen), closer(Token::RParen))
        .labelled("a parameter list");

    // ---- expressions ----------------------------------------------------

    let literal = select! {
        Token::Int(n) => ExprKind::Int(n),
        Token::Float(x) => ExprKind::Float(x),
        Token::Str(s) => ExprKind::Str(s),
        Token::True => ExprKind::Bool(true),
        Token::On => ExprKind::Bool(true),
        Token::False => ExprKind::Bool(false),
        Token::Off => ExprKind::Bool(false),
        Token::Nil => ExprKind::Nil,
        Token::Ident(n) => ExprKind::Name(n),
        Token::Error => ExprKind::Error,
    }
    .map_with(move |kind, e| Expr {
        kind,
        span: sp(e.span()),
    })
    .labelled("a value");

    let items = expr
        .clone()
        .separated_by(just(Token::Comma))
        .allow_trailing()
        .collect::<Vec<_>>();

    let list = items
        .clone()
        .delimited_by(just(Token::LBracket), closer(Token::RBracket))
        .map_with(move |xs, e| Expr {
            kind: ExprKind::List(xs),
            span: sp(e.span()),
        });

    // A bare word key is its name as a string (`{end: 1}`), except the
    // value words: `{true: 1}` has the bool key `true`.
    let value_word = select! {
        Token::True => (),
        Token::False => (),
        Token::On => (),
        Token::Off => (),
        Token::Nil => (),
    };
    let map_key = field_name
        .and_is(value_word.not())
        .then_ignore(just(Token::Colon).rewind())
        .map(|id| Expr {
            kind: ExprKind::Str(id.name),
            span: id.span,
        })
        .or(expr.clone());
    let map = map_key
        .then_ignore(just(Token::Colon))
        .then(expr.clone())
        .separated_by(just(Token::Comma))
        .allow_trailing()
        .collect::<Vec<_>>()
        .delimited_by(just(Token::LBrace), closer(Token::RBrace))
        .map_with(move |kvs, e| Expr {
            kind: ExprKind::Map(kvs),
            span: sp(e.span()),
        });

    let lambda = just(Token::Func)
        .ignore_then(params.clone())
        .then(block.clone())
        .then_ignore(block_end.clone())
        .map_with(move |(params, body), e| {
            let span = sp(e.span());
            Expr {
                kind: ExprKind::Func(Rc::new(FuncDef {
                    name: None,
                    params,
                    body,
                    span,
                })),
                span,
            }
        })
        .labelled("a function")
        .as_context();

    let paren = expr
        .clone()
        .delimited_by(just(Token::LParen), closer(Token::RParen))
        .map_with(move |inner: Expr, e| Expr {
            kind: inner.kind,
            span: sp(e.span()),
        });

    let atom = choice((literal, list, map, lambda, paren)).boxed();

    enum Post {
        Call(Vec<Expr>),
        Index(Expr),
        Field(Ident),
    }
    let postfix_op = choice((
        items
            .clone()
            .delimited_by(just(Token::LParen), closer(Token::RParen))
            .map(Post::Call),
        expr.clone()
            .delimited_by(just(Token::LBracket), closer(Token::RBracket))
            .map(Post::Index),
        just(Token::Dot).ignore_then(field_name).map(Post::Field),
    ))
    .map_with(move |op, e| (op, sp(e.span())));
    let fold = |lhs: Expr, (op, at): (Post, Span)| {
        let span = Span {
            end: at.end,
            ..lhs.span
        };
        let kind = match op {
            Post::Call(args) => ExprKind::Call(Box::new(lhs), args),
            Post::Index(i) => ExprKind::Index(Box::new(lhs), Box::new(i)),
            Post::Field(f) => ExprKind::Field(Box::new(lhs), f),
        };
        Expr { kind, span }
    };
    primary.define(
        atom.clone()
            .foldl(postfix_op.clone().repeated(), fold)
            .labelled(label::EXPRESSION),
    );
    // The last servo of a command whose value follows the list directly,
    // with that value: in `maxspd 1 (s + 10)` or `invert n (1 > 2)` the
    // bracket after the servo is the value, not a call (tried when the
    // list read with the call leaves no value).
    let servo_and_value = atom
        .then(postfix_op.repeated().collect::<Vec<_>>())
        .try_map(move |(lhs, mut ops), span| {
            let Some((Post::Call(mut args), _)) = ops.pop() else {
                return Err(Rich::custom(span, "expected a servo and a value"));
            };
            match (args.pop(), args.is_empty()) {
                (Some(value), true) => Ok((ops.into_iter().fold(lhs, fold), value)),
                _ => Err(Rich::custom(span, "expected a servo and a value")),
            }
        })
        .boxed();

    // 9223372036854775808 is an int only right after a minus: the pair is
    // the smallest int. The flag marks the literal not negated yet.
    let min_magnitude = select! { Token::MinIntMagnitude => () }.map_with(move |_, e| {
        let span = sp(e.span());
        (
            Expr {
                kind: ExprKind::Int(i64::MIN),
                span,
            },
            true,
        )
    });
    let operand = choice((min_magnitude, primary.clone().map(|x| (x, false))));
    // Unary `+` leaves its operand as it is (plain Rascal writes `wait +2`).
    let unary = choice((just(Token::Minus), just(Token::Plus)))
        .repeated()
        .foldr_with(operand, move |op, (rhs, magnitude): (Expr, bool), e| {
            let span = sp(e.span());
            if op == Token::Plus {
                return (Expr { kind: rhs.kind, span }, magnitude);
            }
            if magnitude {
                let kind = ExprKind::Int(i64::MIN);
                return (Expr { kind, span }, false);
            }
            // Fold `-literal` right away so `-7` is a constant.
            let kind = match rhs.kind {
                ExprKind::Int(n) if n != i64::MIN => ExprKind::Int(-n),
                ExprKind::Float(x) => ExprKind::Float(-x),
                other => ExprKind::Unary(
                    UnOp::Neg,
                    Box::new(Expr {
                        kind: other,
                        span: rhs.span,
                    }),
                ),
            };
            (Expr { kind, span }, false)
        })
        .validate(|(x, magnitude), e, emitter| {
            if magnitude {
                emitter.emit(Rich::custom(e.span(), crate::lexer::INT_TOO_LARGE));
            }
            x
        })
        .boxed();

    fn binary(op: BinOp, l: Expr, r: Expr, span: Span) -> Expr {
        Expr {
            kind: ExprKind::Binary(op, Box::new(l), Box::new(r)),
            span,
        }
    }

    let product_op = select! {
        Token::Star => BinOp::Mul,
        Token::Slash => BinOp::Div,
        Token::SlashSlash => BinOp::FloorDiv,
        Token::Percent => BinOp::Mod,
    };
    let product = unary
        .clone()
        .foldl_with(product_op.then(unary).repeated(), move |l, (op, r), e| {
            binary(op, l, r, sp(e.span()))
        })
        .boxed();

    let sum_op = select! { Token::Plus => BinOp::Add, Token::Minus => BinOp::Sub };
    let sum = product
        .clone()
        .foldl_with(sum_op.then(product).repeated(), move |l, (op, r), e| {
            binary(op, l, r, sp(e.span()))
        })
        .boxed();

    let cmp_op = select! {
        Token::EqEq => BinOp::Eq,
        Token::NotEq => BinOp::Ne,
        Token::Lt => BinOp::Lt,
        Token::Le => BinOp::Le,
        Token::Gt => BinOp::Gt,
        Token::Ge => BinOp::Ge,
    };
    let compare = sum
        .clone()
        .foldl_with(cmp_op.then(sum).repeated(), move |l, (op, r), e| {
            binary(op, l, r, sp(e.span()))
        })
        .boxed();

    let not = just(Token::Not)
        .repeated()
        .foldr_with(compare, move |_, rhs, e| Expr {
            kind: ExprKind::Unary(UnOp::Not, Box::new(rhs)),
            span: sp(e.span()),
        })
        .boxed();

    let and = not
        .clone()
        .foldl_with(just(Token::And).ignore_then(not).repeated(), move |l, r, e| {
            binary(BinOp::And, l, r, sp(e.span()))
        })
        .boxed();

    let or = and
        .clone()
        .foldl_with(just(Token::Or).ignore_then(and).repeated(), move |l, r, e| {
            binary(BinOp::Or, l, r, sp(e.span()))
        });

    expr.define(or.labelled(label::EXPRESSION));

    // ---- Rascal commands ------------------------------------------------

    let servo_list = choice((
        just(Token::All).map_with(move |_, e| ServoList::All(sp(e.span()))),
        primary
            .clone()
            .separated_by(just(Token::Comma))
            .at_least(1)
            .collect::<Vec<_>>()
            .map(ServoList::List),
    ))
    .labelled("a servo list")
    .boxed();
    // A servo list and a bracketed value after it (`servo_and_value`).
    let servos_then_bracket = primary
        .clone()
        .then_ignore(just(Token::Comma))
        .repeated()
        .collect::<Vec<_>>()
        .then(servo_and_value)
        .map(|(mut items, (last, value))| {
            items.push(last);
            (ServoList::List(items), value)
        })
        .boxed();

    let pos_word = select! {
        Token::Command(Verb::Prop(PropCmd::Minpos)) => PosWord::Minpos,
        Token::Command(Verb::Prop(PropCmd::Maxpos)) => PosWord::Maxpos,
        Token::Command(Verb::Prop(PropCmd::Initpos)) => PosWord::Initpos,
    }
    .map_with(move |w, e| (w, sp(e.span())));
    // A position word, or an expression.
    let pos_val = pos_word.map(Ok).or(expr.clone().map(Err));

    let move_group = servo_list
        .clone()
        .then(select! { Token::To => false, Token::By => true }.labelled(label::MOVE_TYPE))
        .then(pos_val)
        .map_with(move |((servos, by), value), e| MoveGroup {
            servos,
            target: match value {
                Ok((w, span)) => Target::Word(w, WordAt { span, by }),
                Err(v) if by => Target::By(v),
                Err(v) => Target::To(v),
            },
            at: sp(e.span()),
        });

    let move_cmd = select! { Token::Command(Verb::Move { jump }) => jump }
        .then(
            move_group
                .separated_by(just(Token::Comma))
                .at_least(1)
                .collect::<Vec<_>>(),
        )
        .map(|(jump, groups)| RobotStmt::Move { jump, groups });

    let setting = just(Token::Default)
        .map_with(move |_, e| Setting::Default(sp(e.span())))
        .or(expr.clone().map(Setting::Value))
        .labelled("a value or `default`");

    let prop_cmd = select! { Token::Command(Verb::Prop(p)) => p }
        .then(choice((
            servo_list.clone().then(setting.clone()),
            servos_then_bracket.clone().map(|(l, v)| (l, Setting::Value(v))),
        )))
        .map(|(prop, (servos, value))| RobotStmt::Prop { prop, servos, value });

    let switch_cmd = select! { Token::Command(Verb::Switch(c)) => c }
        .then(choice((
            servo_list.then(expr.clone().labelled("`on`, `off` or a value")),
            servos_then_bracket,
        )))
        .map(|(cmd, (list, value))| RobotStmt::Switch { cmd, list, value });

    let wait_cmd = just(Token::Command(Verb::Wait))
        .ignore_then(expr.clone().labelled("a time in tenths of a second"))
        .map(RobotStmt::Wait);

    let restart_cmd = just(Token::Command(Verb::Restart)).to(RobotStmt::Restart);

    let robot = choice((move_cmd, prop_cmd, switch_cmd, wait_cmd, restart_cmd))
        .map(StmtKind::Robot)
        .labelled("a Rascal command")
        .boxed();

    let pause = just(Token::Command(Verb::Pause))
        .then(none_of([Token::Newline, Token::Semi]).repeated())
        .to(StmtKind::Pause);

    // ---- statements -----------------------------------------------------

    let let_stmt = just(Token::Let)
        .ignore_then(ident)
        .then(just(Token::Assign).ignore_then(expr.clone()).or_not())
        .map(|(name, value)| StmtKind::Let {
            name,
            value,
            constant: false,
        });

    let const_stmt = just(Token::Const)
        .ignore_then(ident)
        .then_ignore(just(Token::Assign))
        .then(expr.clone())
        .map(|(name, value)| StmtKind::Let {
            name,
            value: Some(value),
            constant: true,
        });

    // `COND then` / `COND do`; an error there skips the rest of the line.
    let error_expr = move |e: SimpleSpan| Expr {
        kind: ExprKind::Error,
        span: sp(e),
    };
    let cond_then = expr
        .clone()
        .then_ignore(just(Token::Then))
        .recover_with(via_parser(
            header_skip.clone().map_with(move |_, e| error_expr(e.span())),
        ))
        .boxed();
    let cond_do = expr
        .clone()
        .then_ignore(just(Token::Do))
        .recover_with(via_parser(
            header_skip.clone().map_with(move |_, e| error_expr(e.span())),
        ))
        .boxed();

    let if_stmt = just(Token::If)
        .ignore_then(cond_then.clone())
        .then(block.clone())
        .then(
            just(Token::Elseif)
                .ignore_then(cond_then)
                .then(block.clone())
                .repeated()
                .collect::<Vec<_>>(),
        )
        .then(just(Token::Else).ignore_then(block.clone()).or_not())
        .then_ignore(block_end.clone())
        .map(|(((cond, body), elifs), otherwise)| {
            let mut arms = vec![(cond, body)];
            arms.extend(elifs);
            StmtKind::If { arms, otherwise }
        })
        .labelled("if statement")
        .as_context();

    let while_stmt = just(Token::While)
        .ignore_then(cond_do)
        .then(block.clone())
        .then_ignore(block_end.clone())
        .map(|(cond, body)| StmtKind::While { cond, body })
        .labelled("while loop")
        .as_context();

    // `step` is a word only here: elsewhere it is an ordinary name
    // (`move 3 by -step`, docs/language.md).
    let step_word = select! { Token::Ident(n) if n == "step" => () }.labelled("`step`");
    let for_range = just(Token::Assign)
        .ignore_then(expr.clone())
        .then_ignore(just(Token::To))
        .then(expr.clone())
        .then(step_word.ignore_then(expr.clone()).or_not())
        .map(|((from, to), step)| (Some((from, to, step)), None));
    let for_in = just(Token::In)
        .ignore_then(expr.clone())
        .map(|iter| (None, Some(iter)));
    let for_header = ident
        .then(for_range.or(for_in))
        .then_ignore(just(Token::Do))
        .map(Some)
        .recover_with(via_parser(header_skip.clone().to(None)));
    let for_stmt = just(Token::For)
        .ignore_then(for_header)
        .then(block.clone())
        .then_ignore(block_end.clone())
        .map(|(header, body)| match header {
            Some((var, (Some((from, to, step)), _))) => StmtKind::ForRange {
                var,
                from,
                to,
                step,
                body,
            },
            Some((var, (None, Some(iter)))) => StmtKind::ForIn { var, iter, body },
            Some((_, (None, None))) | None => StmtKind::Error,
        })
        .labelled("for loop")
        .as_context();

    // (Without a name, `func` starts an anonymous function: an expression.)
    let func_stmt = just(Token::Func)
        .ignore_then(ident)
        .then(
            params
                .clone()
                .recover_with(via_parser(header_skip.clone().to(Vec::new()))),
        )
        .then(block.clone())
        .then_ignore(block_end.clone())
        .map_with(move |((name, params), body), e| {
            StmtKind::Func(Rc::new(FuncDef {
                name: Some(name),
                params,
                body,
                span: sp(e.span()),
            }))
        })
        .labelled("function definition")
        .as_context();

    // A parameter list after the name is an error of its own (Rascal
    // macros have none), not a body that starts with `(n)`.
    let macro_header = ident
        .then(params.clone().map_with(|_, e| e.span()).or_not())
        .validate(|(name, params): (Ident, Option<SimpleSpan>), _, emitter| {
            if let Some(span) = params {
                emitter.emit(Rich::custom(
                    span,
                    format!(
                        "a macro takes no parameters{HINT}to pass values, define a function: \
                         `func {}(...) ... end`, called as `{}(...)`",
                        name.name, name.name
                    ),
                ));
            }
            name
        })
        .map(Some)
        .recover_with(via_parser(header_skip.clone().to(None)));
    let macro_stmt = just(Token::Macro)
        .ignore_then(macro_header)
        .then(block.clone())
        .then_ignore(block_end.clone())
        .map_with(move |(name, body), e| match name {
            Some(name) => StmtKind::Macro(Rc::new(MacroDef {
                name,
                body,
                span: sp(e.span()),
            })),
            None => StmtKind::Error,
        })
        .labelled("macro definition")
        .as_context();

    let import_stmt = just(Token::Import)
        .ignore_then(choice((
            ident.map(ImportTarget::Module),
            select! { Token::Str(s) => s }.map_with(move |s, e| ImportTarget::File(s, sp(e.span()))),
        )))
        .map(StmtKind::Import);

    // `catch e` names the error unless the word goes on as a statement of
    // its own (`catch print("x")`, `catch x = 1`, `catch sway -1`): a name
    // after `catch` followed by `(`, `[`, `.`, `=`, `,`, an operator or a
    // number is the handler's first statement instead.
    let number = select! { Token::Int(_) => (), Token::MinIntMagnitude => (), Token::Float(_) => () };
    let continues_statement = one_of([
        Token::LParen,
        Token::LBracket,
        Token::Dot,
        Token::Assign,
        Token::Comma,
        Token::Plus,
        Token::Minus,
        Token::Star,
        Token::Slash,
        Token::SlashSlash,
        Token::Percent,
        Token::EqEq,
        Token::NotEq,
        Token::Lt,
        Token::Le,
        Token::Gt,
        Token::Ge,
        Token::And,
        Token::Or,
    ]);
    let catch_var = ident.then_ignore(continues_statement.ignored().or(number).not().rewind());
    let try_stmt = just(Token::Try)
        .ignore_then(block.clone())
        .then_ignore(catch_word)
        .then(catch_var.or_not())
        .then(block.clone())
        .then_ignore(block_end.clone())
        .map(|((body, var), handler)| StmtKind::Try { body, var, handler })
        .labelled("try statement")
        .as_context();

    let jumps = choice((
        just(Token::Break).to(StmtKind::Break),
        just(Token::Continue).to(StmtKind::Continue),
        just(Token::Return)
            .ignore_then(expr.clone().or_not())
            .map(StmtKind::Return),
    ));

    // `name N`: a macro repeat (Rascal). The count starts on the same line
    // with something that cannot continue an expression.
    let count_start = select! {
        Token::Int(_) => (),
        Token::MinIntMagnitude => (),
        Token::Float(_) => (),
        Token::Str(_) => (),
        Token::Ident(_) => (),
        Token::True => (),
        Token::False => (),
        Token::On => (),
        Token::Off => (),
        Token::Nil => (),
    };
    let repeat = ident
        .then_ignore(count_start.rewind())
        .then(expr.clone())
        .map(|(name, count)| StmtKind::Bare {
            name,
            count: Some(count),
        });

    let expr_stmt = expr
        .clone()
        .then(just(Token::Assign).ignore_then(expr.clone()).or_not())
        .validate(|(target, value), e, emitter| match value {
            Some(value) => {
                if !matches!(
                    target.kind,
                    ExprKind::Name(_) | ExprKind::Index(..) | ExprKind::Field(..) | ExprKind::Error
                ) {
                    emitter.emit(Rich::custom(
                        e.span(),
                        "only a name, an index `a[i]` or a field `m.k` can be assigned to",
                    ));
                }
                StmtKind::Assign { target, value }
            }
            None => match &target.kind {
                ExprKind::Name(name) => StmtKind::Bare {
                    name: Ident {
                        name: name.clone(),
                        span: target.span,
                    },
                    count: None,
                },
                _ => StmtKind::Expr(target),
            },
        });

    // A statement ends at a separator, at a word that closes its block, or
    // at the end of the text; anything else on the line is an error.
    let stmt_end = choice((
        sep,
        select! { Token::End => (), Token::Else => (), Token::Elseif => (), Token::Catch => () },
        end(),
    ))
    .rewind()
    .labelled("end of statement");

    stmt.define(
        choice((
            let_stmt,
            const_stmt,
            if_stmt,
            while_stmt,
            for_stmt,
            func_stmt,
            macro_stmt,
            import_stmt,
            try_stmt,
            jumps,
            robot,
            pause,
            repeat,
            expr_stmt,
        ))
        .map_with(move |kind, e| Stmt {
            kind,
            span: sp(e.span()),
        })
        // Text after a complete statement is reported and skipped; the
        // statement stands (were it parsed again by the recovery of the
        // statement, a block would be parsed once more per level).
        .then_ignore(stmt_end.recover_with(via_parser(header_skip.clone().ignored())))
        .labelled("a statement")
        .boxed(),
    );

    // At the top level a stray `end` or `else` is skipped with its line too.
    let top_recovery = none_of([Token::Newline, Token::Semi])
        .repeated()
        .at_least(1)
        .map_with(move |_, e| Stmt {
            kind: StmtKind::Error,
            span: sp(e.span()),
        });

    sep.repeated()
        .ignore_then(
            stmt.recover_with(via_parser(recovery.clone()))
                .recover_with(via_parser(top_recovery))
                .separated_by(sep.repeated().at_least(1))
                .allow_trailing()
                .collect::<Vec<_>>(),
        )
        .then_ignore(end())
}
