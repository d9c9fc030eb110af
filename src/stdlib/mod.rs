//! The standard library: builtins that are always in scope, and the
//! modules a program can `import` (their rsx-level source and docs live in
//! `stdlib/NAME.rsx`, their native half here).

/// One native function: `native!("name", min_args, max_args, function)`,
/// `max_args` `None` for any number; `native!(flow "name", ...)` for one
/// that returns a [`Flow`](crate::value::native::Flow) (it may ask for a
/// call first, or to suspend).
macro_rules! native {
    ($name:literal, $min:expr, $max:expr, $f:path) => {
        $crate::value::NativeDef {
            name: $name,
            min_args: $min,
            max_args: $max,
            func: $crate::value::native::NativeFn::Value($f),
        }
    };
    (flow $name:literal, $min:expr, $max:expr, $f:path) => {
        $crate::value::NativeDef {
            name: $name,
            min_args: $min,
            max_args: $max,
            func: $crate::value::native::NativeFn::Flow($f),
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

use crate::value::NativeDef;

pub use self::core::BUILTINS;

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

pub fn builtin(name: &str) -> Option<&'static NativeDef> {
    BUILTINS.iter().find(|b| b.name == name)
}
