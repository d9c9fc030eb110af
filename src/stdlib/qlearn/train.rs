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
//! Random numbers are drawn only with [`below`] (on `next_u32`) and
//! [`unit`] (on `next_u64`), so a seed gives the same table on every
//! platform.

use rand::RngExt as _;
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
                Err(QErr::new(format!(
                    "{name} must be {want}, not {}",
                    crate::value::format_float(v)
                )))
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
        let stuck = reach
            .iter()
            .enumerate()
            .find(|&(s, &r)| !r && !g.range(s).is_empty());
        if let Some((s, _)) = stuck {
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

/// A uniform integer in `0..n` (n ≥ 1), by `rand`'s uniform sampling.
#[inline]
pub fn below(rng: &mut ChaCha8Rng, n: u32) -> u32 {
    rng.random_range(0..n)
}

/// A uniform float in `[0, 1)`, by `rand`'s standard distribution.
#[inline]
pub fn unit(rng: &mut ChaCha8Rng) -> f64 {
    rng.random::<f64>()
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

/// Where training is when `tick` is called.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tick {
    /// Episodes finished.
    pub episode: u64,
    /// Moves (Q updates) so far.
    pub updates: u64,
    /// Moves and total reward of the last finished episode.
    pub episode_steps: u64,
    pub reward: f64,
}

/// Trains a Q table. `tick` is called every [`TICK`] moves; when it
/// returns false training stops and `None` is returned.
pub fn train(
    model: &Rewards,
    goal: usize,
    p: &Params,
    rng: &mut ChaCha8Rng,
    tick: impl FnMut(&Tick) -> bool,
) -> Option<Outcome> {
    if p.epsilon >= 1.0 && p.learning_rate == 1.0 {
        run::<true>(model, goal, p, rng, tick)
    } else {
        run::<false>(model, goal, p, rng, tick)
    }
}

/// The training loop; `PAPER`: random actions and plain assignment.
///
/// `best[s]` caches `max Q(s, ·)` (0 for a state without actions), kept
/// exact on every update, so the future term is one load.
fn run<const PAPER: bool>(
    model: &Rewards,
    goal: usize,
    p: &Params,
    rng: &mut ChaCha8Rng,
    mut tick: impl FnMut(&Tick) -> bool,
) -> Option<Outcome> {
    let g = &model.graph;
    let n = g.len() as u32;
    // Each state's actions as one word: first action | count << 32; and,
    // for each action, the word of the state it leads to, so the walk
    // from action to action is one load.
    let offsets = g.offsets();
    let spans: Vec<u64> = offsets
        .iter()
        .zip(offsets.iter().skip(1))
        .map(|(&lo, &hi)| lo as u64 | ((hi - lo) as u64) << 32)
        .collect();
    let targets = g.targets();
    // A target outside the graph (never: graphs are built from their own
    // state names) would be a state without actions, where the walk ends.
    let next: Vec<u64> = targets
        .iter()
        .map(|&t| spans.get(t as usize).copied().unwrap_or(0))
        .collect();
    let r = &model.r;
    let mut q = vec![0.0f64; targets.len()];
    let mut best = vec![0.0f64; spans.len()];
    let max_steps = p.max_steps.unwrap_or(u64::MAX);
    let (alpha, step_reward, lr) = (p.alpha, p.step_reward, p.learning_rate);
    let mut updates: u64 = 0;
    let mut next_tick = TICK;
    let mut last = Tick::default();
    for episode in 0..p.episodes {
        let mut s = below(rng, n) as usize;
        let mut span = spans.get(s).copied().unwrap_or(0);
        let mut steps = 0u64;
        let mut reward = 0.0;
        loop {
            let (lo, k) = (span as u32 as usize, (span >> 32) as u32);
            if k == 0 {
                break;
            }
            let actions = lo..lo + k as usize;
            let a = if PAPER || unit(rng) < p.epsilon {
                lo + below(rng, k) as usize
            } else {
                greedy(q.get(actions.clone()).unwrap_or_default(), rng) + lo
            };
            // Every action of the graph has a target, a reward and a value
            // (the vectors are built to its size): a miss ends the walk.
            let (Some(&t), Some(&ra), Some(&nx)) = (targets.get(a), r.get(a), next.get(a)) else {
                break;
            };
            let t = t as usize;
            span = nx;
            reward += ra + step_reward;
            let target = ra + step_reward + alpha * best.get(t).copied().unwrap_or(0.0);
            let Some(cell) = q.get_mut(a) else {
                break;
            };
            let old = *cell;
            let new = if PAPER { target } else { old + lr * (target - old) };
            *cell = new;
            // Branch-free in the common case; a value that went down from
            // the top (rare: negative rewards) needs the state rescanned.
            let Some(top) = best.get_mut(s) else {
                break;
            };
            if new < old && old == *top {
                let row = q.get(actions).unwrap_or_default();
                *top = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            } else {
                *top = top.max(new);
            }
            updates += 1;
            steps += 1;
            s = t;
            if updates == next_tick {
                next_tick += TICK;
                last.episode = episode;
                last.updates = updates;
                if !tick(&last) {
                    return None;
                }
            }
            if s == goal || steps >= max_steps {
                break;
            }
        }
        last.episode_steps = steps;
        last.reward = reward;
    }
    last.episode = p.episodes;
    last.updates = updates;
    // The last call: training is over.
    if !tick(&last) {
        return None;
    }
    Some(Outcome { q, updates })
}

/// The index of the best value in `q`, ties broken uniformly at random.
#[inline]
fn greedy(q: &[f64], rng: &mut ChaCha8Rng) -> usize {
    let top = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ties = q.iter().filter(|&&v| v == top).count() as u32;
    let pick = if ties > 1 { below(rng, ties) } else { 0 };
    q.iter()
        .enumerate()
        .filter(|(_, &v)| v == top)
        .nth(pick as usize)
        .map_or(0, |(i, _)| i)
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

    /// The algorithm written plainly (max by scanning, no cache), drawing
    /// the same random numbers in the same order.
    fn reference(m: &Rewards, goal: usize, p: &Params, rng: &mut ChaCha8Rng) -> Vec<f64> {
        let g = &m.graph;
        let mut q = vec![0.0; g.actions()];
        let max_of = |q: &[f64], s: usize| {
            let r = g.range(s);
            if r.is_empty() {
                0.0
            } else {
                q[r].iter().copied().fold(f64::NEG_INFINITY, f64::max)
            }
        };
        let paper = p.epsilon >= 1.0 && p.learning_rate == 1.0;
        for _ in 0..p.episodes {
            let mut s = below(rng, g.len() as u32) as usize;
            let mut steps = 0;
            while !g.range(s).is_empty() {
                let r = g.range(s);
                let a = if paper || unit(rng) < p.epsilon {
                    r.start + below(rng, r.len() as u32) as usize
                } else {
                    r.start + greedy(&q[r.clone()], rng)
                };
                let t = g.targets()[a] as usize;
                let target = m.r[a] + p.step_reward + p.alpha * max_of(&q, t);
                q[a] = if paper {
                    target
                } else {
                    q[a] + p.learning_rate * (target - q[a])
                };
                steps += 1;
                s = t;
                if s == goal || Some(steps) == p.max_steps {
                    break;
                }
            }
        }
        q
    }

    #[test]
    fn the_fast_loop_matches_the_plain_algorithm_exactly() {
        let m = rooms();
        let variants = [
            Params::paper(0.8, 500),
            Params {
                step_reward: -3.0,
                max_steps: Some(7),
                ..Params::paper(0.9, 12)
            },
            Params {
                learning_rate: 0.3,
                epsilon: 0.25,
                step_reward: -1.0,
                max_steps: Some(30),
                ..Params::paper(0.7, 800)
            },
        ];
        for (i, p) in variants.iter().enumerate() {
            let mut a = ChaCha8Rng::seed_from_u64(i as u64);
            let mut b = ChaCha8Rng::seed_from_u64(i as u64);
            let fast = train(&m, 5, p, &mut a, |_| true).unwrap().q;
            assert_eq!(fast, reference(&m, 5, p, &mut b), "variant {i}");
            if i == 1 {
                // Values that went down: the cached maxima were rescanned.
                assert!(fast.iter().any(|&v| v < 0.0), "{fast:?}");
            }
        }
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
