//! Wakes a hub link's background reader when its connection has data —
//! but only while the program is not reading the connection itself.
//!
//! The program reads the connection in `recv`; the background reader reads
//! it the rest of the time (so a `halt` stops a program in the middle of a
//! motion). A reader that blocked on the socket itself would wake for
//! every message the program reads, and would have to be woken for every
//! `recv` that ends. Instead the connection is registered with a poller
//! (epoll, kqueue) only while the program is outside `recv`: the program
//! takes it out when `recv` starts and puts it back when it ends (one
//! system call each, no thread woken), and the background reader waits on
//! the poller. Putting a connection back that has data reports it at once,
//! so nothing that came meanwhile waits; [`Watch::wake`] wakes the reader
//! for what is already buffered, and on close.
//!
//! Where there is no such poller (not Unix) the reader looks every 2 ms.
//!
//! Uses mio only.

#[cfg(unix)]
pub use poller::{new, Waiter, Watch};

#[cfg(not(unix))]
pub use polling::{new, Waiter, Watch};

#[cfg(unix)]
mod poller {
    use std::os::fd::{AsRawFd, RawFd};
    use std::sync::{Mutex, MutexGuard};
    use std::time::Duration;

    use mio::unix::SourceFd;
    use mio::{Events, Interest, Poll, Registry, Token, Waker};

    const CONNECTION: Token = Token(0);
    const WAKE: Token = Token(1);

    /// The program's side: registers and unregisters the connection.
    pub struct Watch {
        registry: Registry,
        waker: Waker,
        state: Mutex<State>,
    }

    struct State {
        /// The connection now (its read side), if any.
        fd: Option<RawFd>,
        /// Whether it is registered.
        armed: bool,
    }

    /// The background reader's side.
    pub struct Waiter {
        poll: Poll,
        events: Events,
    }

    pub fn new() -> std::io::Result<(Watch, Waiter)> {
        let poll = Poll::new()?;
        let registry = poll.registry().try_clone()?;
        let waker = Waker::new(poll.registry(), WAKE)?;
        Ok((
            Watch {
                registry,
                waker,
                state: Mutex::new(State {
                    fd: None,
                    armed: false,
                }),
            },
            Waiter {
                poll,
                events: Events::with_capacity(4),
            },
        ))
    }

    impl Watch {
        fn lock(&self) -> MutexGuard<'_, State> {
            // Nothing panics while holding it.
            crate::sync::lock(&self.state)
        }

        /// Watches a new connection (unregistered until [`arm`](Self::arm)).
        pub fn attach(&self, conn: &impl AsRawFd) {
            let mut s = self.lock();
            self.unregister(&mut s);
            s.fd = Some(conn.as_raw_fd());
        }

        /// Forgets the connection (before it is closed).
        pub fn detach(&self) {
            let mut s = self.lock();
            self.unregister(&mut s);
            s.fd = None;
        }

        fn unregister(&self, s: &mut State) {
            if let (Some(fd), true) = (s.fd, s.armed) {
                let _ = self.registry.deregister(&mut SourceFd(&fd));
            }
            s.armed = false;
        }

        /// The program leaves the connection to the background reader.
        /// Returns false when the poller refused it (the reader must then
        /// be woken to look for itself).
        pub fn arm(&self) -> bool {
            let mut s = self.lock();
            let Some(fd) = s.fd else { return true };
            if s.armed {
                return true;
            }
            match self
                .registry
                .register(&mut SourceFd(&fd), CONNECTION, Interest::READABLE)
            {
                Ok(()) => {
                    s.armed = true;
                    true
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    s.armed = true;
                    true
                }
                Err(_) => false,
            }
        }

        /// The program reads the connection itself from now on.
        pub fn disarm(&self) {
            let mut s = self.lock();
            self.unregister(&mut s);
        }

        /// The background reader is done with what it was woken for: any
        /// data the connection has now is reported again.
        pub fn rearm(&self) {
            let s = self.lock();
            if let (Some(fd), true) = (s.fd, s.armed) {
                let _ = self
                    .registry
                    .reregister(&mut SourceFd(&fd), CONNECTION, Interest::READABLE);
            }
        }

        /// Wakes the background reader.
        pub fn wake(&self) {
            let _ = self.waker.wake();
        }
    }

    impl Waiter {
        /// Waits up to `d` for the connection to have data or for a wake;
        /// false when the time ran out with neither.
        pub fn wait(&mut self, d: Duration) -> bool {
            match self.poll.poll(&mut self.events, Some(d)) {
                Ok(()) => !self.events.is_empty(),
                // Interrupted: look anyway.
                Err(_) => true,
            }
        }
    }
}

#[cfg(not(unix))]
mod polling {
    use std::time::Duration;

    pub struct Watch;
    pub struct Waiter;

    pub fn new() -> std::io::Result<(Watch, Waiter)> {
        Ok((Watch, Waiter))
    }

    impl Watch {
        pub fn attach<T>(&self, _conn: &T) {}
        pub fn detach(&self) {}
        pub fn arm(&self) -> bool {
            true
        }
        pub fn disarm(&self) {}
        pub fn rearm(&self) {}
        pub fn wake(&self) {}
    }

    impl Waiter {
        /// Sleeps a little; the reader then looks.
        pub fn wait(&mut self, d: Duration) -> bool {
            std::thread::sleep(d.min(Duration::from_millis(2)));
            true
        }
    }
}
