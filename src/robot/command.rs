//! Typed robot commands: what a motion statement becomes once its
//! expressions are evaluated, and their canonical plain-Rascal text
//! (docs/rascal.md: lower case, lists as `1,2,3`, groups joined by `, `).

use std::fmt;

pub use super::shape::{Group, Num, Servos, Setting, Target};

/// The longest `wait` the Robix Nexus accepts, in tenths of a second: it
/// computes the milliseconds in a Java `int`.
pub const MAX_WAIT_TENTHS: i64 = 21_474_836;

/// `minpos`, `maxpos`, `initpos` as a move target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PosWord {
    Minpos,
    Maxpos,
    Initpos,
}

impl PosWord {
    pub fn text(self) -> &'static str {
        match self {
            PosWord::Minpos => "minpos",
            PosWord::Maxpos => "maxpos",
            PosWord::Initpos => "initpos",
        }
    }
}

/// `invert`, `power`, `digout`: the commands that take a list and a
/// switch value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SwitchCmd {
    Invert,
    Power,
    Digout,
}

impl SwitchCmd {
    pub fn text(self) -> &'static str {
        match self {
            SwitchCmd::Invert => "invert",
            SwitchCmd::Power => "power",
            SwitchCmd::Digout => "digout",
        }
    }
}

/// The property commands that take a servo list and a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PropCmd {
    Maxspd,
    Accel,
    Decel,
    Accdec,
    Minpos,
    Maxpos,
    Initpos,
    P0pos,
}

impl PropCmd {
    pub fn text(self) -> &'static str {
        match self {
            PropCmd::Maxspd => "maxspd",
            PropCmd::Accel => "accel",
            PropCmd::Decel => "decel",
            PropCmd::Accdec => "accdec",
            PropCmd::Minpos => "minpos",
            PropCmd::Maxpos => "maxpos",
            PropCmd::Initpos => "initpos",
            PropCmd::P0pos => "p0pos",
        }
    }
}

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
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Command::Move { jump, groups } => {
                f.write_str(if *jump { "jump " } else { "move " })?;
                for (i, g) in groups.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{g}")?;
                }
                Ok(())
            }
            Command::Prop { prop, servos, value } => write!(f, "{} {servos} {value}", prop.text()),
            Command::Invert { servos, on } => write!(f, "invert {servos} {}", on_off(*on)),
            Command::Power { servos, level } => match level {
                Level::On => write!(f, "power {servos} on"),
                Level::Off => write!(f, "power {servos} off"),
                Level::Percent(p) => write!(f, "power {servos} {p}"),
            },
            Command::Digout { list, on } => write!(f, "digout {list} {}", on_off(*on)),
            Command::Wait { tenths } => write!(f, "wait {tenths}"),
            Command::Restart => f.write_str("restart"),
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
