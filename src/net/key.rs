//! Random keys: the resume key that lets a robot take its name back after
//! a lost connection, and the session number of its tracked messages.
//!
//! Uses only the standard library.

use std::sync::atomic::Ordering;

/// A fresh random key (32 hex digits): the std hasher's per-process random
/// keys over the clock, the process id and a counter — unguessable by
/// another client, though not meant for cryptography.
pub fn session_key() -> String {
    use std::hash::{BuildHasher, Hasher};
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let mut out = String::with_capacity(32);
    for half in 0..2u8 {
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u128(
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos())
                .unwrap_or(0),
        );
        h.write_u32(std::process::id());
        h.write_u64(n);
        h.write_u8(half);
        out.push_str(&format!("{:016x}", h.finish()));
    }
    out
}
