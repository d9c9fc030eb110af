//! [`Readable`]: the program's sleep while it waits in `recv` for a hub
//! connection it reads itself — until the connection has data, the time
//! is up, or [`Readable::wake`] (the interrupt: Ctrl-C, a halt).
//!
//! A read with a timeout cannot be woken, so `recv` used to read in 20 ms
//! slices to look at the interrupt flag: 50 wake-ups a second for a robot
//! that waits a long time for a message. Once a slice has passed with
//! nothing, it sleeps here instead, once: the poller (epoll, kqueue)
//! reports the connection readable or the waker woken.
//!
//! Where there is no such poller (not Unix) it sleeps a slice; the reader
//! then looks.
//!
//! Uses mio only.

#[cfg(unix)]
pub use poller::Readable;

#[cfg(not(unix))]
pub use polling::Readable;

#[cfg(unix)]
mod poller {
    use std::os::fd::AsRawFd;
    use std::sync::Mutex;
    use std::time::Duration;

    use mio::unix::SourceFd;
    use mio::{Events, Interest, Poll, Token, Waker};

    const CONNECTION: Token = Token(0);
    const WAKE: Token = Token(1);

    pub struct Readable {
        /// Used by the one thread that reads in `recv` at a time.
        poll: Mutex<(Poll, Events)>,
        waker: Waker,
    }

    impl Readable {
        pub fn new() -> std::io::Result<Readable> {
            let poll = Poll::new()?;
            let waker = Waker::new(poll.registry(), WAKE)?;
            Ok(Readable {
                poll: Mutex::new((poll, Events::with_capacity(4))),
                waker,
            })
        }

        /// Sleeps up to `d` until `conn` has data (or is closed) or
        /// [`wake`](Self::wake) is called; false when the time ran out
        /// with neither. A wake that came before the sleep ends it at
        /// once.
        pub fn wait(&self, conn: &impl AsRawFd, d: Duration) -> bool {
            let mut g = crate::sync::lock(&self.poll);
            let (poll, events) = &mut *g;
            let fd = conn.as_raw_fd();
            // Registered for this sleep only: a connection that already has
            // data is reported at once, and a new connection needs nothing.
            if poll
                .registry()
                .register(&mut SourceFd(&fd), CONNECTION, Interest::READABLE)
                .is_err()
            {
                return true;
            }
            let r = poll.poll(events, Some(d));
            let _ = poll.registry().deregister(&mut SourceFd(&fd));
            match r {
                Ok(()) => !events.is_empty(),
                // Interrupted by a signal: look anyway.
                Err(_) => true,
            }
        }

        /// Ends a [`wait`](Self::wait) now, or the next one at once.
        pub fn wake(&self) {
            let _ = self.waker.wake();
        }
    }
}

#[cfg(not(unix))]
mod polling {
    use std::time::Duration;

    pub struct Readable;

    impl Readable {
        pub fn new() -> std::io::Result<Readable> {
            Ok(Readable)
        }

        /// Sleeps a slice; the reader then looks.
        pub fn wait<T>(&self, _conn: &T, d: Duration) -> bool {
            std::thread::sleep(d.min(crate::net::inbox::SLICE));
            true
        }

        pub fn wake(&self) {}
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use std::io::Write;
    use std::net::{TcpListener, TcpStream};
    use std::sync::Arc;
    use std::time::{Duration, Instant};

    fn pair() -> (TcpStream, TcpStream) {
        let l = TcpListener::bind("127.0.0.1:0").expect("a loopback listener");
        let a = TcpStream::connect(l.local_addr().expect("its address")).expect("a connection");
        let (b, _) = l.accept().expect("accepted");
        (a, b)
    }

    #[test]
    fn a_wait_ends_when_data_comes_or_a_wake_and_not_before() {
        let r = Readable::new().expect("a poller");
        let (a, mut b) = pair();
        let t = Instant::now();
        assert!(!r.wait(&a, Duration::from_millis(50)), "woke with nothing");
        assert!(t.elapsed() >= Duration::from_millis(50));
        // Data already there: at once.
        b.write_all(b"x").expect("written");
        assert!(r.wait(&a, Duration::from_secs(10)));
        // A wake from another thread ends a long wait.
        let (c, _d) = pair();
        let r = Arc::new(r);
        let waker = {
            let r = r.clone();
            std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(100));
                r.wake();
            })
        };
        let t = Instant::now();
        assert!(r.wait(&c, Duration::from_secs(10)));
        let took = t.elapsed();
        let _ = waker.join();
        assert!(took >= Duration::from_millis(100), "{took:?}");
        assert!(took < Duration::from_secs(5), "slept on past the wake: {took:?}");
    }
}
