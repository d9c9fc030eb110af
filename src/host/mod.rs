//! What a running program touches outside the interpreter: the robot, the
//! output sinks, the random streams, the program's arguments, the stop
//! signals, and extension slots where standard modules keep their state
//! (messaging, Q-learning, ...).
//!
//! The host knows nothing of values or bytecode: the interpreter owns a
//! host and lends it to natives through their context
//! ([`crate::native::Ctx`]). It may use the robot and net layers.

mod ext;
pub mod files;

use std::io::Write;

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::net::HaltSignal;
use crate::robot::Robot;
use crate::sync::Interrupt;

pub use ext::Extensions;

pub struct Host {
    pub robot: Box<dyn Robot>,
    /// Where `print` writes.
    pub out: Box<dyn Write>,
    /// Where `--trace` lines go, when tracing.
    pub trace: Option<Box<dyn Write>>,
    /// The program's own random stream (`random()`).
    pub rng: ChaCha8Rng,
    pub seed: u64,
    /// Random streams handed out so far to natives that need a generator
    /// of their own (`qlearn.train`: stream n of `seed` for its n-th call).
    pub streams: u64,
    /// The program's command-line arguments (`args()`).
    pub args: Vec<String>,
    /// Set to stop the program at its next step (Ctrl-C, a halt).
    pub interrupt: Interrupt,
    /// Set when the whole system must halt (a `halt` message).
    pub halt: HaltSignal,
    /// State of standard modules, one slot per type.
    pub ext: Extensions,
    /// Where relative file names point, and whether writing is allowed.
    pub files: files::Files,
    /// The steps and time the program may still use, and the heap check
    /// (see `vm::step`).
    pub budget: crate::limits::Budget,
    /// What watches the run (`--record`, `--live`): the standard modules
    /// report their messages and training to it.
    pub observer: Option<crate::robot::observe::Shared>,
}

impl Host {
    pub fn new(robot: Box<dyn Robot>, out: Box<dyn Write>, seed: u64) -> Host {
        let interrupt = Interrupt::new();
        Host {
            robot,
            out,
            trace: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            seed,
            streams: 0,
            args: Vec::new(),
            halt: HaltSignal::new(interrupt.clone()),
            interrupt,
            ext: Extensions::default(),
            files: files::Files::default(),
            budget: crate::limits::Budget::default(),
            observer: None,
        }
    }

    /// Whether the program was asked to stop.
    #[inline]
    pub fn interrupted(&self) -> bool {
        self.interrupt.is_raised()
    }

    /// Uses `halt` (shared with whoever may raise it) and its flag.
    pub fn set_halt(&mut self, halt: HaltSignal) {
        self.interrupt = halt.flag();
        self.halt = halt;
    }

    /// Makes `halt` share the given interrupt flag.
    pub fn set_interrupt(&mut self, flag: Interrupt) {
        self.interrupt = flag.clone();
        self.halt = HaltSignal::new(flag);
    }

    /// Flushes the output and trace sinks (a sink that cannot be flushed
    /// has nowhere to report it).
    pub fn flush(&mut self) {
        let _ = self.out.flush();
        if let Some(t) = self.trace.as_mut() {
            let _ = t.flush();
        }
    }
}
