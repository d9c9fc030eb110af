//! Periodic position reports (`--report-every MS`, `report_every` in a
//! scenario file): a decorator of the robot, [`Reporting`], which
//! broadcasts a `position` message whenever MS of robot time have passed
//! since its last one. It checks as each command's robot time is over and
//! as a wait for a message goes on: the interpreter tells the robot so
//! ([`Robot::time_passed`]), and a wait for a message wakes when the next
//! report is due ([`Robot::next_wake`]). Neither the VM nor the `msg`
//! module knows about reports.
//!
//! The report goes over the program's own link, which the messenger and
//! the decorator share: the `msg` module hands the link it opens to
//! [`Reports::attach`] and keeps what that gives back. Before the program
//! joins a hub, and while its link is down, nothing is reported (and no
//! report is owed for that time); the reports due while it was down are
//! counted ([`Reports::counts`], `msg.stats()`). The data of a report ([`position_data`])
//! is also what `msg.position(landmark)` sends.

use std::cell::RefCell;
use std::rc::Rc;
use std::task::Poll;

use serde_json::Value as Json;

use crate::net::link::{Link, LinkError, Received, Tasks};
use crate::net::wire::Message;
use crate::robot::{Robot, RobotError};

/// The report schedule and the link the reports go over, shared by the
/// decorated robot and the messenger (cloning shares it).
#[derive(Clone)]
pub struct Reports(Rc<RefCell<Schedule>>);

struct Schedule {
    /// A report every this many ms of robot time.
    every: i64,
    /// The robot time the next report is due at.
    next: i64,
    link: Option<Box<dyn Link>>,
    /// Which [`Reports::attach`] the link came from: only the messenger's
    /// side of that one drops it.
    attached: u64,
    /// Reports sent, and reports due while the link was down (not sent:
    /// the next one replaces them, but none goes uncounted).
    sent: u64,
    missed: u64,
}

impl std::fmt::Debug for Reports {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0.try_borrow() {
            Ok(s) => write!(f, "Reports(every {} ms, next at {})", s.every, s.next),
            Err(_) => write!(f, "Reports(in use)"),
        }
    }
}

impl Reports {
    /// `robot`, reporting its position every `every` ms of robot time once
    /// it has a link, and the handle its link is given to; `robot` as it is
    /// when there are no reports (`None`, or not more than 0 ms).
    pub fn decorate(robot: Box<dyn Robot>, every: Option<i64>) -> (Box<dyn Robot>, Option<Reports>) {
        match every.filter(|ms| *ms > 0) {
            Some(every) => {
                let reports = Reports(Rc::new(RefCell::new(Schedule {
                    every,
                    next: 0,
                    link: None,
                    attached: 0,
                    sent: 0,
                    missed: 0,
                })));
                let robot = Box::new(Reporting {
                    inner: robot,
                    reports: reports.clone(),
                });
                (robot, Some(reports))
            }
            None => (robot, None),
        }
    }

    /// Reports go over `link` from now on (robot time `now`: the first is
    /// due at once); the link to use instead of it, which shares it with
    /// the reports. A link attached before is dropped.
    pub fn attach(&self, link: Box<dyn Link>, now: i64) -> Box<dyn Link> {
        let name = link.name().to_string();
        if let Ok(mut s) = self.0.try_borrow_mut() {
            s.link = Some(link);
            s.next = now;
            s.attached += 1;
            return Box::new(SharedLink {
                shared: self.clone(),
                name,
                attached: s.attached,
            });
        }
        // Never while a report is being sent; the link then goes unshared.
        link
    }

    /// Sends the report due at robot time `now`, if one is, over a link
    /// that is up: the robot's position as [`position_data`] gives it,
    /// with the landmark the robot stands on.
    fn report_if_due(&self, robot: &dyn Robot, now: i64) -> Result<(), LinkError> {
        let Ok(mut s) = self.0.try_borrow_mut() else {
            return Ok(());
        };
        let s = &mut *s;
        let Some(link) = s.link.as_mut() else {
            return Ok(());
        };
        if now < s.next {
            return Ok(());
        }
        let up = link.connected();
        while s.next <= now {
            s.next = s.next.saturating_add(s.every);
        }
        if !up {
            // Counted, and not owed: the schedule goes on.
            s.missed += 1;
            return Ok(());
        }
        s.sent += 1;
        let here = match (robot.world(), robot.pose()) {
            (Some(w), Some(p)) => w
                .at(p.x, p.y)
                .map_or(Json::Null, |l| Json::String(l.name.clone())),
            _ => Json::Null,
        };
        let msg = Message {
            from: link.name().to_string(),
            to: None,
            kind: "position".to_string(),
            data: position_data(robot, here, Some(link.name()))?,
            time: now,
        };
        link.send(msg)
    }

    /// Reports sent so far, and reports that were due while the link was
    /// down (`msg.stats()`: `reports`, `reports_missed`).
    pub fn counts(&self) -> (u64, u64) {
        self.0.try_borrow().map_or((0, 0), |s| (s.sent, s.missed))
    }

    /// The robot time of the next report, once there is a link.
    fn next(&self) -> Option<i64> {
        let s = self.0.try_borrow().ok()?;
        s.link.as_ref().map(|_| s.next)
    }
}

/// The data of a `position` message: the landmark (or null), the pose of
/// a mobile robot (`x`, `y`, to a thousandth) or the servo positions of an
/// arm, and the robot's name when it has one. A pose that is not a finite
/// number cannot be sent.
pub fn position_data(robot: &dyn Robot, landmark: Json, name: Option<&str>) -> Result<Json, String> {
    let coord = |v: f64| {
        let x = (v * 1000.0).round() / 1000.0;
        serde_json::Number::from_f64(x)
            .map(Json::Number)
            .ok_or_else(|| format!("{x} cannot be sent (not a finite number)"))
    };
    let mut m = serde_json::Map::new();
    m.insert("landmark".into(), landmark);
    if let Some(p) = robot.pose() {
        m.insert("x".into(), coord(p.x)?);
        m.insert("y".into(), coord(p.y)?);
    } else if let Some(pod) = robot.pod() {
        m.insert(
            "servos".into(),
            Json::Array(pod.servos.iter().map(|s| Json::from(s.pos)).collect()),
        );
    }
    if let Some(n) = name {
        m.insert("robot".into(), Json::String(n.to_string()));
    }
    Ok(Json::Object(m))
}

/// The messenger's side of a link shared with the reports.
struct SharedLink {
    shared: Reports,
    /// The link's name (a link keeps the name it opened with).
    name: String,
    /// The [`Schedule::attached`] of the link.
    attached: u64,
}

/// The messenger drops its link: the link goes (and the reports with it),
/// as it would unshared.
impl Drop for SharedLink {
    fn drop(&mut self) {
        let link = match self.shared.0.try_borrow_mut() {
            Ok(mut s) if s.attached == self.attached => s.link.take(),
            _ => None,
        };
        drop(link);
    }
}

/// What a call on a link in use answers (never: the reports use the link
/// only inside a robot call, and no link calls the robot).
const IN_USE: &str = "the link is in use";

impl SharedLink {
    fn with<T>(&self, none: T, f: impl FnOnce(&mut dyn Link) -> T) -> T {
        match self.shared.0.try_borrow_mut() {
            Ok(mut s) => match s.link.as_deref_mut() {
                Some(l) => f(l),
                None => none,
            },
            Err(_) => none,
        }
    }
}

impl Link for SharedLink {
    fn name(&self) -> &str {
        &self.name
    }
    fn connected(&self) -> bool {
        self.with(false, |l| l.connected())
    }
    fn send(&mut self, msg: Message) -> Result<(), LinkError> {
        self.with(Err(LinkError::Failed(IN_USE.into())), |l| l.send(msg))
    }
    fn recv(&mut self, ms: i64) -> Result<Poll<Received>, LinkError> {
        self.with(Err(LinkError::Failed(IN_USE.into())), |l| l.recv(ms))
    }
    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, LinkError> {
        self.with(Err(LinkError::Failed(IN_USE.into())), |l| l.query(robot))
    }
    fn offer(&mut self, tasks: Tasks) -> Result<(), LinkError> {
        self.with(Err(LinkError::Failed(IN_USE.into())), |l| l.offer(tasks))
    }
    fn busy(&self, robot: &str) -> Option<crate::net::tasks::Busy> {
        self.with(None, |l| l.busy(robot))
    }
    fn last_error(&self) -> Option<crate::net::link::LastError> {
        self.with(None, |l| l.last_error())
    }
    fn stats(&self) -> crate::net::inbox::Stats {
        self.with(crate::net::inbox::Stats::default(), |l| l.stats())
    }
    fn real_time(&self) -> bool {
        self.with(true, |l| l.real_time())
    }
    fn close(&mut self) {
        self.with((), |l| l.close())
    }
}

/// A robot that reports its position (see the module's doc); everything
/// else is its inner robot's.
struct Reporting {
    inner: Box<dyn Robot>,
    reports: Reports,
}

impl Robot for Reporting {
    crate::robot::forward::forward!(
        inner: exec, exec_at, exec_native, pos, prop, sensor, now_ms, sleep_ms, stop, label, read_clock, messaging_allowed, waited, macro_start, macro_step, macro_end, reset, pod, servo_count, world, pose, motion, watch_motions,
    );
    fn time_passed(&mut self) -> Result<(), RobotError> {
        self.inner.time_passed()?;
        let now = self.inner.now_ms();
        // The link's stop (Ctrl-C, a halt while a send waited) stays one.
        self.reports
            .report_if_due(&*self.inner, now)
            .map_err(|e| match e {
                LinkError::Interrupted => RobotError::Interrupted,
                e => RobotError::whole(e.to_string()),
            })
    }
    fn next_wake(&self) -> Option<i64> {
        match (self.inner.next_wake(), self.reports.next()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use super::*;
    use crate::robot::command::Command;
    use crate::stop::Stop;

    /// A robot whose clock the test sets.
    struct Still(Rc<Cell<i64>>);

    impl Robot for Still {
        fn exec(&mut self, _: &Command) -> crate::stop::Timed<RobotError> {
            Ok(Poll::Ready(()))
        }
        fn pos(&mut self, _: i64) -> Result<i64, Stop> {
            Ok(0)
        }
        fn prop(&mut self, _: i64, _: &str) -> Result<i64, Stop> {
            Ok(0)
        }
        fn sensor(&mut self, _: i64) -> Result<i64, Stop> {
            Ok(0)
        }
        fn now_ms(&self) -> i64 {
            self.0.get()
        }
        fn sleep_ms(&mut self, ms: i64) -> crate::stop::Timed {
            self.0.set(self.0.get() + ms);
            Ok(Poll::Ready(()))
        }
        fn stop(&mut self) {}
        fn label(&self) -> String {
            "still".into()
        }
    }

    /// What a test link saw.
    #[derive(Default)]
    struct Seen {
        sent: RefCell<Vec<Message>>,
        down: Cell<bool>,
        dropped: Cell<bool>,
    }

    struct TestLink(Rc<Seen>);

    impl Link for TestLink {
        fn name(&self) -> &str {
            "r1"
        }
        fn connected(&self) -> bool {
            !self.0.down.get()
        }
        fn send(&mut self, msg: Message) -> Result<(), LinkError> {
            self.0.sent.borrow_mut().push(msg);
            Ok(())
        }
        fn recv(&mut self, _: i64) -> Result<Poll<Received>, LinkError> {
            Ok(Poll::Ready((None, 0)))
        }
        fn query(&mut self, _: &str) -> Result<Option<Tasks>, LinkError> {
            Ok(None)
        }
        fn offer(&mut self, _: Tasks) -> Result<(), LinkError> {
            Ok(())
        }
        fn close(&mut self) {}
    }

    impl Drop for TestLink {
        fn drop(&mut self) {
            self.0.dropped.set(true);
        }
    }

    fn times(seen: &Seen) -> Vec<i64> {
        seen.sent.borrow().iter().map(|m| m.time).collect()
    }

    #[test]
    fn a_decorated_robot_reports_when_its_time_is_due_over_a_link_that_is_up() {
        let clock = Rc::new(Cell::new(0));
        let (mut robot, reports) = Reports::decorate(Box::new(Still(clock.clone())), Some(500));
        let Some(reports) = reports else {
            panic!("no reports for 500 ms");
        };
        // No link yet: nothing to report, no wake.
        assert_eq!(robot.time_passed(), Ok(()));
        assert_eq!(robot.next_wake(), None);
        clock.set(100);
        let seen = Rc::new(Seen::default());
        let mut link = reports.attach(Box::new(TestLink(seen.clone())), 100);
        assert_eq!(robot.next_wake(), Some(100));
        for t in [100, 300, 600, 700, 1700] {
            clock.set(t);
            assert_eq!(robot.time_passed(), Ok(()));
        }
        // Due at 100, 600, 1100 (1100 and 1600 both passed by 1700: one report).
        assert_eq!(times(&seen), [100, 600, 1700]);
        assert_eq!(robot.next_wake(), Some(2100));
        {
            let sent = seen.sent.borrow();
            let first = &sent[0];
            assert_eq!(
                (first.from.as_str(), first.kind.as_str(), first.to.as_ref()),
                ("r1", "position", None)
            );
            assert_eq!(first.data, serde_json::json!({"landmark": null, "robot": "r1"}));
        }
        // While the link is down no report is sent, and none is owed.
        seen.down.set(true);
        clock.set(2500);
        assert_eq!(robot.time_passed(), Ok(()));
        seen.down.set(false);
        clock.set(2600);
        assert_eq!(robot.time_passed(), Ok(()));
        assert_eq!(times(&seen), [100, 600, 1700, 2600]);
        // The messenger's side is the link itself.
        assert!(link.connected());
        assert_eq!(
            link.send(Message {
                from: "r1".into(),
                to: Some("r2".into()),
                kind: "hello".into(),
                data: serde_json::Value::Null,
                time: 2600,
            }),
            Ok(())
        );
        assert_eq!(seen.sent.borrow().len(), 5);
        // Dropping it drops the link, and the reports stop.
        drop(link);
        assert!(seen.dropped.get());
        clock.set(5000);
        assert_eq!(robot.time_passed(), Ok(()));
        assert_eq!(robot.next_wake(), None);
    }

    #[test]
    fn a_new_link_replaces_the_old_one_and_restarts_the_schedule() {
        let clock = Rc::new(Cell::new(0));
        let (mut robot, reports) = Reports::decorate(Box::new(Still(clock.clone())), Some(1000));
        let Some(reports) = reports else {
            panic!("no reports for 1000 ms");
        };
        let (a, b) = (Rc::new(Seen::default()), Rc::new(Seen::default()));
        let old = reports.attach(Box::new(TestLink(a.clone())), 0);
        assert_eq!(robot.time_passed(), Ok(()));
        clock.set(300);
        let new = reports.attach(Box::new(TestLink(b.clone())), 300);
        assert!(a.dropped.get(), "the old link goes");
        // The old messenger going does not take the new link with it.
        drop(old);
        assert_eq!(robot.time_passed(), Ok(()));
        assert_eq!((times(&a), times(&b)), (vec![0], vec![300]));
        assert!(!b.dropped.get());
        drop(new);
        assert!(b.dropped.get());
    }

    #[test]
    fn no_reports_leave_the_robot_undecorated() {
        for every in [None, Some(0), Some(-5)] {
            let (robot, reports) = Reports::decorate(Box::new(Still(Rc::new(Cell::new(0)))), every);
            assert!(reports.is_none());
            assert_eq!(robot.label(), "still");
        }
    }
}
