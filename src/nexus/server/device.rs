//! The simulated Usbor device behind `rsx nexus`: one pod's servos (the
//! rsx [`Pod`] model), its motion in real time (pause stops the clock, stop
//! leaves the servos where they are, interpolated linearly in time), and
//! its property and sensor heartbeats, which carry only the tags that
//! changed since the last one (docs/nexus.md, "Scripting").

use std::time::{Duration, Instant};

use crate::nexus::wire::server_msg::{DigIdent, PHb, Pairs, PodIdent, PropTag, SHb, SnsIdent, SrvIdent};
use crate::robot::pod::{Pod, PodConfig, ServoKind, PHYS_MAX, PHYS_MIN};

/// A motion in progress.
#[derive(Clone, Debug)]
struct Motion {
    from: Vec<i64>,
    to: Vec<i64>,
    duration: Duration,
    /// Device time already run (excluding pauses).
    done: Duration,
    /// When it last resumed; `None` while paused.
    resumed: Option<Instant>,
}

impl Motion {
    fn elapsed(&self, now: Instant) -> Duration {
        self.done
            + self
                .resumed
                .map_or(Duration::ZERO, |r| now.saturating_duration_since(r))
    }
}

/// Property values of every servo, per tag (what a `pHb` reports).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Snapshot {
    props: Vec<Vec<i64>>,
    dig: Vec<i64>,
    pse: i64,
}

pub struct Device {
    pub pod: Pod,
    pub paused: bool,
    motion: Option<Motion>,
    last_sent: Option<Snapshot>,
}

impl Device {
    pub fn new(config: PodConfig) -> Device {
        Device {
            pod: Pod::new(config),
            paused: false,
            motion: None,
            last_sent: None,
        }
    }

    pub fn positions(&self) -> Vec<i64> {
        self.pod.servos.iter().map(|s| s.pos).collect()
    }

    /// A command has moved the pod's servos from `from` to their current
    /// positions; the motion takes `duration` of device time.
    pub fn start_motion(&mut self, from: Vec<i64>, duration: Duration, now: Instant) {
        let to = self.positions();
        if duration.is_zero() || from == to {
            self.motion = None;
            return;
        }
        self.motion = Some(Motion {
            from,
            to,
            duration,
            done: Duration::ZERO,
            resumed: (!self.paused).then_some(now),
        });
    }

    /// Device time left of the current motion; `None` while paused with
    /// motion left, zero when there is none.
    pub fn remaining(&self, now: Instant) -> Option<Duration> {
        match &self.motion {
            None => Some(Duration::ZERO),
            Some(m) => {
                let left = m.duration.saturating_sub(m.elapsed(now));
                if m.resumed.is_none() && !left.is_zero() {
                    None
                } else {
                    Some(left)
                }
            }
        }
    }

    pub fn pause(&mut self, now: Instant) {
        self.paused = true;
        if let Some(m) = &mut self.motion {
            if let Some(r) = m.resumed.take() {
                m.done += now.saturating_duration_since(r);
            }
        }
    }

    pub fn unpause(&mut self, now: Instant) {
        self.paused = false;
        if let Some(m) = &mut self.motion {
            if m.resumed.is_none() {
                m.resumed = Some(now);
            }
        }
    }

    /// The motion has run its course.
    pub fn finish_motion(&mut self) {
        self.motion = None;
    }

    /// Stops the servos where they are now.
    pub fn stop_motion(&mut self, now: Instant) {
        let here = self.reported_positions(now);
        for (s, p) in self.pod.servos.iter_mut().zip(here) {
            s.pos = p;
        }
        self.motion = None;
    }

    /// Positions as the servos stand now (interpolated during a motion).
    pub fn reported_positions(&self, now: Instant) -> Vec<i64> {
        let Some(m) = &self.motion else {
            return self.positions();
        };
        let f = (m.elapsed(now).as_secs_f64() / m.duration.as_secs_f64().max(1e-9)).clamp(0.0, 1.0);
        m.from
            .iter()
            .zip(&m.to)
            .map(|(&a, &b)| a + ((b - a) as f64 * f).round() as i64)
            .collect()
    }

    fn snapshot(&self, now: Instant) -> Snapshot {
        let pos = self.reported_positions(now);
        let mut props = vec![Vec::with_capacity(pos.len()); PropTag::ALL.len()];
        for (s, p) in self.pod.servos.iter().zip(pos) {
            let pinned = p == s.minpos || p == s.maxpos;
            let vals = [
                p,
                s.minpos,
                s.maxpos,
                s.initpos,
                s.p0pos,
                s.maxspd,
                s.accel,
                s.decel,
                i64::from(s.invert),
                i64::from(pinned),
                s.power,
                0,
            ];
            for (list, v) in props.iter_mut().zip(vals) {
                list.push(v);
            }
        }
        Snapshot {
            props,
            dig: self.pod.digouts.iter().map(|&d| i64::from(d)).collect(),
            pse: i64::from(self.paused),
        }
    }

    /// A property heartbeat: every tag when `full`, else only the tags that
    /// changed since the last one (`None` when nothing changed).
    pub fn phb(&mut self, pod_id: i64, now: Instant, ubt: i64, full: bool) -> Option<PHb> {
        let snap = self.snapshot(now);
        let last = self.last_sent.as_ref().filter(|_| !full);
        if last == Some(&snap) {
            return None;
        }
        let pairs = |v: &[i64]| -> Pairs { v.iter().enumerate().map(|(i, &x)| (i as i64 + 1, x)).collect() };
        let mut h = PHb {
            pod: pod_id,
            pse: Some(snap.pse),
            ubt: Some(ubt),
            ..PHb::default()
        };
        for (k, (t, now)) in PropTag::ALL.into_iter().zip(&snap.props).enumerate() {
            if last.is_none_or(|l| l.props.get(k) != Some(now)) {
                h.props.push((t, pairs(now)));
            }
        }
        if last.is_none_or(|l| l.dig != snap.dig) {
            h.dig = Some(pairs(&snap.dig));
        }
        self.last_sent = Some(snap);
        Some(h)
    }

    /// A sensor heartbeat (the simulated sensors always read 0).
    pub fn shb(&self, pod_id: i64, ubt: i64) -> SHb {
        SHb {
            pod: pod_id,
            sns: Some((1..=self.pod.config.sensors as i64).map(|i| (i, 0)).collect()),
            ubt: Some(ubt),
        }
    }
}

/// The identity of one pod as `idUb` reports it. `out_port` and `adc_port`
/// count the Usbor's ports across pods.
pub fn pod_ident(id: i64, config: &PodConfig, out_port: &mut i64, adc_port: &mut i64) -> PodIdent {
    let next = |p: &mut i64| {
        *p += 1;
        *p
    };
    let servos = config
        .servos
        .iter()
        .enumerate()
        .map(|(i, s)| SrvIdent {
            id: i as i64 + 1,
            typ: if s.kind == ServoKind::Jump { 2 } else { 3 },
            port: next(out_port),
            cflg: 0,
            rflg: 127,
            pmin: PHYS_MIN,
            pmax: PHYS_MAX,
        })
        .collect();
    let digouts = (1..=config.digouts as i64)
        .map(|d| DigIdent {
            id: d,
            typ: 1,
            port: next(out_port),
            cflg: 0,
        })
        .collect();
    let sensors = (1..=config.sensors as i64)
        .map(|s| SnsIdent {
            id: s,
            typ: 4,
            port: next(adc_port),
        })
        .collect();
    PodIdent {
        id,
        name: format!("Pod{id}"),
        servos,
        digouts,
        sensors,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rascal::native;

    #[test]
    fn motion_pause_stop_and_heartbeats() {
        let mut d = Device::new(PodConfig::classic());
        let t0 = Instant::now();
        let full = d.phb(1, t0, 0, true).unwrap();
        assert_eq!(full.props.len(), 12);
        assert!(d.phb(1, t0, 0, false).is_none());
        let from = d.positions();
        let ms = native::run(&mut d.pod, "move 1 to 1000").unwrap();
        d.start_motion(from, Duration::from_millis(ms), t0);
        assert_eq!(d.remaining(t0), Some(Duration::from_millis(700)));
        let mid = t0 + Duration::from_millis(350);
        assert_eq!(d.reported_positions(mid)[0], 500);
        d.pause(mid);
        let later = mid + Duration::from_secs(5);
        assert_eq!(d.remaining(later), None);
        assert_eq!(d.reported_positions(later)[0], 500);
        d.unpause(later);
        assert_eq!(d.remaining(later), Some(Duration::from_millis(350)));
        let h = d.phb(1, later, 7, false).unwrap();
        assert_eq!(
            h.props[0],
            (
                PropTag::Pos,
                vec![(1, 500), (2, 0), (3, 0), (4, 0), (5, 0), (6, 0)]
            )
        );
        assert!(h.props.iter().all(|(t, _)| *t == PropTag::Pos));
        d.stop_motion(later + Duration::from_millis(175));
        assert_eq!(d.pod.servos[0].pos, 750);
        assert_eq!(d.remaining(later), Some(Duration::ZERO));
    }

    #[test]
    fn identity_ports() {
        let (mut o, mut a) = (0, 0);
        let p1 = pod_ident(1, &PodConfig::classic(), &mut o, &mut a);
        let p2 = pod_ident(2, &PodConfig::classic(), &mut o, &mut a);
        assert_eq!(p1.digouts[1].port, 8);
        assert_eq!(p2.servos[0].port, 9);
        assert_eq!(p2.sensors[7].port, 16);
    }
}
