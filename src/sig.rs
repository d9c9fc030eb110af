//! The signature of a native function (a builtin, or the native half of a
//! standard module): its name, how many arguments it takes, and its id.
//!
//! Plain data, below the front end and the runtime alike: the resolver
//! binds a name to a signature (from the [`resolve::Library`] it is
//! given), the resolved program's calls and a native value
//! (`Value::Native`) hold one, and none of them knows the function. The
//! runtime finds the function by the id (`native::Natives`), once per
//! call site when the program is lowered.
//!
//! [`resolve::Library`]: crate::resolve::Library

/// Where a native's function is: row `index` of table `table` of the
/// natives (`native::Natives`; table 0 is the builtins, then one per
/// standard module).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct NativeId {
    pub table: u16,
    pub index: u16,
}

impl NativeId {
    /// The id of a signature not yet placed in a table (`native::table`
    /// numbers its rows).
    pub const UNSET: NativeId = NativeId {
        table: u16::MAX,
        index: u16::MAX,
    };
}

/// A native's name, arity and id.
#[derive(Debug, PartialEq, Eq)]
pub struct NativeSig {
    pub name: &'static str,
    pub min_args: usize,
    /// `None`: any number of arguments.
    pub max_args: Option<usize>,
    pub id: NativeId,
}

impl NativeSig {
    /// Whether `n` arguments are acceptable.
    pub fn takes(&self, n: usize) -> bool {
        n >= self.min_args && self.max_args.is_none_or(|m| n <= m)
    }
}
