//! Training: the paper's Q-learning loop (section 3.2) and its usual
//! extensions, over a [`Rewards`] model, with a seeded ChaCha8 generator.
//!
//! Every episode starts in a uniformly random state and moves until it
//! reaches the goal. Each move picks one of the current state's actions
//! (uniformly at random in the paper's form), and sets
//! `Q(s, a) = R(s, a) + alpha * max Q(s', ·)`. An episode always makes at
//! least one move, so an episode that starts at the goal learns the goal's
//! own row (its self-loop and doors) as the published tutorial does.
//!
//! Random numbers are drawn only with [`below`] and [`unit`] on
//! `next_u64`, so a seed gives the same table on every platform.

use rand_chacha::rand_core::Rng;
use rand_chacha::ChaCha8Rng;

use super::model::{QErr, QResult, Rewards};

/// How to train. The paper's form is `alpha` and `episodes` with the other
/// fields at their defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// The paper's learning parameter (the discount γ): weight of the
    /// future in `R + alpha * max Q(s', ·)`. 0 ≤ alpha ≤ 1.
    pub alpha: f64,
    pub episodes: u64,
    /// Step size: `Q += learning_rate * (target - Q)`; 1 is the paper's
    /// plain assignment. 0 < learning_rate ≤ 1.
    pub learning_rate: f64,
    /// Chance of a random action; otherwise the best one (ties broken at
    /// random). 1 is the paper's always-random exploration.
    pub epsilon: f64,
    /// Most moves per episode; `None`: until the goal.
    pub max_steps: Option<u64>,
    /// Added to the reward of every move (e.g. -1 to prefer short paths).
    pub step_reward: f64,
}

impl Params {
    pub fn paper(alpha: f64, episodes: u64) -> Params {
        Params {
            alpha,
            episodes,
            learning_rate: 1.0,
            epsilon: 1.0,
            max_steps: None,
            step_reward: 0.0,
        }
    }

    /// Checks the ranges, and that training over `model` towards `goal`
    /// cannot run forever.
    pub fn check(&self, model: &Rewards, goal: usize) -> QResult<()> {
        let range = |name: &str, v: f64, ok: bool, want: &str| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(QErr::new(format!("{name} must be {want}, not {v}")))
            }
        };
        range(
            "alpha",
            self.alpha,
            (0.0..=1.0).contains(&self.alpha),
            "between 0 and 1",
        )?;
        range(
            "learning_rate",
            self.learning_rate,
            self.learning_rate > 0.0 && self.learning_rate <= 1.0,
            "above 0 and at most 1",
        )?;
        range(
            "epsilon",
            self.epsilon,
            (0.0..=1.0).contains(&self.epsilon),
            "between 0 and 1",
        )?;
        range("step_reward", self.step_reward, true, "a finite number")?;
        if self.max_steps == Some(0) {
            return Err(QErr::new("max_steps must be at least 1"));
        }
        if self.max_steps.is_some() {
            return Ok(());
        }
        if self.epsilon == 0.0 {
            return Err(QErr::new("with epsilon 0 an episode can circle forever")
                .hint("give max_steps to cap the moves of an episode"));
        }
        let reach = model.reaches(goal);
        let g = &model.graph;
        if let Some(s) = (0..g.len()).find(|&s| !reach[s] && !g.range(s).is_empty()) {
            return Err(QErr::new(format!(
                "the goal \"{}\" cannot be reached from \"{}\", so an episode could move forever",
                g.name(goal),
                g.name(s)
            ))
            .hint("add a door on the way to the goal, or give max_steps to cap the moves of an episode"));
        }
        Ok(())
    }
}

/// A uniform integer in `0..n` (n ≥ 1): Lemire's multiply-and-reject on
/// `next_u64`, exact and portable.
#[inline]
pub fn below(rng: &mut ChaCha8Rng, n: u64) -> u64 {
    let mut m = rng.next_u64() as u128 * n as u128;
    if (m as u64) < n {
        let threshold = n.wrapping_neg() % n;
        while (m as u64) < threshold {
            m = rng.next_u64() as u128 * n as u128;
        }
    }
    (m >> 64) as u64
}

/// A uniform float in `[0, 1)` from the top 53 bits of `next_u64`.
#[inline]
pub fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Moves between calls of the `tick` callback.
pub const TICK: u64 = 4096;

/// What training did.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub q: Vec<f64>,
    /// Total number of Q updates (moves).
    pub updates: u64,
}

/// Trains a Q table. `tick(episode)` is called every [`TICK`] moves; when
/// it returns false training stops and `None` is returned.
pub fn train(
    model: &Rewards,
    goal: usize,
    p: &Params,
    rng: &mut ChaCha8Rng,
    mut tick: impl FnMut(u64) -> bool,
) -> Option<Outcome> {
    let g = &model.graph;
    let n = g.len() as u64;
    let offsets = g.offsets();
    let targets = g.targets();
    let r = &model.r;
    let mut q = vec![0.0f64; targets.len()];
    let paper = p.epsilon >= 1.0 && p.learning_rate == 1.0;
    let max_steps = p.max_steps.unwrap_or(u64::MAX);
    let mut updates: u64 = 0;
    let mut next_tick = TICK;
    for episode in 0..p.episodes {
        let mut s = below(rng, n) as usize;
        let mut steps = 0u64;
        loop {
            let lo = offsets[s] as usize;
            let hi = offsets[s + 1] as usize;
            if lo == hi {
                break;
            }
            let a = if p.epsilon >= 1.0 || unit(rng) < p.epsilon {
                lo + below(rng, (hi - lo) as u64) as usize
            } else {
                greedy(&q, lo, hi, rng)
            };
            let t = targets[a] as usize;
            let tlo = offsets[t] as usize;
            let thi = offsets[t + 1] as usize;
            let future = if tlo == thi {
                0.0
            } else {
                q[tlo..thi].iter().copied().fold(f64::NEG_INFINITY, f64::max)
            };
            let target = r[a] + p.step_reward + p.alpha * future;
            q[a] = if paper {
                target
            } else {
                q[a] + p.learning_rate * (target - q[a])
            };
            updates += 1;
            steps += 1;
            s = t;
            if updates == next_tick {
                next_tick += TICK;
                if !tick(episode) {
                    return None;
                }
            }
            if s == goal || steps >= max_steps {
                break;
            }
        }
    }
    Some(Outcome { q, updates })
}

/// The best action in `lo..hi`, ties broken uniformly at random.
#[inline]
fn greedy(q: &[f64], lo: usize, hi: usize, rng: &mut ChaCha8Rng) -> usize {
    let best = q[lo..hi].iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ties = q[lo..hi].iter().filter(|&&v| v == best).count() as u64;
    let pick = if ties > 1 { below(rng, ties) } else { 0 };
    let mut seen = 0;
    for (i, &v) in q[lo..hi].iter().enumerate() {
        if v == best {
            if seen == pick {
                return lo + i;
            }
            seen += 1;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use std::rc::Rc;

    use rand_chacha::rand_core::SeedableRng;

    use super::*;
    use crate::stdlib::qlearn::model::QTable;

    fn rooms() -> Rewards {
        let doors = [
            ("A", &["E"][..]),
            ("B", &["D", "F"]),
            ("C", &["D"]),
            ("D", &["B", "C", "E"]),
            ("E", &["A", "D", "F"]),
            ("F", &["B", "E", "F"]),
        ];
        let doors = doors
            .iter()
            .map(|(s, l)| (Rc::from(*s), l.iter().map(|t| Rc::from(*t)).collect()))
            .collect();
        Rewards::from_doors(doors, "F").unwrap()
    }

    fn value(m: &Rewards, q: &[f64], s: &str, t: &str) -> f64 {
        let g = &m.graph;
        q[g.action(g.find(s).unwrap(), g.find(t).unwrap()).unwrap()]
    }

    #[test]
    fn below_is_uniform_and_in_range() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut counts = [0u32; 3];
        for _ in 0..30_000 {
            counts[below(&mut rng, 3) as usize] += 1;
        }
        for c in counts {
            assert!((9_000..11_000).contains(&c), "{counts:?}");
        }
        assert_eq!(below(&mut rng, 1), 0);
        let u = unit(&mut rng);
        assert!((0.0..1.0).contains(&u));
    }

    #[test]
    fn converges_to_the_tutorial_values() {
        let m = rooms();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let out = train(&m, 5, &Params::paper(0.8, 2000), &mut rng, |_| true).unwrap();
        let close = |s, t, want: f64| {
            let v = value(&m, &out.q, s, t);
            assert!((v - want).abs() < 1e-6, "Q({s},{t}) = {v}, want {want}");
        };
        close("F", "F", 500.0);
        close("B", "F", 500.0);
        close("E", "F", 500.0);
        close("A", "E", 400.0);
        close("D", "B", 400.0);
        close("B", "D", 320.0);
        close("D", "C", 256.0);
        assert!(out.updates >= 2000);
    }

    #[test]
    fn every_seed_gives_the_tutorial_table_after_1000_episodes() {
        let m = rooms();
        for seed in 0..30 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let out = train(&m, 5, &Params::paper(0.8, 1000), &mut rng, |_| true).unwrap();
            let table = QTable {
                graph: m.graph.clone(),
                q: out.q,
                meta: Default::default(),
                ints: false,
            }
            .normalized();
            for (s, to, want) in [
                ("F", "F", 100.0),
                ("B", "F", 100.0),
                ("E", "F", 100.0),
                ("A", "E", 80.0),
                ("D", "B", 80.0),
                ("D", "E", 80.0),
                ("F", "B", 80.0),
                ("B", "D", 64.0),
                ("C", "D", 64.0),
                ("E", "A", 64.0),
                ("D", "C", 51.0),
            ] {
                assert_eq!(value(&m, &table.q, s, to), want, "seed {seed}: {s} -> {to}");
            }
        }
    }

    #[test]
    fn same_seed_same_table_other_seed_other_walk() {
        let m = rooms();
        let p = Params::paper(0.8, 5);
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            train(&m, 5, &p, &mut rng, |_| true).unwrap()
        };
        assert_eq!(run(3), run(3));
        let differ = (0..10).any(|s| run(s) != run(3));
        assert!(differ);
    }

    #[test]
    fn tick_can_stop_training() {
        let m = rooms();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut calls = 0;
        let out = train(&m, 5, &Params::paper(0.8, 1_000_000), &mut rng, |_| {
            calls += 1;
            calls < 3
        });
        assert!(out.is_none());
        assert_eq!(calls, 3);
    }

    #[test]
    fn extensions_learn_a_policy_too() {
        let m = rooms();
        let p = Params {
            learning_rate: 0.5,
            epsilon: 0.3,
            max_steps: Some(20),
            step_reward: -1.0,
            ..Params::paper(0.8, 3000)
        };
        p.check(&m, 5).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let out = train(&m, 5, &p, &mut rng, |_| true).unwrap();
        // From D, going to B or E (one step from the goal) beats C.
        assert!(value(&m, &out.q, "D", "B") > value(&m, &out.q, "D", "C"));
        assert!(value(&m, &out.q, "E", "F") > value(&m, &out.q, "E", "A"));
    }

    #[test]
    fn checks_refuse_endless_training() {
        let m = rooms();
        let bad = |p: Params| p.check(&m, 5).unwrap_err().msg;
        assert!(bad(Params::paper(1.5, 1)).contains("alpha"));
        assert!(bad(Params {
            epsilon: 0.0,
            ..Params::paper(0.8, 1)
        })
        .contains("epsilon 0"));
        assert!(bad(Params {
            learning_rate: 0.0,
            ..Params::paper(0.8, 1)
        })
        .contains("learning_rate"));
        assert!(bad(Params {
            max_steps: Some(0),
            ..Params::paper(0.8, 1)
        })
        .contains("max_steps"));
        // A trap room: A only leads to itself.
        let doors = vec![
            (Rc::from("A"), vec![Rc::from("A")]),
            (Rc::from("B"), vec![Rc::from("A")]),
            (Rc::from("G"), vec![]),
        ];
        let trap = Rewards::from_doors(doors, "G").unwrap();
        let e = Params::paper(0.8, 1).check(&trap, 2).unwrap_err();
        assert!(e.msg.contains("cannot be reached from \"A\""), "{}", e.msg);
        let capped = Params {
            max_steps: Some(10),
            ..Params::paper(0.8, 1)
        };
        assert!(capped.check(&trap, 2).is_ok());
    }
}
