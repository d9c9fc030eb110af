//! Every native called directly with fewer arguments than its arity table
//! asks for (the check before a call bypassed): a run-time error, never a
//! panic. This is what protects a native from a wrong arity table.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::host::Host;
use crate::native::{Ctx, NativeDef};
use crate::native::{Engine, Flow};
use crate::robot::clock::VirtualClock;
use crate::robot::pod::PodConfig;
use crate::robot::sim::SimRobot;
use crate::source::{FileId, Span};
use crate::value::error::{RtResult, StopKind};
use crate::value::Value;

/// An engine that runs nothing: just a host with a simulated pod.
struct Bare(Host);

impl Engine for Bare {
    fn host(&mut self) -> &mut Host {
        &mut self.0
    }
    fn then_call(&mut self, _: &Value, _: Vec<Value>) -> bool {
        false
    }
    fn then_macro(&mut self, _: &str, _: i64) -> bool {
        false
    }
    fn resume(&mut self) -> Option<Box<dyn Any>> {
        None
    }
    fn keep(&mut self, _: Box<dyn Any>) {}
}

fn bare() -> Bare {
    let robot = SimRobot::new(PodConfig::classic(), Box::new(VirtualClock::new()));
    Bare(Host::new(Box::new(robot), Box::new(std::io::sink()), 1))
}

/// Calls `def` with `args` and no argument spans; `None` when it panicked.
fn call(def: &NativeDef, args: &[Value]) -> Option<RtResult<Flow>> {
    let span = Span::new(FileId(0), 3, 9);
    let mut engine = bare();
    catch_unwind(AssertUnwindSafe(|| {
        def.call(
            &mut Ctx::new(&mut engine, span, crate::native::ArgSpans::NONE),
            args,
            span,
        )
    }))
    .ok()
}

/// Every builtin and every native of a standard module, with the name a
/// program calls it by.
fn every_native() -> Vec<(String, &'static NativeDef)> {
    let mut all: Vec<_> = super::BUILTINS
        .iter()
        .map(|d| (d.sig.name.to_string(), d))
        .collect();
    for m in super::MODULES {
        all.extend(
            m.natives
                .iter()
                .map(|d| (format!("{}.{}", m.name, d.sig.name), d)),
        );
    }
    all
}

#[test]
fn every_native_refuses_too_few_arguments_without_panicking() {
    let fillers = [Value::Nil, Value::Int(1), Value::str("a"), Value::list(vec![])];
    let mut checked = 0;
    for (name, def) in every_native() {
        for given in 0..def.sig.min_args {
            for filler in &fillers {
                let args = vec![filler.clone(); given];
                let Some(result) = call(def, &args) else {
                    panic!("`{name}` panicked with {given} argument(s) of {}", filler.repr());
                };
                let Err(e) = result else {
                    panic!(
                        "`{name}` returned a value with {given} argument(s) of {}",
                        filler.repr()
                    );
                };
                assert_eq!(e.kind, StopKind::Error, "`{name}`: {}", e.message);
                assert_eq!(e.span, Span::new(FileId(0), 3, 9), "`{name}`: {}", e.message);
                checked += 1;
            }
        }
    }
    // Every table is in: the builtins, world, msg and qlearn.
    assert!(checked > 200, "only {checked} calls checked");
}

#[test]
fn a_missing_argument_is_named_in_the_error() {
    let by_name = |n: &str| {
        every_native()
            .into_iter()
            .find(|(name, _)| name == n)
            .map(|(_, d)| d)
            .unwrap_or_else(|| panic!("no native `{n}`"))
    };
    let cases: &[(&str, Vec<Value>, &str)] = &[
        (
            "push",
            vec![Value::list(vec![])],
            "`push` needs 2 arguments here, but 1 was passed",
        ),
        ("len", vec![], "`len` needs 1 argument here, but 0 were passed"),
        (
            "range",
            vec![],
            "`range` needs 1 argument here, but 0 were passed",
        ),
        (
            "msg.send",
            vec![Value::str("bob")],
            "`send` needs 2 arguments here, but 1 was passed",
        ),
        (
            "msg.expect",
            vec![Value::str("bob"), Value::str("done")],
            "`expect` needs 3 arguments here, but 2 were passed",
        ),
        (
            "world.dist",
            vec![Value::str("a")],
            "`world.dist` needs 2 arguments here, but 1 was passed",
        ),
        (
            "qlearn.train",
            vec![Value::Nil, Value::Nil],
            "`qlearn.train` needs 3 arguments here, but 2 were passed",
        ),
        (
            "start",
            vec![Value::str("bob")],
            "`start` needs 3 arguments here, but 1 was passed",
        ),
    ];
    for (name, args, want) in cases {
        match call(by_name(name), args) {
            Some(Err(e)) => assert_eq!(&e.message, want),
            Some(Ok(v)) => panic!("`{name}` returned {v:?}"),
            None => panic!("`{name}` panicked"),
        }
    }
}

#[test]
fn a_native_given_enough_arguments_still_runs() {
    let len = every_native()
        .into_iter()
        .find(|(name, _)| name == "len")
        .map(|(_, d)| d);
    let result = len.and_then(|d| call(d, &[Value::str("abc")]));
    assert!(
        matches!(result, Some(Ok(Flow::Value(Value::Int(3))))),
        "{result:?}"
    );
}
