//! The standard library: builtins that are always in scope, and the
//! modules a program can `import` (their rsx-level source and docs live in
//! `stdlib/NAME.rsx`, their native half here).

/// One native function: `native!("name", min_args, max_args, function)`,
/// `max_args` `None` for any number; `native!(flow "name", ...)` for one
/// that returns a [`Flow`](crate::native::Flow) (it may ask for a
/// call first, or to suspend).
macro_rules! native {
    ($name:literal, $min:expr, $max:expr, $f:path) => {
        $crate::native::NativeDef {
            sig: $crate::sig::NativeSig {
                name: $name,
                min_args: $min,
                max_args: $max,
                id: $crate::sig::NativeId::UNSET,
            },
            func: $crate::native::NativeFn::Value($f),
        }
    };
    (flow $name:literal, $min:expr, $max:expr, $f:path) => {
        $crate::native::NativeDef {
            sig: $crate::sig::NativeSig {
                name: $name,
                min_args: $min,
                max_args: $max,
                id: $crate::sig::NativeId::UNSET,
            },
            func: $crate::native::NativeFn::Flow($f),
        }
    };
}

pub(crate) mod core;
pub mod json;
pub mod msg;
pub mod qlearn;
#[cfg(test)]
mod too_few;
mod world;

use std::sync::OnceLock;

use crate::native::{NativeDef, Natives};
use crate::resolve::{Library, StdModule};

pub use self::core::BUILTINS;

/// Every native, by the table number its rows were given
/// (`native::table`): the builtins are table 0, the natives of
/// `MODULES[i]` table `i + 1`.
pub static NATIVES: Natives = Natives(&[BUILTINS, world::NATIVES, msg::NATIVES, qlearn::NATIVES]);

/// A standard module: rsx source plus native functions.
pub struct ModuleDef {
    pub name: &'static str,
    pub source: &'static str,
    pub natives: &'static [NativeDef],
}

/// Every standard module.
pub static MODULES: &[ModuleDef] = &[
    ModuleDef {
        name: "world",
        source: include_str!("../../stdlib/world.rsx"),
        natives: world::NATIVES,
    },
    ModuleDef {
        name: "msg",
        source: include_str!("../../stdlib/msg.rsx"),
        natives: msg::NATIVES,
    },
    ModuleDef {
        name: "qlearn",
        source: include_str!("../../stdlib/qlearn.rsx"),
        natives: qlearn::NATIVES,
    },
];

pub fn module(name: &str) -> Option<&'static ModuleDef> {
    MODULES.iter().find(|m| m.name == name)
}

/// The names and arities of the builtins and the standard modules, as the
/// resolver is given them (it binds names to signatures and never sees a
/// function: the VM finds those in [`NATIVES`] by their ids).
pub fn library() -> &'static Library {
    static LIBRARY: OnceLock<Library> = OnceLock::new();
    LIBRARY.get_or_init(|| Library {
        builtins: BUILTINS.iter().map(|d| &d.sig).collect(),
        modules: MODULES
            .iter()
            .map(|m| StdModule {
                name: m.name,
                source: m.source,
                natives: m.natives.iter().map(|d| &d.sig).collect(),
            })
            .collect(),
    })
}

pub fn builtin(name: &str) -> Option<&'static NativeDef> {
    BUILTINS.iter().find(|b| b.sig.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_native_is_found_by_its_id() {
        let mut n = 0;
        for def in NATIVES.iter() {
            let found = NATIVES.get(def.sig.id).map(|d| d.sig.name);
            assert_eq!(found, Some(def.sig.name), "{:?}", def.sig);
            n += 1;
        }
        assert!(n > 40, "{n} natives");
        assert_eq!(NATIVES.get(crate::sig::NativeId::UNSET).map(|d| d.sig.name), None);
        // The builtins are table 0, the natives of `MODULES[i]` table i + 1.
        assert!(BUILTINS.iter().all(|d| d.sig.id.table == 0));
        for (i, m) in MODULES.iter().enumerate() {
            assert!(!m.natives.is_empty());
            assert!(
                m.natives.iter().all(|d| usize::from(d.sig.id.table) == i + 1),
                "{}",
                m.name
            );
        }
    }

    #[test]
    fn the_library_holds_every_native_by_name() {
        let lib = library();
        assert_eq!(
            lib.builtin("abs").map(|s| (s.min_args, s.max_args)),
            Some((1, Some(1)))
        );
        assert_eq!(lib.builtins.len(), BUILTINS.len());
        for m in MODULES {
            let sigs = lib.module(m.name).map(|s| s.natives.len());
            assert_eq!(sigs, Some(m.natives.len()), "{}", m.name);
        }
        assert!(lib.module("nope").is_none());
    }
}
