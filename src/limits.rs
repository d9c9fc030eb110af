//! Resource limits for running programs, untrusted ones included
//! (`docs/limits.md`): the size of one string, list or map; the total
//! heap (`--max-memory`); steps (`--max-steps`) and wall time
//! (`--timeout`).
//!
//! An operation that would make a value too big, or the heap bigger than
//! `--max-memory`, is refused *before* it allocates: call sites ask
//! [`check_str`], [`check_items`] or [`check_alloc`] with the size they
//! are about to build. The heap is measured by [`CountingAlloc`], the
//! global allocator of the `rsx` binary; where it is not installed (a
//! library user, the in-process tests) the heap reads 0 and only the
//! per-value limits apply. A program that grows slowly (a `push` loop) is
//! stopped by the heap check of its [`Budget`], which runs every
//! [`TICK`] steps with the step and time checks.
//! Before the heap check refuses anything it lets the cycle collector
//! (`value::cycles`, installed with [`set_reclaim`]) free what only
//! reference cycles hold.
//!
//! Every refusal is a [`Limit`], which becomes an ordinary catchable
//! run-time error with the span of the operation (`value::error`). The
//! step and time limits stay exhausted: a `catch` may report them, but
//! every later step fails again, so a program cannot outrun its budget.
//!
//! Uses only `std` and `source` (for spans): `value::error` makes a
//! [`Limit`] a run-time error, and the VM counts the steps (`vm::step`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use crate::source::Span;
use crate::sync::Interrupt;

/// Longest string, in bytes (256 MiB).
pub const MAX_STR_BYTES: usize = 256 << 20;
/// Most items in one list or entries in one map.
pub const MAX_ITEMS: usize = 50_000_000;
/// `--max-memory` when none is given: 2 GiB.
pub const DEFAULT_MAX_MEMORY: usize = 2 << 30;
/// Steps between two checks of the budget (and of Ctrl-C).
pub const TICK: u32 = 1024;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static MAX_MEMORY: AtomicUsize = AtomicUsize::new(DEFAULT_MAX_MEMORY);

/// The system allocator, counting the bytes in use (see [`heap_in_use`]).
/// Installed by the `rsx` binary with `#[global_allocator]`.
pub struct CountingAlloc;

// SAFETY: every call goes to `System` with the same arguments; the
// counter only records sizes of blocks `System` handed out.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            IN_USE.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc_zeroed(layout);
        if !p.is_null() {
            IN_USE.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = System.realloc(ptr, layout, new_size);
        if !p.is_null() {
            if new_size >= layout.size() {
                IN_USE.fetch_add(new_size - layout.size(), Ordering::Relaxed);
            } else {
                IN_USE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

/// What frees unreachable memory before an allocation is refused (the
/// cycle collector, `value::cycles`, installed by the VM): true when it
/// freed some.
static RECLAIM: OnceLock<fn() -> bool> = OnceLock::new();

/// Installs the function that frees unreachable memory before
/// `--max-memory` refuses an allocation (the first one installed stays).
pub fn set_reclaim(f: fn() -> bool) {
    let _ = RECLAIM.set(f);
}

/// Whether the heap is over `max` after freeing what can be freed.
fn over(more: usize, max: usize) -> bool {
    if heap_in_use().saturating_add(more) <= max {
        return false;
    }
    let freed = RECLAIM.get().is_some_and(|f| f());
    !freed || heap_in_use().saturating_add(more) > max
}

/// Bytes of heap in use now (0 without [`CountingAlloc`]).
pub fn heap_in_use() -> usize {
    IN_USE.load(Ordering::Relaxed)
}

/// The heap limit of this process (`--max-memory`).
pub fn max_memory() -> usize {
    MAX_MEMORY.load(Ordering::Relaxed)
}

/// Sets the heap limit of this process. Every program in the process
/// (the robots of a scenario) shares it.
pub fn set_max_memory(bytes: usize) {
    MAX_MEMORY.store(bytes, Ordering::Relaxed);
}

/// A limit a program reached: a catchable run-time error at `span`.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    pub message: String,
    pub hint: String,
    pub span: Span,
}

/// A size for messages: `512 MiB`, `1.5 GiB`, `12 KiB`, `40 bytes`.
fn mib(bytes: usize) -> String {
    let b = bytes as f64;
    let (k, m, g) = (1024.0, 1024.0 * 1024.0, 1024.0 * 1024.0 * 1024.0);
    if b >= g {
        format!("{:.1} GiB", b / g).replace(".0 ", " ")
    } else if b >= m {
        format!("{:.0} MiB", b / m)
    } else if b >= k {
        format!("{:.0} KiB", b / k)
    } else {
        format!("{bytes} bytes")
    }
}

/// A string of `bytes` bytes may be built.
#[inline]
pub fn check_str(bytes: usize, span: Span) -> Result<(), Limit> {
    if bytes > MAX_STR_BYTES {
        return Err(Limit {
            message: format!(
                "the string would be {} long; a string may be at most {}",
                mib(bytes),
                mib(MAX_STR_BYTES)
            ),
            hint: "this limit protects memory (docs/limits.md)".into(),
            span,
        });
    }
    check_alloc(bytes, span)
}

/// The string `a + b` may be built.
#[inline]
pub fn check_concat_str(a: usize, b: usize, span: Span) -> Result<(), Limit> {
    check_str(a.saturating_add(b), span)
}

/// A list or map (`what`) of `n` items may be built; each item takes
/// `item_bytes` of heap.
#[inline]
pub fn check_items(n: usize, item_bytes: usize, what: &str, span: Span) -> Result<(), Limit> {
    if n > MAX_ITEMS {
        return Err(Limit {
            message: format!("the {what} would have {n} items; the limit is {MAX_ITEMS}"),
            hint: "this limit protects memory (docs/limits.md)".into(),
            span,
        });
    }
    check_alloc(n.saturating_mul(item_bytes), span)
}

/// A list or map (`what`) of `len` items may take one more.
#[inline]
pub fn check_grow(len: usize, what: &str, span: Span) -> Result<(), Limit> {
    if len >= MAX_ITEMS {
        return Err(Limit {
            message: format!("the {what} would have more than {MAX_ITEMS} items, the limit"),
            hint: "this limit protects memory (docs/limits.md)".into(),
            span,
        });
    }
    Ok(())
}

/// `bytes` more of heap may be allocated without passing `--max-memory`.
#[inline]
pub fn check_alloc(bytes: usize, span: Span) -> Result<(), Limit> {
    let max = max_memory();
    if over(bytes, max) {
        return Err(out_of_memory(Some(bytes), heap_in_use(), max, span));
    }
    Ok(())
}

fn out_of_memory(asked: Option<usize>, used: usize, max: usize, span: Span) -> Limit {
    let message = match asked {
        Some(bytes) => format!(
            "out of memory: {} more would pass the limit of {} ({} in use)",
            mib(bytes),
            mib(max),
            mib(used)
        ),
        None => format!(
            "out of memory: the program uses {}, more than the limit of {}",
            mib(used),
            mib(max)
        ),
    };
    Limit {
        message,
        hint: "`--max-memory` sets the limit (docs/limits.md)".into(),
        span,
    }
}

/// What bounds one run: its steps and wall time, and the process's heap.
/// A step is one loop iteration, one call or one macro repetition.
#[derive(Debug)]
pub struct Budget {
    /// Steps left before the next [`Budget::refill`].
    fuel: u32,
    /// The fuel given at the last refill (the steps it stands for).
    chunk: u32,
    used: u64,
    max_steps: Option<u64>,
    timeout: Option<Duration>,
    deadline: Option<Instant>,
    /// Set by the [`Watchdog`] when the time is up.
    expired: Arc<AtomicBool>,
}

impl Default for Budget {
    fn default() -> Budget {
        Budget::new(None, None)
    }
}

impl Budget {
    /// A budget of `max_steps` steps and `timeout` of wall time, both
    /// counted from now (`None`: unlimited).
    pub fn new(max_steps: Option<u64>, timeout: Option<Duration>) -> Budget {
        let mut b = Budget {
            fuel: 1,
            chunk: 1,
            used: 0,
            max_steps,
            timeout,
            deadline: None,
            expired: Arc::new(AtomicBool::new(false)),
        };
        b.restart();
        b
    }

    /// The whole budget again from now (the REPL's next entry).
    pub fn restart(&mut self) {
        self.used = 0;
        self.deadline = self.timeout.and_then(|t| Instant::now().checked_add(t));
        self.expired = Arc::new(AtomicBool::new(false));
        self.chunk = self.next_chunk();
        self.fuel = self.chunk;
    }

    fn next_chunk(&self) -> u32 {
        let left = self.max_steps.map_or(u64::MAX, |m| m.saturating_sub(self.used));
        // One step at a time once the steps are spent: each one fails.
        left.clamp(1, u64::from(TICK)) as u32
    }

    /// Counts one step; true when the budget must be checked
    /// ([`Budget::refill`]) before the step runs.
    #[inline(always)]
    pub fn tick(&mut self) -> bool {
        self.fuel -= 1;
        self.fuel == 0
    }

    /// Whether the next [`Budget::tick`] will ask for a check (a caller
    /// that cannot check then leaves the step to one that can).
    #[inline(always)]
    pub fn due(&self) -> bool {
        self.fuel <= 1
    }

    /// Checks the steps, the time and the heap, and gives the next steps.
    /// `span` is the operation the error points at.
    pub fn refill(&mut self, span: Span) -> Result<(), Limit> {
        self.used = self.used.saturating_add(u64::from(self.chunk));
        self.chunk = self.next_chunk();
        self.fuel = self.chunk;
        if let Some(max) = self.max_steps {
            if self.used > max {
                return Err(Limit {
                    message: format!("the program ran for more than {max} steps"),
                    hint: "`--max-steps` sets the limit (docs/limits.md)".into(),
                    span,
                });
            }
        }
        if self.timed_out() {
            return Err(self.timeout_error(span));
        }
        let max = max_memory();
        if over(0, max) {
            return Err(out_of_memory(None, heap_in_use(), max, span));
        }
        Ok(())
    }

    /// Whether the time is up.
    pub fn timed_out(&self) -> bool {
        self.expired.load(Ordering::Relaxed) || self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// The error for a run that took longer than `--timeout`.
    pub fn timeout_error(&self, span: Span) -> Limit {
        let ms = self.timeout.map_or(0, |t| t.as_millis());
        Limit {
            message: format!("the program ran for longer than {ms} ms"),
            hint: "`--timeout` sets the limit (docs/limits.md)".into(),
            span,
        }
    }

    /// A watchdog for this budget's time limit: it raises `interrupt` when
    /// the time is up, so that a program waiting (for its robot, for a
    /// message) stops too. `None` without a time limit.
    pub fn watchdog(&self, interrupt: Interrupt) -> Option<Watchdog> {
        let deadline = self.deadline?;
        let expired = self.expired.clone();
        let (tx, rx) = mpsc::channel::<()>();
        let spawned = std::thread::Builder::new()
            .name("rsx-timeout".into())
            .spawn(move || {
                let wait = deadline.saturating_duration_since(Instant::now());
                if let Err(mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(wait) {
                    expired.store(true, Ordering::SeqCst);
                    interrupt.raise();
                }
            });
        spawned.ok().map(|handle| Watchdog {
            stop: Some(tx),
            handle: Some(handle),
        })
    }
}

/// Raises an interrupt flag when a run's time is up; dropping it first
/// cancels it.
pub struct Watchdog {
    stop: Option<mpsc::Sender<()>>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        // Dropping the sender wakes the thread, which ends at once.
        drop(self.stop.take());
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// Parses a `--max-memory` value: bytes, or with a unit `K`, `M`, `G`
/// (powers of 1024, `MB`/`MiB` alike).
pub fn parse_size(s: &str) -> Result<usize, String> {
    let t = s.trim();
    let digits = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (num, unit) = t.split_at(digits);
    let n: usize = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size: write bytes or a number with K, M or G (e.g. 512M)"))?;
    let shift = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 0,
        "k" | "kb" | "kib" => 10,
        "m" | "mb" | "mib" => 20,
        "g" | "gb" | "gib" => 30,
        _ => return Err(format!("`{s}` has an unknown unit: use K, M or G (e.g. 512M)")),
    };
    n.checked_mul(1usize << shift)
        .filter(|&b| b > 0)
        .ok_or_else(|| format!("`{s}` is not a usable memory size"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_counted_exactly() {
        for max in [1u64, 5, 1023, 1024, 1025, 5000] {
            let mut b = Budget::new(Some(max), None);
            let mut ran = 0u64;
            let failed = loop {
                if b.tick() && b.refill(Span::default()).is_err() {
                    break true;
                }
                ran += 1;
                if ran > max + 10 {
                    break false;
                }
            };
            assert!(failed, "max {max}");
            assert_eq!(ran, max, "max {max}");
            // Spent stays spent: the next step fails at once.
            assert!(b.tick() && b.refill(Span::default()).is_err());
        }
    }

    #[test]
    fn restart_gives_the_whole_budget_again() {
        let mut b = Budget::new(Some(3), None);
        let mut ok = 0;
        while !(b.tick() && b.refill(Span::default()).is_err()) {
            ok += 1;
        }
        b.restart();
        while !(b.tick() && b.refill(Span::default()).is_err()) {
            ok += 1;
        }
        assert_eq!(ok, 6);
    }

    #[test]
    fn time_runs_out_and_the_watchdog_raises_the_flag() {
        let b = Budget::new(None, Some(Duration::from_millis(30)));
        let flag = Interrupt::new();
        let dog = b.watchdog(flag.clone());
        assert!(!b.timed_out());
        std::thread::sleep(Duration::from_millis(80));
        assert!(b.timed_out());
        assert!(flag.is_raised());
        drop(dog);
        // A cancelled watchdog raises nothing.
        let b = Budget::new(None, Some(Duration::from_millis(30)));
        let flag = Interrupt::new();
        drop(b.watchdog(flag.clone()));
        std::thread::sleep(Duration::from_millis(60));
        assert!(!flag.is_raised());
    }

    #[test]
    fn sizes_are_refused_before_they_are_built() {
        assert!(check_str(10, Span::default()).is_ok());
        let e = check_concat_str(MAX_STR_BYTES, 1, Span::default());
        assert!(e.is_err_and(|l| l.message.contains("at most 256 MiB")));
        assert!(check_concat_str(usize::MAX, usize::MAX, Span::default()).is_err());
        assert!(check_items(MAX_ITEMS + 1, 16, "list", Span::default()).is_err());
        assert!(check_alloc(usize::MAX, Span::default()).is_err());
    }

    #[test]
    fn memory_sizes() {
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("2G"), Ok(2 << 30));
        assert_eq!(parse_size("1 GiB"), Ok(1 << 30));
        assert_eq!(parse_size("4096"), Ok(4096));
        assert!(parse_size("0").is_err());
        assert!(parse_size("lots").is_err());
        assert!(parse_size("5T").is_err());
        assert!(parse_size("99999999999999999999G").is_err());
        assert_eq!(mib(2 << 30), "2 GiB");
        assert_eq!(mib(3 << 29), "1.5 GiB");
        assert_eq!(mib(256 << 20), "256 MiB");
        assert_eq!(mib(40), "40 bytes");
    }
}
