//! A stand-in for the Usbor firmware's parser of native commands (the real
//! one is encrypted; grammar in docs/rascal.md): `move`/`jump` groups,
//! the property commands, `invert`, `power`, `digout`, `restart`. It turns
//! the text into a [`Command`] and runs it on a simulated [`Pod`], or
//! refuses it with a firmware error code and an `ersp` offset (a character
//! offset into the command text).
//!
//! Codes: 104 unknown command word, 508/510 bad servo/digout list,
//! 503/504 servo/digout id not on the pod, 106/105 duplicates, 107 no
//! `to`/`by`, 108 a position word after `by`, 109 another word where a
//! value belongs, 101 a malformed number, 110 not `on`/`off`, 103 junk
//! after the command, 100 an over-long token, 131 `move` on a jump servo,
//! 102 a value the pod refuses (out of range), 130 anything else the pod
//! refuses (an unpowered servo).

use crate::robot::command::{ArgRef, Command, Group, Level, Servos, Setting, Target};
use crate::robot::command::{PosWord, SwitchCmd, Verb};
use crate::robot::pod::{Pod, ServoKind};
use crate::robot::RobotError;

use super::codes;
use super::javastr::{is_java_whitespace, len16};

/// A firmware refusal: code, offset of the offending token in the command
/// text (`ersp`), the token.
pub type FwError = crate::robot::Refusal;

/// Longest token the stand-in accepts.
const MAX_TOKEN: usize = 32;

#[derive(Clone, Debug)]
struct Tok<'a> {
    text: &'a str,
    lc: String,
    off: usize,
}

fn is_word(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

fn tokens(s: &str) -> Vec<Tok<'_>> {
    let mut out = Vec::new();
    let mut it = s.char_indices().peekable();
    let mut off = 0;
    while let Some((i, c)) = it.next() {
        let start_off = off;
        off += c.len_utf16();
        if is_java_whitespace(c) {
            continue;
        }
        let mut end = i + c.len_utf8();
        let signed = (c == '-' || c == '+') && it.peek().is_some_and(|&(_, n)| is_word(n));
        if is_word(c) || signed {
            while let Some(&(j, n)) = it.peek() {
                if !is_word(n) {
                    break;
                }
                it.next();
                off += 1;
                end = j + 1;
            }
        }
        let text = &s[i..end];
        out.push(Tok {
            text,
            lc: text.to_ascii_lowercase(),
            off: start_off,
        });
    }
    out
}

/// Token offsets of a parsed command's arguments, per group: servo items
/// and the value (mirrors the interpreter's argument spans).
pub type ArgOffs = Vec<(Vec<usize>, usize)>;

struct P<'a> {
    toks: Vec<Tok<'a>>,
    i: usize,
    len: usize,
    servos: usize,
    digouts: usize,
}

fn fail(code: i64, t: Option<&Tok<'_>>, len: usize) -> FwError {
    match t {
        Some(t) => FwError {
            code,
            ersp: t.off,
            ert: Some(t.text.to_string()),
        },
        None => FwError {
            code,
            ersp: len,
            ert: None,
        },
    }
}

enum Num {
    Int(i64),
    Bad,
    NotNumber,
}

fn number(t: &Tok<'_>) -> Num {
    let digits = t.text.strip_prefix(['-', '+']).unwrap_or(t.text);
    if !digits.starts_with(|c: char| c.is_ascii_digit()) {
        return Num::NotNumber;
    }
    if !digits.bytes().all(|b| b.is_ascii_digit()) {
        return Num::Bad;
    }
    match t.text.parse::<i64>() {
        Ok(v) if (i64::from(i32::MIN)..=i64::from(i32::MAX)).contains(&v) => Num::Int(v),
        _ => Num::Int(i64::MAX),
    }
}

impl<'a> P<'a> {
    fn peek(&self) -> Option<&Tok<'a>> {
        self.toks.get(self.i)
    }

    fn next(&mut self) -> Option<Tok<'a>> {
        let t = self.toks.get(self.i).cloned();
        self.i += 1;
        t
    }

    fn fail_at(&self, code: i64, t: Option<&Tok<'_>>) -> FwError {
        fail(code, t, self.len)
    }

    fn int(&mut self, t: Option<Tok<'a>>) -> Result<(i64, usize), FwError> {
        let Some(t) = t else {
            return Err(self.fail_at(codes::NUMBER_INVALID, None));
        };
        match number(&t) {
            Num::Int(i64::MAX) => Err(self.fail_at(codes::OUT_OF_RANGE, Some(&t))),
            Num::Int(v) => Ok((v, t.off)),
            Num::Bad => Err(self.fail_at(codes::NUMBER_INVALID, Some(&t))),
            Num::NotNumber if t.text.starts_with(is_word) => {
                Err(self.fail_at(codes::INVALID_OPTION, Some(&t)))
            }
            Num::NotNumber => Err(self.fail_at(codes::NUMBER_INVALID, Some(&t))),
        }
    }

    /// A servo or digout list; `seen` catches duplicates across groups.
    fn list(&mut self, digout: bool, seen: &mut Vec<i64>) -> Result<(Servos, Vec<usize>), FwError> {
        let (count, bad_list, bad_id, dup) = if digout {
            (
                self.digouts,
                codes::INVALID_DIGOUT_LIST,
                codes::INVALID_DIGOUT,
                codes::DUP_DIGOUT,
            )
        } else {
            (
                self.servos,
                codes::INVALID_SERVO_LIST,
                codes::INVALID_SERVO,
                codes::DUP_SERVO,
            )
        };
        let first = self.next();
        let Some(t) = first else {
            return Err(self.fail_at(bad_list, None));
        };
        if t.lc == "all" {
            let all: Vec<i64> = (1..=count as i64).collect();
            if all.iter().any(|n| seen.contains(n)) {
                return Err(self.fail_at(dup, Some(&t)));
            }
            seen.extend(all);
            return Ok((Servos::All(()), vec![t.off]));
        }
        let mut items = Vec::new();
        let mut offs = Vec::new();
        let mut t = t;
        loop {
            let n = match number(&t) {
                Num::Int(v) => v,
                Num::Bad => return Err(self.fail_at(codes::NUMBER_INVALID, Some(&t))),
                Num::NotNumber => return Err(self.fail_at(bad_list, Some(&t))),
            };
            if n < 1 || n > count as i64 {
                return Err(self.fail_at(bad_id, Some(&t)));
            }
            if seen.contains(&n) {
                return Err(self.fail_at(dup, Some(&t)));
            }
            seen.push(n);
            items.push(n);
            offs.push(t.off);
            // A comma joins numbers; a comma before anything else ends the list.
            let more = self.peek().is_some_and(|c| c.text == ",")
                && self
                    .toks
                    .get(self.i + 1)
                    .is_some_and(|n| !matches!(number(n), Num::NotNumber));
            if !more {
                break;
            }
            self.i += 1;
            let Some(n) = self.next() else { break };
            t = n;
        }
        Ok((Servos::List(items), offs))
    }

    fn on_off(&mut self) -> Result<(bool, usize), FwError> {
        let t = self.next();
        match t.as_ref().map(|t| t.lc.as_str()) {
            Some("on") => Ok((true, t.map_or(0, |t| t.off))),
            Some("off") => Ok((false, t.map_or(0, |t| t.off))),
            _ => Err(self.fail_at(codes::STATE_EXPECTED, t.as_ref())),
        }
    }

    fn end(&mut self) -> Result<(), FwError> {
        match self.peek() {
            None => Ok(()),
            Some(t) => Err(self.fail_at(codes::END_EXPECTED, Some(t))),
        }
    }
}

/// Parses one native command against a pod with `servos` servos and
/// `digouts` digouts.
pub fn parse(text: &str, servos: usize, digouts: usize) -> Result<(Command, ArgOffs), FwError> {
    let toks = tokens(text);
    let len = len16(text);
    if let Some(t) = toks.iter().find(|t| len16(t.text) > MAX_TOKEN) {
        return Err(fail(codes::TOKEN_TOO_LONG, Some(t), len));
    }
    let mut p = P {
        toks,
        i: 0,
        len,
        servos,
        digouts,
    };
    let Some(head) = p.next() else {
        return Err(fail(codes::NOT_RECOGNIZED, None, len));
    };
    let mut offs: ArgOffs = Vec::new();
    let mut seen = Vec::new();
    let cmd = match Verb::from_word(&head.lc) {
        Some(Verb::Move { jump }) => {
            let mut groups = Vec::new();
            loop {
                let (servos, items) = p.list(false, &mut seen)?;
                let kw = p.next();
                let relative = match kw.as_ref().map(|t| t.lc.as_str()) {
                    Some("to") => false,
                    Some("by") => true,
                    _ => return Err(p.fail_at(codes::MOVE_TYPE, kw.as_ref())),
                };
                let vt = p.next();
                let word = vt.as_ref().and_then(|t| PosWord::from_word(&t.lc));
                let voff = vt.as_ref().map_or(len, |t| t.off);
                let target = match word {
                    Some(_) if relative => return Err(p.fail_at(codes::TO_NOT_BY, vt.as_ref())),
                    Some(w) => Target::Word(w, ()),
                    None => {
                        let (v, _) = p.int(vt)?;
                        if relative {
                            Target::By(v)
                        } else {
                            Target::To(v)
                        }
                    }
                };
                groups.push(Group {
                    servos,
                    target,
                    at: (),
                });
                offs.push((items, voff));
                match p.peek() {
                    None => break,
                    Some(t) if t.text == "," => {
                        p.i += 1;
                    }
                    Some(t) => return Err(p.fail_at(codes::END_EXPECTED, Some(t))),
                }
            }
            Command::Move { jump, groups }
        }
        Some(Verb::Prop(prop)) => {
            let (servos, items) = p.list(false, &mut seen)?;
            let vt = p.next();
            let voff = vt.as_ref().map_or(len, |t| t.off);
            let value = if vt.as_ref().is_some_and(|t| t.lc == "default") {
                Setting::Default(())
            } else {
                Setting::Value(p.int(vt)?.0)
            };
            offs.push((items, voff));
            Command::Prop { prop, servos, value }
        }
        Some(Verb::Switch(SwitchCmd::Invert)) => {
            let (servos, items) = p.list(false, &mut seen)?;
            let (on, voff) = p.on_off()?;
            offs.push((items, voff));
            Command::Invert { servos, on }
        }
        Some(Verb::Switch(SwitchCmd::Digout)) => {
            let (list, items) = p.list(true, &mut seen)?;
            let (on, voff) = p.on_off()?;
            offs.push((items, voff));
            Command::Digout { list, on }
        }
        Some(Verb::Switch(SwitchCmd::Power)) => {
            let (servos, items) = p.list(false, &mut seen)?;
            let vt = p.next();
            let voff = vt.as_ref().map_or(len, |t| t.off);
            let level = match vt.as_ref().map(|t| t.lc.as_str()) {
                Some("on") => Level::On,
                Some("off") => Level::Off,
                Some(_) if vt.as_ref().is_some_and(|t| !matches!(number(t), Num::NotNumber)) => {
                    Level::Percent(p.int(vt)?.0)
                }
                _ => return Err(p.fail_at(codes::STATE_EXPECTED, vt.as_ref())),
            };
            offs.push((items, voff));
            Command::Power { servos, level }
        }
        Some(Verb::Restart) => Command::Restart,
        // The Nexus's own words, and words that are no command.
        Some(Verb::Wait | Verb::Pause) | None => return Err(fail(codes::NOT_RECOGNIZED, Some(&head), len)),
    };
    p.end()?;
    Ok((cmd, offs))
}

/// Parses and runs one native command on `pod`; returns its duration in
/// ms of device time. On error the pod is unchanged.
pub fn run(pod: &mut Pod, text: &str) -> Result<u64, FwError> {
    let (cmd, offs) = parse(text, pod.servos.len(), pod.digouts.len())?;
    check_kinds(pod, text, &cmd, &offs)?;
    pod.apply(&cmd).map_err(|e| match e {
        RobotError::Refused { at, .. } => refusal(at, text, &offs),
        // A pod never stops by itself (only a clock does).
        RobotError::Interrupted => refusal(ArgRef::Whole, text, &offs),
    })
}

fn token_at(text: &str, off: usize, code: i64) -> FwError {
    let t = tokens(text).into_iter().find(|t| t.off == off);
    FwError {
        code,
        ersp: off,
        ert: t.map(|t| t.text.to_string()),
    }
}

/// 131 for a `move` of a jump servo (the firmware knows its servo kinds).
pub fn check_kinds(pod: &Pod, text: &str, cmd: &Command, offs: &ArgOffs) -> Result<(), FwError> {
    let Command::Move { jump: false, groups } = cmd else {
        return Ok(());
    };
    for (g, group) in groups.iter().enumerate() {
        let ids: Vec<i64> = match &group.servos {
            Servos::All(()) => (1..=pod.servos.len() as i64).collect(),
            Servos::List(v) => v.clone(),
        };
        for (k, n) in ids.iter().enumerate() {
            let jump_only = n
                .checked_sub(1)
                .and_then(|i| usize::try_from(i).ok())
                .and_then(|i| pod.servos.get(i))
                .is_some_and(|s| s.config.kind == ServoKind::Jump);
            if jump_only {
                let item = offs
                    .get(g)
                    .and_then(|o| o.0.get(k).or(o.0.first()))
                    .copied()
                    .unwrap_or(0);
                return Err(token_at(text, item, codes::WRONG_SERVO_TYPE));
            }
        }
    }
    Ok(())
}

/// The firmware code for a command the simulated pod refused: 102 for a
/// value out of range, 130 for anything else (an unpowered servo), at
/// the argument the pod named.
pub fn refusal(at: ArgRef, text: &str, offs: &ArgOffs) -> FwError {
    let (code, off) = match at {
        ArgRef::Whole => (codes::CANNOT_NOW, None),
        ArgRef::Servo { group, item } => (
            codes::CANNOT_NOW,
            offs.get(group)
                .and_then(|(s, _)| s.get(item).or(s.first()))
                .copied(),
        ),
        ArgRef::Value { group } => (codes::OUT_OF_RANGE, offs.get(group).map(|(_, v)| *v)),
    };
    match off {
        Some(off) => token_at(text, off, code),
        None => FwError {
            code,
            ersp: 0,
            ert: None,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::pod::PodConfig;

    fn code(text: &str) -> (i64, usize, Option<String>) {
        let mut pod = Pod::new(PodConfig::classic());
        match run(&mut pod, text) {
            Ok(_) => (0, 0, None),
            Err(e) => (e.code, e.ersp, e.ert),
        }
    }

    #[test]
    fn canonical_text_round_trips() {
        for text in [
            "move 1,2 to 500, 3 by -250",
            "jump 1 to maxpos",
            "move all to initpos",
            "maxpos all default",
            "accdec 1,3 25",
            "invert 6 on",
            "power all 60",
            "power 2 off",
            "digout all off",
            "restart",
        ] {
            let (cmd, _) = parse(text, 6, 2).unwrap();
            assert_eq!(cmd.to_string(), text);
        }
        let (cmd, _) = parse("MOVE 3,4 TO -300,1 to maxpos,  5 by -250", 6, 2).unwrap();
        assert_eq!(cmd.to_string(), "move 3,4 to -300, 1 to maxpos, 5 by -250");
        let (cmd, _) = parse("accel 1, 2 100", 6, 2).unwrap();
        assert_eq!(cmd.to_string(), "accel 1,2 100");
    }

    #[test]
    fn firmware_error_codes() {
        assert_eq!(code("move 1 300"), (107, 7, Some("300".into())));
        assert_eq!(code("move 1 by maxpos"), (108, 10, Some("maxpos".into())));
        assert_eq!(code("digout 1 yes"), (110, 9, Some("yes".into())));
        assert_eq!(code("move 1,1 to 0"), (106, 7, Some("1".into())));
        assert_eq!(code("move 1 to 0, 1 by 5"), (106, 13, Some("1".into())));
        assert_eq!(code("digout 2,2 on"), (105, 9, Some("2".into())));
        assert_eq!(code("power 1 150"), (102, 8, Some("150".into())));
        assert_eq!(code("maxspd 1 0"), (102, 9, Some("0".into())));
        assert_eq!(code("move 1 to 100 2 to 200"), (103, 14, Some("2".into())));
        assert_eq!(code("movearm"), (104, 0, Some("movearm".into())));
        assert_eq!(code("move 99 to 5"), (503, 5, Some("99".into())));
        assert_eq!(code("move 7 to 0"), (503, 5, Some("7".into())));
        assert_eq!(code("move 1 to 1.5").0, 103);
        assert_eq!(code("move 1 to x"), (109, 10, Some("x".into())));
        assert_eq!(code("move 1 to"), (101, 9, None));
        assert_eq!(code("move to 5"), (508, 5, Some("to".into())));
        assert_eq!(code("move 1 to 1500"), (102, 10, Some("1500".into())));
        assert_eq!(code("invert 2 1"), (110, 9, Some("1".into())));
        assert_eq!(code("restart now"), (103, 8, Some("now".into())));
        assert_eq!(
            code("move 1 to 99999999999"),
            (102, 10, Some("99999999999".into()))
        );
        assert_eq!(code("move 1 to 0"), (0, 0, None));
    }

    #[test]
    fn pod_is_unchanged_on_error() {
        let mut pod = Pod::new(PodConfig::classic());
        assert_eq!(run(&mut pod, "move 1 to 1000").unwrap(), 700);
        let before = pod.clone();
        assert!(run(&mut pod, "move 1 to 0, 2 to 5000").is_err());
        assert_eq!(pod, before);
        assert!(run(&mut pod, "power 1 off").is_ok());
        assert_eq!(code_on(&mut pod, "move 1 to 0").0, 130);
    }

    fn code_on(pod: &mut Pod, text: &str) -> (i64, usize) {
        match run(pod, text) {
            Ok(_) => (0, 0),
            Err(e) => (e.code, e.ersp),
        }
    }
}
