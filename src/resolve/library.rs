//! The natives a program can name, as the resolver is given them: the
//! builtins (always in scope) and the standard modules (`import NAME`),
//! each a name, its rsx source and the signatures of its natives.
//!
//! The resolver binds a name to a signature ([`NativeSig`]: a name, an
//! arity and an id) and checks the arity of a call by it; it never sees
//! the function. Its callers hand it the standard library's table
//! (`stdlib::library()`), a test a table of its own.

use crate::sig::NativeSig;

/// The builtins and the standard modules.
#[derive(Debug, Default)]
pub struct Library {
    pub builtins: Vec<&'static NativeSig>,
    pub modules: Vec<StdModule>,
}

/// A standard module: its name, its rsx source, and its natives.
#[derive(Debug)]
pub struct StdModule {
    pub name: &'static str,
    pub source: &'static str,
    pub natives: Vec<&'static NativeSig>,
}

impl Library {
    /// The builtin `name`.
    pub fn builtin(&self, name: &str) -> Option<&'static NativeSig> {
        self.builtins.iter().copied().find(|b| b.name == name)
    }

    /// The standard module `name`.
    pub fn module(&self, name: &str) -> Option<&StdModule> {
        self.modules.iter().find(|m| m.name == name)
    }
}
