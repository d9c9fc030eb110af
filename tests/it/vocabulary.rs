//! The command table (`vocab::words::COMMANDS`) against every part that
//! reads command words: a row that one of them does not know — a command
//! added halfway — fails here.

use std::process::Command as Process;

use rsx::ast::{RobotStmt, StmtKind};
use rsx::lexer::{keywords, lex, Token};
use rsx::rascal::native;
use rsx::rascal::script::{classify, Kind};
use rsx::robot::command::{Command, PropCmd, SwitchCmd, Verb};
use rsx::robot::pod::{Pod, PodConfig};
use rsx::source::FileId;
use rsx::vocab::words::COMMANDS;

/// A statement of each command, in the canonical text the Rascal writer
/// gives back.
fn example(word: &str, verb: Verb) -> String {
    match verb {
        Verb::Move { .. } => format!("{word} 1 to 100"),
        Verb::Prop(PropCmd::Minpos) => format!("{word} 1 -100"),
        Verb::Prop(PropCmd::Maxpos) => format!("{word} 1 1000"),
        Verb::Prop(PropCmd::P0pos) => format!("{word} 1 3000"),
        Verb::Prop(_) => format!("{word} 1 50"),
        Verb::Switch(SwitchCmd::Power) => format!("{word} 1 50"),
        Verb::Switch(_) => format!("{word} 1 on"),
        Verb::Wait | Verb::Pause => format!("{word} 3"),
        Verb::Restart => word.to_string(),
    }
}

/// The verb of a parsed motion statement.
fn verb_of(s: &RobotStmt) -> Verb {
    match s {
        RobotStmt::Move { jump, .. } => Verb::Move { jump: *jump },
        RobotStmt::Prop { prop, .. } => Verb::Prop(*prop),
        RobotStmt::Switch { cmd, .. } => Verb::Switch(*cmd),
        RobotStmt::Wait(_) => Verb::Wait,
        RobotStmt::Restart => Verb::Restart,
    }
}

/// The verb of a robot command.
fn command_verb(c: &Command) -> Verb {
    match c {
        Command::Move { jump, .. } => Verb::Move { jump: *jump },
        Command::Prop { prop, .. } => Verb::Prop(*prop),
        Command::Invert { .. } => Verb::Switch(SwitchCmd::Invert),
        Command::Power { .. } => Verb::Switch(SwitchCmd::Power),
        Command::Digout { .. } => Verb::Switch(SwitchCmd::Digout),
        Command::Wait { .. } => Verb::Wait,
        Command::Restart => Verb::Restart,
    }
}

#[test]
fn the_lexer_reads_every_command_word_in_any_case() {
    for c in COMMANDS {
        for text in [c.word.to_string(), c.word.to_ascii_uppercase()] {
            let (toks, diags) = lex(&text, FileId(0));
            assert!(diags.is_empty(), "{text}: {diags:?}");
            assert_eq!(
                toks.first().map(|t| &t.0),
                Some(&Token::Command(c.verb)),
                "{text}"
            );
            assert_eq!(Token::Command(c.verb).keyword_text(), Some(c.word));
        }
        assert!(keywords().any(|k| k == c.word), "{} is no keyword", c.word);
    }
}

#[test]
fn the_parser_knows_every_command_and_refuses_pause() {
    for c in COMMANDS {
        let text = example(c.word, c.verb);
        let parsed = rsx::parser::parse(&text, FileId(0));
        let kind = parsed.block.first().map(|s| &s.kind);
        match c.verb {
            Verb::Pause => assert!(matches!(kind, Some(StmtKind::Pause)), "{text}: {kind:?}"),
            _ => {
                assert!(parsed.diags.is_empty(), "{text}: {:?}", parsed.diags);
                match kind {
                    Some(StmtKind::Robot(r)) => assert_eq!(verb_of(r), c.verb, "{text}"),
                    other => panic!("{text}: {other:?}"),
                }
            }
        }
    }
}

#[test]
fn the_nexus_and_the_firmware_know_every_native_command() {
    for c in COMMANDS {
        let text = example(c.word, c.verb);
        let kind = classify(&text);
        match c.verb {
            Verb::Wait => assert!(matches!(kind, Kind::Wait { .. }), "{text}: {kind:?}"),
            Verb::Pause => assert_eq!(kind, Kind::Pause, "{text}"),
            _ => {
                assert_eq!(kind, Kind::Native, "{text}");
                assert!(c.verb.native());
                // The firmware's parser reads it, the pod runs it, and the
                // writer gives the text back.
                let (cmd, _) = native::parse(&text, 6, 2).unwrap_or_else(|e| panic!("{text}: {e:?}"));
                assert_eq!(command_verb(&cmd), c.verb, "{text}");
                assert_eq!(cmd.to_string(), text);
                let mut pod = Pod::new(PodConfig::classic());
                native::run(&mut pod, "power all on").unwrap_or_else(|e| panic!("power: {e:?}"));
                if let Err(e) = native::run(&mut pod, &text) {
                    panic!("{text}: the pod refuses it: {e:?}");
                }
            }
        }
    }
}

#[test]
fn every_command_compiles_to_itself_and_is_documented() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let lines: Vec<String> = COMMANDS
        .iter()
        .filter(|c| c.verb != Verb::Pause)
        .map(|c| example(c.word, c.verb))
        .collect();
    let src = dir.path().join("all.rsx");
    std::fs::write(&src, lines.join("\n") + "\n").expect("write the program");
    let out = Process::new(env!("CARGO_BIN_EXE_rsx"))
        .arg("compile")
        .arg(&src)
        .output()
        .expect("run rsx");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let got: Vec<&str> = text.lines().collect();
    assert_eq!(got, lines);
    let docs = rsx::lsp::docs::index();
    for c in COMMANDS.iter().filter(|c| c.verb != Verb::Pause) {
        assert!(
            docs.commands.get(c.word).is_some_and(|d| !d.text.is_empty()),
            "docs/rascal.md does not document {}",
            c.word
        );
    }
}

#[test]
fn no_part_knows_a_command_word_the_table_does_not() {
    // The lexer's other keywords are no command words, and each word is
    // one token.
    let all: Vec<&str> = keywords().collect();
    for (i, k) in all.iter().enumerate() {
        assert!(!all[..i].contains(k), "{k} is two keywords");
    }
    for (k, tok) in rsx::lexer::KEYWORDS {
        assert!(
            COMMANDS.iter().all(|c| c.word != *k),
            "{k} is a command word and a keyword of its own"
        );
        assert!(!matches!(tok, Token::Command(_)), "{k}");
    }
    // The firmware recognises no word beyond the table's, and the Nexus
    // sends no other line to it.
    for word in ["speed", "home", "stop", "moves1", "maxspeed"] {
        let text = format!("{word} 1 50");
        assert!(native::parse(&text, 6, 2).is_err(), "{text}");
    }
    for word in ["speed", "home", "stop", "macro"] {
        assert_ne!(classify(&format!("{word} 1 50")), Kind::Native, "{word}");
    }
    // docs/rascal.md documents no command the table lacks (but the
    // Nexus's own `macro` … `end`).
    let docs = rsx::lsp::docs::index();
    for word in docs.commands.keys() {
        assert!(
            COMMANDS.iter().any(|c| c.word == word) || ["macro", "end"].contains(&word.as_str()),
            "docs/rascal.md documents `{word}`, which is not in vocab::words::COMMANDS"
        );
    }
}
