//! One block's variables, found by name in constant time: a program may
//! declare a hundred thousand names in one block, and each declaration and
//! read looks its name up.

use std::collections::HashMap;

use crate::source::Span;

#[derive(Debug)]
pub(super) struct Local {
    pub name: String,
    pub slot: u32,
    pub boxed: bool,
    pub constant: bool,
    /// Where it was declared (for a second definition's message).
    pub span: Span,
    /// Hoisting (`hoist.rs`): the slot is kept for a `let` further down,
    /// not visible yet.
    pub hidden: bool,
    /// Hoisting: a function of this block.
    pub func: bool,
    /// Hoisting: its cell is made when the block starts (a hoisted
    /// function may capture it), so `let` assigns to that cell.
    pub precelled: bool,
}

/// The variables of one block, in the order they were declared. A name
/// may have several entries (each `let` of a captured name gets a cell of
/// its own, reserved hidden when the block starts).
#[derive(Debug, Default)]
pub(super) struct Scope {
    locals: Vec<Local>,
    /// Name → its entries' indices into `locals`, in order.
    index: HashMap<String, Entries>,
}

#[derive(Debug)]
struct Entries {
    first: usize,
    more: Vec<usize>,
}

impl Scope {
    /// The entries of `name`, first declared first.
    pub fn all<'s>(&'s self, name: &str) -> impl DoubleEndedIterator<Item = &'s Local> + 's {
        let e = self.index.get(name);
        let first = e.map(|e| e.first);
        let more = e.map_or(&[][..], |e| &e.more[..]);
        first
            .into_iter()
            .chain(more.iter().copied())
            .filter_map(|i| self.locals.get(i))
    }

    /// The first entry of `name`.
    pub fn find(&self, name: &str) -> Option<&Local> {
        self.locals.get(self.index.get(name)?.first)
    }

    /// The first entry of `name` that `pred` accepts.
    pub fn find_mut_where(&mut self, name: &str, pred: impl Fn(&Local) -> bool) -> Option<&mut Local> {
        let e = self.index.get(name)?;
        let at = std::iter::once(e.first)
            .chain(e.more.iter().copied())
            .find(|&i| self.locals.get(i).is_some_and(&pred))?;
        self.locals.get_mut(at)
    }

    /// The first entry of `name`.
    pub fn find_mut(&mut self, name: &str) -> Option<&mut Local> {
        self.find_mut_where(name, |_| true)
    }

    pub fn push(&mut self, local: Local) {
        let at = self.locals.len();
        match self.index.get_mut(&local.name) {
            Some(e) => e.more.push(at),
            None => {
                self.index.insert(
                    local.name.clone(),
                    Entries {
                        first: at,
                        more: Vec::new(),
                    },
                );
            }
        }
        self.locals.push(local);
    }

    pub fn iter(&self) -> std::slice::Iter<'_, Local> {
        self.locals.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn local(name: &str, slot: u32) -> Local {
        Local {
            name: name.into(),
            slot,
            boxed: false,
            constant: false,
            span: Span::default(),
            hidden: false,
            func: false,
            precelled: false,
        }
    }

    #[test]
    fn names_are_found_by_name_in_declaration_order() {
        let mut s = Scope::default();
        for i in 0..1000 {
            s.push(local(&format!("v{i}"), i));
        }
        assert_eq!(s.find("v731").map(|l| l.slot), Some(731));
        assert!(s.find("w").is_none());
        if let Some(l) = s.find_mut("v3") {
            l.constant = true;
        }
        assert!(s.find("v3").is_some_and(|l| l.constant));
        let order: Vec<u32> = s.iter().take(3).map(|l| l.slot).collect();
        assert_eq!(order, [0, 1, 2]);
        // A second entry of a name: both are kept, in order.
        let mut hidden = local("v5", 2000);
        hidden.hidden = true;
        s.push(hidden);
        let slots: Vec<u32> = s.all("v5").map(|l| l.slot).collect();
        assert_eq!(slots, [5, 2000]);
        assert_eq!(s.find_mut_where("v5", |l| l.hidden).map(|l| l.slot), Some(2000));
        assert_eq!(s.all("v5").rev().find(|l| !l.hidden).map(|l| l.slot), Some(5));
    }
}
