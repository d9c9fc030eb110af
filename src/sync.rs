//! Locks shared between threads and tasks: the one rule for a poisoned
//! lock. Every update made under these locks is one step (an insert, a
//! remove, a field set), so the data stays consistent even when a thread
//! panicked while holding the lock; the lock is used as it is rather than
//! spreading the panic to every other connection or robot. The
//! interrupt flag that stops a program wakes its sleepers with them
//! ([`Interrupt`], in `interrupt`).
//!
//! Uses only the standard library.

mod interrupt;

pub use interrupt::{Interrupt, Wake, Woke};

use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::Duration;

/// Locks `m`, poisoned or not.
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Waits on `cv` for at most `dur` and gives the guard back, poisoned or
/// not (the caller looks at its condition again either way).
pub fn wait_timeout<'a, T>(cv: &Condvar, guard: MutexGuard<'a, T>, dur: Duration) -> MutexGuard<'a, T> {
    match cv.wait_timeout(guard, dur) {
        Ok((g, _)) => g,
        Err(e) => e.into_inner().0,
    }
}

/// Waits on `cv` until it is signalled (or wakes spuriously) and gives the
/// guard back, poisoned or not.
pub fn wait<'a, T>(cv: &Condvar, guard: MutexGuard<'a, T>) -> MutexGuard<'a, T> {
    cv.wait(guard).unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn a_poisoned_lock_is_used_as_it_is() {
        let m = Arc::new(Mutex::new(1));
        let m2 = m.clone();
        let _ = std::thread::spawn(move || {
            let mut g = m2.lock().unwrap();
            *g = 2;
            panic!("poison it");
        })
        .join();
        assert!(m.is_poisoned());
        assert_eq!(*lock(&m), 2);
        let cv = Condvar::new();
        let g = wait_timeout(&cv, lock(&m), Duration::from_millis(1));
        assert_eq!(*g, 2);
    }
}
