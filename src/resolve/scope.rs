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

/// The variables of one block, in the order they were declared; a name
/// is declared at most once per block (a second `let` reuses the first).
#[derive(Debug, Default)]
pub(super) struct Scope {
    locals: Vec<Local>,
    /// Name → index into `locals`.
    index: HashMap<String, usize>,
}

impl Scope {
    pub fn find(&self, name: &str) -> Option<&Local> {
        self.locals.get(*self.index.get(name)?)
    }

    pub fn find_mut(&mut self, name: &str) -> Option<&mut Local> {
        self.locals.get_mut(*self.index.get(name)?)
    }

    /// Adds a variable whose name the block does not have yet.
    pub fn push(&mut self, local: Local) {
        self.index.insert(local.name.clone(), self.locals.len());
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
    }
}
