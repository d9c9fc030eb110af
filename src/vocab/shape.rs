//! The one shape of a motion statement, at every stage of its life.
//!
//! `move 1,2 to x, 3 by 10` is a [`Statement`] of [`Group`]s, each a
//! [`Servos`] list and a [`Target`]; property commands carry a
//! [`Setting`]. The shape is generic over a [`Stage`]: what a value is
//! (an expression in the syntax tree and in the resolved program, a
//! register once lowered, a number in a robot command) and what a written
//! word keeps (its span before evaluation, nothing after). The syntax tree,
//! the resolved program and the compiled code hold a
//! `Statement<their stage>`; a robot command (`robot::command`) is built
//! from `Group`, `Servos` and `Setting` of numbers ([`Num`]). Passing from
//! one stage to the next is [`Statement::map`], which visits the values in
//! the order they are written (the order they are evaluated in).

use std::fmt;

use super::words::{PosWord, PropCmd, SwitchCmd};
use crate::source::Span;

/// What a stage of a motion statement holds.
pub trait Stage: Copy + fmt::Debug + Eq {
    /// A servo number, a position, a setting, a switch or wait value.
    type Value: Clone + fmt::Debug + PartialEq;
    /// Where a word (`all`, `default`) or a group was written: a span
    /// before evaluation, `()` after.
    type At: Copy + fmt::Debug + Eq;
    /// What a position word (`to maxpos`) keeps besides the word: where it
    /// was written (and, in the syntax tree, whether it came after `by`,
    /// which the resolver refuses).
    type WordAt: Copy + fmt::Debug + Eq;
}

/// The stage between the syntax tree and the robot: each value is an
/// argument, numbered in the order it is written. The resolved program
/// keeps the expressions in that order beside the shape (`ir::RobotIr`);
/// the lowering evaluates argument `i` into register `base + i` and keeps
/// the same shape for the `Robot` instruction (`vm::code`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Args;

/// An argument of a motion statement: its number and where it was written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Arg {
    pub index: u32,
    pub span: Span,
}

impl Stage for Args {
    type Value = Arg;
    type At = Span;
    type WordAt = Span;
}

/// The evaluated stage: numbers, nothing kept of where they were written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Num;

impl Stage for Num {
    type Value = i64;
    type At = ();
    type WordAt = ();
}

/// A servo (or digout) list: `all` or items.
#[derive(Clone, Debug, PartialEq)]
pub enum Servos<S: Stage = Num> {
    All(S::At),
    List(Vec<S::Value>),
}

/// Where one group of a `move`/`jump` goes.
#[derive(Clone, Debug, PartialEq)]
pub enum Target<S: Stage = Num> {
    To(S::Value),
    By(S::Value),
    /// `to minpos`, `to maxpos`, `to initpos`: kept as written.
    Word(PosWord, S::WordAt),
}

/// One group of a `move`/`jump`: a list and where it goes.
#[derive(Clone, Debug, PartialEq)]
pub struct Group<S: Stage = Num> {
    pub servos: Servos<S>,
    pub target: Target<S>,
    /// The whole group (the formatter keeps comments between groups).
    pub at: S::At,
}

/// The value of a property command: a value or `default`.
#[derive(Clone, Debug, PartialEq)]
pub enum Setting<S: Stage = Num> {
    Value(S::Value),
    Default(S::At),
}

/// A motion statement before evaluation (the robot command it becomes is
/// `robot::command::Command`, whose switches are typed).
#[derive(Clone, Debug, PartialEq)]
pub enum Statement<S: Stage> {
    Move {
        jump: bool,
        groups: Vec<Group<S>>,
    },
    Prop {
        prop: PropCmd,
        servos: Servos<S>,
        value: Setting<S>,
    },
    /// `invert`, `power`, `digout`: a list and an on/off (or level) value.
    Switch {
        cmd: SwitchCmd,
        list: Servos<S>,
        value: S::Value,
    },
    Wait(S::Value),
    Restart,
}

impl<S: Stage> Eq for Servos<S> where S::Value: Eq {}
impl<S: Stage> Eq for Target<S> where S::Value: Eq {}
impl<S: Stage> Eq for Group<S> where S::Value: Eq {}
impl<S: Stage> Eq for Setting<S> where S::Value: Eq {}
impl<S: Stage> Eq for Statement<S> where S::Value: Eq {}
impl<S: Stage> Copy for Target<S> where S::Value: Copy {}
impl<S: Stage> Copy for Setting<S> where S::Value: Copy {}

/// How a statement passes from stage `A` to stage `B`: what becomes of
/// each value, each written word and each position word.
pub trait Restage<A: Stage, B: Stage> {
    fn value(&mut self, v: &A::Value) -> B::Value;
    fn at(&mut self, at: A::At) -> B::At;
    fn word(&mut self, w: PosWord, at: A::WordAt) -> B::WordAt;
}

impl<A: Stage> Servos<A> {
    pub fn map<B: Stage>(&self, r: &mut impl Restage<A, B>) -> Servos<B> {
        match self {
            Servos::All(at) => Servos::All(r.at(*at)),
            Servos::List(items) => Servos::List(items.iter().map(|v| r.value(v)).collect()),
        }
    }

    /// The items of a list (none for `all`).
    pub fn items(&self) -> &[A::Value] {
        match self {
            Servos::All(_) => &[],
            Servos::List(items) => items,
        }
    }
}

impl<A: Stage> Target<A> {
    pub fn map<B: Stage>(&self, r: &mut impl Restage<A, B>) -> Target<B> {
        match self {
            Target::To(v) => Target::To(r.value(v)),
            Target::By(v) => Target::By(r.value(v)),
            Target::Word(w, at) => Target::Word(*w, r.word(*w, *at)),
        }
    }

    /// The value, unless the target is a position word.
    pub fn value(&self) -> Option<&A::Value> {
        match self {
            Target::To(v) | Target::By(v) => Some(v),
            Target::Word(..) => None,
        }
    }

    /// `by` (relative) rather than `to`.
    pub fn relative(&self) -> bool {
        matches!(self, Target::By(_))
    }
}

impl<A: Stage> Group<A> {
    pub fn map<B: Stage>(&self, r: &mut impl Restage<A, B>) -> Group<B> {
        let at = r.at(self.at);
        let servos = self.servos.map(r);
        Group {
            servos,
            target: self.target.map(r),
            at,
        }
    }
}

impl<A: Stage> Setting<A> {
    pub fn map<B: Stage>(&self, r: &mut impl Restage<A, B>) -> Setting<B> {
        match self {
            Setting::Value(v) => Setting::Value(r.value(v)),
            Setting::Default(at) => Setting::Default(r.at(*at)),
        }
    }

    /// The value, unless it is `default`.
    pub fn value(&self) -> Option<&A::Value> {
        match self {
            Setting::Value(v) => Some(v),
            Setting::Default(_) => None,
        }
    }
}

impl<A: Stage> Statement<A> {
    /// The statement at stage `B`, its values passed through `r` in the
    /// order they are written.
    pub fn map<B: Stage>(&self, r: &mut impl Restage<A, B>) -> Statement<B> {
        match self {
            Statement::Move { jump, groups } => Statement::Move {
                jump: *jump,
                groups: groups.iter().map(|g| g.map(r)).collect(),
            },
            Statement::Prop { prop, servos, value } => {
                let servos = servos.map(r);
                Statement::Prop {
                    prop: *prop,
                    servos,
                    value: value.map(r),
                }
            }
            Statement::Switch { cmd, list, value } => {
                let list = list.map(r);
                Statement::Switch {
                    cmd: *cmd,
                    list,
                    value: r.value(value),
                }
            }
            Statement::Wait(v) => Statement::Wait(r.value(v)),
            Statement::Restart => Statement::Restart,
        }
    }

    /// Every value of the statement, in the order they are written.
    pub fn values(&self) -> Vec<&A::Value> {
        let mut out = Vec::new();
        match self {
            Statement::Move { groups, .. } => {
                for g in groups {
                    out.extend(g.servos.items());
                    out.extend(g.target.value());
                }
            }
            Statement::Prop { servos, value, .. } => {
                out.extend(servos.items());
                out.extend(value.value());
            }
            Statement::Switch { list, value, .. } => {
                out.extend(list.items());
                out.push(value);
            }
            Statement::Wait(v) => out.push(v),
            Statement::Restart => {}
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numbers to their text, and the order the values were seen in.
    struct Show(Vec<i64>);

    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    struct Text;
    impl Stage for Text {
        type Value = String;
        type At = ();
        type WordAt = ();
    }

    impl Restage<Num, Text> for Show {
        fn value(&mut self, v: &i64) -> String {
            self.0.push(*v);
            v.to_string()
        }
        fn at(&mut self, _: ()) {}
        fn word(&mut self, _: PosWord, _: ()) {}
    }

    #[test]
    fn map_visits_values_in_written_order() {
        let s: Statement<Num> = Statement::Move {
            jump: false,
            groups: vec![
                Group {
                    servos: Servos::List(vec![1, 2]),
                    target: Target::To(500),
                    at: (),
                },
                Group {
                    servos: Servos::All(()),
                    target: Target::Word(PosWord::Maxpos, ()),
                    at: (),
                },
                Group {
                    servos: Servos::List(vec![3]),
                    target: Target::By(-5),
                    at: (),
                },
            ],
        };
        let mut show = Show(Vec::new());
        let t = s.map(&mut show);
        assert_eq!(show.0, vec![1, 2, 500, 3, -5]);
        assert_eq!(s.values(), vec![&1, &2, &500, &3, &-5]);
        let Statement::Move { groups, .. } = t else {
            panic!("a move stays a move");
        };
        assert_eq!(groups[2].target, Target::By("-5".to_string()));
        assert_eq!(groups[1].servos, Servos::All(()));
    }
}
