//! A connection's queue of outgoing frames, bounded in bytes, between the
//! tasks that route to it and the one task that writes its socket: the
//! embedded hub's clients and the Nexus server's both use it.
//!
//! Pushing never waits: a frame that does not fit is refused, and the
//! caller cuts the client off (a slow consumer costs the others nothing).
//! The writer gives the room back as the bytes go out.
//!
//! Uses tokio's channels only.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use tokio::sync::mpsc;

/// What an outbox holds: frames that know their size in bytes.
pub trait Measured {
    fn size(&self) -> usize;
}

impl Measured for Arc<[u8]> {
    fn size(&self) -> usize {
        self.len()
    }
}

impl Measured for Arc<str> {
    fn size(&self) -> usize {
        self.len()
    }
}

impl Measured for Vec<u8> {
    fn size(&self) -> usize {
        self.len()
    }
}

/// The routing side (cheap to clone).
pub struct Outbox<T> {
    tx: mpsc::UnboundedSender<T>,
    queued: Arc<AtomicUsize>,
    limit: usize,
}

impl<T> Clone for Outbox<T> {
    fn clone(&self) -> Self {
        Outbox {
            tx: self.tx.clone(),
            queued: self.queued.clone(),
            limit: self.limit,
        }
    }
}

/// The writing side.
pub struct Drain<T> {
    rx: mpsc::UnboundedReceiver<T>,
    queued: Arc<AtomicUsize>,
}

/// A queue of at most `limit` bytes.
pub fn new<T: Measured>(limit: usize) -> (Outbox<T>, Drain<T>) {
    let (tx, rx) = mpsc::unbounded_channel();
    let queued = Arc::new(AtomicUsize::new(0));
    (
        Outbox {
            tx,
            queued: queued.clone(),
            limit,
        },
        Drain { rx, queued },
    )
}

impl<T: Measured> Outbox<T> {
    /// Queues a frame; false when it does not fit (the client is too far
    /// behind) or the writer is gone.
    pub fn push(&self, frame: T) -> bool {
        let n = frame.size();
        let before = self.queued.fetch_add(n, Ordering::Relaxed);
        if before.saturating_add(n) > self.limit {
            self.queued.fetch_sub(n, Ordering::Relaxed);
            return false;
        }
        if self.tx.send(frame).is_err() {
            self.queued.fetch_sub(n, Ordering::Relaxed);
            return false;
        }
        true
    }

    /// Whether the writer is gone (its connection failed to take a write):
    /// a push then fails because the connection is ending, not because
    /// its client does not read.
    pub fn closed(&self) -> bool {
        self.tx.is_closed()
    }

    /// Bytes queued and not written yet.
    pub fn queued(&self) -> usize {
        self.queued.load(Ordering::Relaxed)
    }
}

impl<T: Measured> Drain<T> {
    /// The next frame; `None` once every routing side is dropped.
    pub async fn recv(&mut self) -> Option<T> {
        self.rx.recv().await
    }

    /// The next frame if one is queued now.
    pub fn try_recv(&mut self) -> Option<T> {
        self.rx.try_recv().ok()
    }

    pub fn is_empty(&self) -> bool {
        self.rx.is_empty()
    }

    /// `n` bytes went out: room for more.
    pub fn written(&self, n: usize) {
        self.queued.fetch_sub(n, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_that_does_not_fit_is_refused_at_once_and_room_comes_back_as_it_is_written() {
        let (out, mut drain) = new::<Vec<u8>>(10);
        assert!(out.push(vec![0; 6]));
        assert!(!out.push(vec![0; 6]), "over the limit");
        assert!(out.push(vec![0; 4]));
        assert_eq!(out.queued(), 10);
        let f = drain.try_recv().unwrap();
        drain.written(f.len());
        assert!(out.push(vec![0; 6]));
        assert!(!out.closed());
        drop(drain);
        assert!(!out.push(vec![0; 1]), "the writer is gone");
        assert!(out.closed());
    }
}
