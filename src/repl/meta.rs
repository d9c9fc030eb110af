//! Meta commands: lines starting with `:` that talk to the REPL itself
//! (`:help`, `:servos`, `:time`, `:trace on|off`, `:load FILE`, `:reset`,
//! `:quit`) rather than to the program.

use std::path::PathBuf;

/// One meta command's name, argument and what it does (for `:help`).
pub struct CommandInfo {
    pub name: &'static str,
    pub args: &'static str,
    pub about: &'static str,
}

/// Every meta command, in `:help` order.
pub const COMMANDS: &[CommandInfo] = &[
    CommandInfo {
        name: "help",
        args: "",
        about: "this list",
    },
    CommandInfo {
        name: "servos",
        args: "",
        about: "every property of every servo of the robot's pod",
    },
    CommandInfo {
        name: "time",
        args: "",
        about: "robot time since the session started",
    },
    CommandInfo {
        name: "trace",
        args: "on|off",
        about: "print one line per robot command with its robot time",
    },
    CommandInfo {
        name: "rascal",
        args: "[on|off]",
        about: "plain Rascal, run with the Robix host rules (alone: switch)",
    },
    CommandInfo {
        name: "load",
        args: "FILE",
        about: "run a file into the current session (its definitions stay)",
    },
    CommandInfo {
        name: "reset",
        args: "",
        about: "forget every definition; the robot goes back to initpos",
    },
    CommandInfo {
        name: "quit",
        args: "",
        about: "leave (Ctrl-D does the same)",
    },
];

/// A parsed meta command.
#[derive(Debug, PartialEq, Eq)]
pub enum Meta {
    Help,
    Servos,
    Time,
    /// `:trace` alone shows the state.
    Trace(Option<bool>),
    /// `:rascal` alone switches.
    Rascal(Option<bool>),
    Load(PathBuf),
    Reset,
    Quit,
}

/// Parses a meta command line (`:name args`); the error is a message.
pub fn parse(line: &str) -> Result<Meta, String> {
    let body = line.trim().trim_start_matches(':');
    let (name, arg) = match body.split_once(char::is_whitespace) {
        Some((n, a)) => (n, a.trim()),
        None => (body, ""),
    };
    let name = name.to_ascii_lowercase();
    let no_arg = |m: Meta| {
        if arg.is_empty() {
            Ok(m)
        } else {
            Err(format!("`:{name}` takes no argument"))
        }
    };
    match name.as_str() {
        "help" | "h" | "?" => no_arg(Meta::Help),
        "servos" => no_arg(Meta::Servos),
        "time" => no_arg(Meta::Time),
        "trace" => match arg.to_ascii_lowercase().as_str() {
            "" => Ok(Meta::Trace(None)),
            "on" => Ok(Meta::Trace(Some(true))),
            "off" => Ok(Meta::Trace(Some(false))),
            other => Err(format!("`:trace {other}`: use `:trace on` or `:trace off`")),
        },
        "rascal" => match arg.to_ascii_lowercase().as_str() {
            "" => Ok(Meta::Rascal(None)),
            "on" => Ok(Meta::Rascal(Some(true))),
            "off" => Ok(Meta::Rascal(Some(false))),
            other => Err(format!("`:rascal {other}`: use `:rascal on` or `:rascal off`")),
        },
        "load" => {
            if arg.is_empty() {
                Err("`:load` needs a file: `:load FILE.rsx`".to_string())
            } else {
                Ok(Meta::Load(PathBuf::from(unquote(arg))))
            }
        }
        "reset" => no_arg(Meta::Reset),
        "quit" | "q" | "exit" => no_arg(Meta::Quit),
        _ => Err(format!("unknown command `:{name}` (`:help` lists the commands)")),
    }
}

/// `"my file.rsx"` → `my file.rsx`.
fn unquote(s: &str) -> &str {
    s.strip_prefix('"').and_then(|t| t.strip_suffix('"')).unwrap_or(s)
}

/// The `:help` text.
pub fn help_text() -> String {
    let mut s = String::from(
        "Type rsx statements or expressions; an expression's value is shown \
         (strings quoted).\nAn unfinished block or bracket continues on the next line. \
         Tab completes names;\nCtrl-R searches the history; Ctrl-C stops a running command; \
         Ctrl-D leaves.\n\n",
    );
    let heads: Vec<String> = COMMANDS
        .iter()
        .map(|c| {
            if c.args.is_empty() {
                format!(":{}", c.name)
            } else {
                format!(":{} {}", c.name, c.args)
            }
        })
        .collect();
    // One column for the descriptions, as wide as the longest command.
    let width = heads.iter().map(|h| h.chars().count()).max().unwrap_or(0);
    for (c, head) in COMMANDS.iter().zip(&heads) {
        s.push_str(&format!("  {head:<width$}  {}\n", c.about));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_help_lines_up_in_two_columns() {
        let text = help_text();
        let rows: Vec<&str> = text.lines().filter(|l| l.starts_with("  :")).collect();
        assert_eq!(rows.len(), COMMANDS.len());
        // Where the description starts: after the command and its gap.
        let column = |l: &str| {
            let gap = l[2..].find("  ").map_or(0, |i| i + 2);
            gap + (l[gap..].len() - l[gap..].trim_start().len())
        };
        let first = column(rows[0]);
        for r in &rows {
            assert_eq!(column(r), first, "{r:?}");
        }
    }

    #[test]
    fn parses_every_command() {
        assert_eq!(parse(":help"), Ok(Meta::Help));
        assert_eq!(parse("  :SERVOS  "), Ok(Meta::Servos));
        assert_eq!(parse(":time"), Ok(Meta::Time));
        assert_eq!(parse(":trace on"), Ok(Meta::Trace(Some(true))));
        assert_eq!(parse(":trace OFF"), Ok(Meta::Trace(Some(false))));
        assert_eq!(parse(":trace"), Ok(Meta::Trace(None)));
        assert_eq!(parse(":load a b.rsx"), Ok(Meta::Load("a b.rsx".into())));
        assert_eq!(parse(":load \"x.rsx\""), Ok(Meta::Load("x.rsx".into())));
        assert_eq!(parse(":rascal"), Ok(Meta::Rascal(None)));
        assert_eq!(parse(":rascal off"), Ok(Meta::Rascal(Some(false))));
        assert_eq!(parse(":reset"), Ok(Meta::Reset));
        assert_eq!(parse(":quit"), Ok(Meta::Quit));
        assert_eq!(parse(":q"), Ok(Meta::Quit));
    }

    #[test]
    fn rejects_bad_commands() {
        assert!(parse(":frobnicate")
            .unwrap_err()
            .contains("unknown command `:frobnicate`"));
        assert!(parse(":trace maybe").is_err());
        assert!(parse(":load").is_err());
        assert!(parse(":time now").is_err());
    }

    #[test]
    fn help_lists_every_command() {
        let h = help_text();
        for c in COMMANDS {
            assert!(h.contains(&format!(":{}", c.name)), "{}", c.name);
        }
    }
}
