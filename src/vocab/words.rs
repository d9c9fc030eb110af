//! The command vocabulary: every Rascal command word and what it is, in
//! one table ([`COMMANDS`]). The lexer, the parser, the firmware's command
//! parser (`rascal::native`), the Nexus's classification of script lines
//! (`rascal::script`), the plain-Rascal writer (the `Display` of a
//! command) and completion all read their words from it; a test checks
//! that each of them knows every row.

/// `minpos`, `maxpos`, `initpos` as a move target (the words of the
/// property commands that set those limits).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PosWord {
    Minpos,
    Maxpos,
    Initpos,
}

impl PosWord {
    /// The property command of the same word.
    pub fn prop(self) -> PropCmd {
        match self {
            PosWord::Minpos => PropCmd::Minpos,
            PosWord::Maxpos => PropCmd::Maxpos,
            PosWord::Initpos => PropCmd::Initpos,
        }
    }

    pub fn text(self) -> &'static str {
        self.prop().text()
    }

    /// The position word of `word` (lower case).
    pub fn from_word(word: &str) -> Option<PosWord> {
        match Verb::from_word(word)? {
            Verb::Prop(p) => p.pos_word(),
            _ => None,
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
        Verb::Switch(self).word()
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
        Verb::Prop(self).word()
    }

    /// The move target of the same word (`to maxpos`), for the limits.
    pub fn pos_word(self) -> Option<PosWord> {
        match self {
            PropCmd::Minpos => Some(PosWord::Minpos),
            PropCmd::Maxpos => Some(PosWord::Maxpos),
            PropCmd::Initpos => Some(PosWord::Initpos),
            PropCmd::Maxspd | PropCmd::Accel | PropCmd::Decel | PropCmd::Accdec | PropCmd::P0pos => None,
        }
    }
}

/// What a command word is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Verb {
    /// `move` (`jump: false`) or `jump`: groups of a list and a target.
    Move {
        jump: bool,
    },
    /// A list and a value or `default`.
    Prop(PropCmd),
    /// A list and `on`/`off` (or a level).
    Switch(SwitchCmd),
    /// `wait n`: the Nexus's own command, not the firmware's.
    Wait,
    /// `pause`: removed from Rascal, always an error.
    Pause,
    Restart,
}

/// One row of the vocabulary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CommandWord {
    pub word: &'static str,
    pub verb: Verb,
}

const fn row(word: &'static str, verb: Verb) -> CommandWord {
    CommandWord { word, verb }
}

/// Every Rascal command word, lower case, in the order of the manual.
/// Adding a command is a row here and a variant of its kind above; the
/// compiler then asks for what the simulated pod (`robot::pod`) does with
/// it.
pub const COMMANDS: &[CommandWord] = &[
    row("move", Verb::Move { jump: false }),
    row("jump", Verb::Move { jump: true }),
    row("maxspd", Verb::Prop(PropCmd::Maxspd)),
    row("accel", Verb::Prop(PropCmd::Accel)),
    row("decel", Verb::Prop(PropCmd::Decel)),
    row("accdec", Verb::Prop(PropCmd::Accdec)),
    row("minpos", Verb::Prop(PropCmd::Minpos)),
    row("maxpos", Verb::Prop(PropCmd::Maxpos)),
    row("initpos", Verb::Prop(PropCmd::Initpos)),
    row("p0pos", Verb::Prop(PropCmd::P0pos)),
    row("invert", Verb::Switch(SwitchCmd::Invert)),
    row("power", Verb::Switch(SwitchCmd::Power)),
    row("digout", Verb::Switch(SwitchCmd::Digout)),
    row("wait", Verb::Wait),
    row("pause", Verb::Pause),
    row("restart", Verb::Restart),
];

impl Verb {
    /// The command's word (empty only for a verb without a row, which the
    /// vocabulary test refuses).
    pub fn word(self) -> &'static str {
        COMMANDS.iter().find(|c| c.verb == self).map_or("", |c| c.word)
    }

    /// The command of a (lower-case) word.
    pub fn from_word(word: &str) -> Option<Verb> {
        COMMANDS.iter().find(|c| c.word == word).map(|c| c.verb)
    }

    /// A firmware command, which a Nexus sends as typed: all but `wait`
    /// and `pause`.
    pub fn native(self) -> bool {
        !matches!(self, Verb::Wait | Verb::Pause)
    }

    /// The word can only start a statement: all but the limits, whose
    /// words are also move targets (`move 1 to maxpos`).
    pub fn statement_only(self) -> bool {
        !matches!(self, Verb::Prop(p) if p.pos_word().is_some())
    }
}

/// The words a Nexus sends to the firmware as typed: a script line that
/// starts with one of them is a native command (docs/nexus.md).
pub fn native_words() -> impl Iterator<Item = &'static str> {
    COMMANDS.iter().filter(|c| c.verb.native()).map(|c| c.word)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every verb: the exhaustive matches make a new variant fail to
    /// compile here until it is listed.
    fn every_verb() -> Vec<Verb> {
        let props = [
            PropCmd::Maxspd,
            PropCmd::Accel,
            PropCmd::Decel,
            PropCmd::Accdec,
            PropCmd::Minpos,
            PropCmd::Maxpos,
            PropCmd::Initpos,
            PropCmd::P0pos,
        ];
        let switches = [SwitchCmd::Invert, SwitchCmd::Power, SwitchCmd::Digout];
        for p in props {
            match p {
                PropCmd::Maxspd
                | PropCmd::Accel
                | PropCmd::Decel
                | PropCmd::Accdec
                | PropCmd::Minpos
                | PropCmd::Maxpos
                | PropCmd::Initpos
                | PropCmd::P0pos => {}
            }
        }
        for s in switches {
            match s {
                SwitchCmd::Invert | SwitchCmd::Power | SwitchCmd::Digout => {}
            }
        }
        let mut out = vec![
            Verb::Move { jump: false },
            Verb::Move { jump: true },
            Verb::Wait,
            Verb::Pause,
            Verb::Restart,
        ];
        for v in &out {
            match v {
                Verb::Move { .. } | Verb::Wait | Verb::Pause | Verb::Restart => {}
                Verb::Prop(_) | Verb::Switch(_) => {}
            }
        }
        out.extend(props.map(Verb::Prop));
        out.extend(switches.map(Verb::Switch));
        out
    }

    #[test]
    fn every_verb_has_one_row_and_every_word_one_verb() {
        for v in every_verb() {
            assert_eq!(COMMANDS.iter().filter(|c| c.verb == v).count(), 1, "{v:?}");
            assert_eq!(Verb::from_word(v.word()), Some(v));
        }
        assert_eq!(COMMANDS.len(), every_verb().len());
        for c in COMMANDS {
            assert_eq!(c.word, c.word.to_ascii_lowercase());
        }
        for w in [PosWord::Minpos, PosWord::Maxpos, PosWord::Initpos] {
            assert_eq!(PosWord::from_word(w.text()), Some(w));
            assert_eq!(w.prop().pos_word(), Some(w));
        }
        assert_eq!(native_words().count(), 14, "the Nexus's 14 native prefixes");
    }
}
