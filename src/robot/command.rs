//! Typed robot commands: what a motion statement becomes once its
//! expressions are evaluated, and their canonical plain-Rascal text
//! (docs/rascal.md: lower case, lists as `1,2,3`, groups joined by `, `).

use std::fmt;

pub use crate::vocab::shape::{Group, Num, Servos, Setting, Target};
pub use crate::vocab::words::{PosWord, PropCmd, SwitchCmd, Verb};

/// The longest `wait` the Robix Nexus accepts, in tenths of a second: it
/// computes the milliseconds in a Java `int`.
pub const MAX_WAIT_TENTHS: i64 = 21_474_836;

/// The argument of `power`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    On,
    Off,
    Percent(i64),
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Command {
    Move {
        jump: bool,
        groups: Vec<Group>,
    },
    Prop {
        prop: PropCmd,
        servos: Servos,
        value: Setting,
    },
    Invert {
        servos: Servos,
        on: bool,
    },
    Power {
        servos: Servos,
        level: Level,
    },
    Digout {
        list: Servos,
        on: bool,
    },
    /// `wait n`: let motion finish, then n tenths of a second.
    Wait {
        tenths: i64,
    },
    Restart,
}

/// Which argument of a command an error is about, so the interpreter can
/// point at it in the source.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArgRef {
    Whole,
    /// Item `item` of the servo list of group `group` (group 0 for commands
    /// with one list).
    Servo {
        group: usize,
        item: usize,
    },
    /// The value of group `group` (group 0 for commands with one value).
    Value {
        group: usize,
    },
}

impl fmt::Display for Servos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Servos::All(()) => f.write_str("all"),
            Servos::List(items) => {
                for (i, n) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(",")?;
                    }
                    write!(f, "{n}")?;
                }
                Ok(())
            }
        }
    }
}

impl fmt::Display for Group {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.target {
            Target::To(v) => write!(f, "{} to {v}", self.servos),
            Target::By(v) => write!(f, "{} by {v}", self.servos),
            Target::Word(w, ()) => write!(f, "{} to {}", self.servos, w.text()),
        }
    }
}

impl fmt::Display for Setting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Setting::Value(v) => write!(f, "{v}"),
            Setting::Default(()) => f.write_str("default"),
        }
    }
}

fn on_off(on: bool) -> &'static str {
    if on {
        "on"
    } else {
        "off"
    }
}

impl fmt::Display for Command {
    /// The words are the table's ([`crate::vocab::words::COMMANDS`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Command::Move { jump, groups } => {
                write!(f, "{} ", Verb::Move { jump: *jump }.word())?;
                for (i, g) in groups.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{g}")?;
                }
                Ok(())
            }
            Command::Prop { prop, servos, value } => write!(f, "{} {servos} {value}", prop.text()),
            Command::Invert { servos, on } => {
                write!(f, "{} {servos} {}", SwitchCmd::Invert.text(), on_off(*on))
            }
            Command::Power { servos, level } => {
                let power = SwitchCmd::Power.text();
                match level {
                    Level::On => write!(f, "{power} {servos} on"),
                    Level::Off => write!(f, "{power} {servos} off"),
                    Level::Percent(p) => write!(f, "{power} {servos} {p}"),
                }
            }
            Command::Digout { list, on } => {
                write!(f, "{} {list} {}", SwitchCmd::Digout.text(), on_off(*on))
            }
            Command::Wait { tenths } => write!(f, "{} {tenths}", Verb::Wait.word()),
            Command::Restart => f.write_str(Verb::Restart.word()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_text() {
        let c = Command::Move {
            jump: false,
            groups: vec![
                Group {
                    servos: Servos::List(vec![1, 2]),
                    target: Target::To(500),
                    at: (),
                },
                Group {
                    servos: Servos::List(vec![3]),
                    target: Target::By(-250),
                    at: (),
                },
            ],
        };
        assert_eq!(c.to_string(), "move 1,2 to 500, 3 by -250");
        let c = Command::Prop {
            prop: PropCmd::Maxpos,
            servos: Servos::All(()),
            value: Setting::Default(()),
        };
        assert_eq!(c.to_string(), "maxpos all default");
        assert_eq!(
            Command::Power {
                servos: Servos::All(()),
                level: Level::Percent(60)
            }
            .to_string(),
            "power all 60"
        );
    }
}
