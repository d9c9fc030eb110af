//! Using a learned table: the greedy path from a state to the goal, and how
//! a loaded map differs from the model it should fit.

use super::model::{Graph, QErr, QResult, QTable};

/// Shows a list of state indexes as `A -> B -> C`, shortened in the middle
/// when long.
fn trail(g: &Graph, states: &[usize]) -> String {
    let name = |&s: &usize| g.name(s).to_string();
    if states.len() <= 12 {
        return states.iter().map(name).collect::<Vec<_>>().join(" -> ");
    }
    let head: Vec<String> = states.iter().take(6).map(name).collect();
    let tail: Vec<String> = states.iter().skip(states.len() - 4).map(name).collect();
    format!(
        "{} -> ... ({} more) ... -> {}",
        head.join(" -> "),
        states.len() - 10,
        tail.join(" -> ")
    )
}

/// The greedy trajectory from `start` to `goal`: at each state the best
/// action (first in state order on a tie), until the goal. An error when
/// the policy reaches a state with no way out or comes back to a state it
/// already passed (it would loop forever).
pub fn path(t: &QTable, start: usize, goal: usize) -> QResult<Vec<usize>> {
    let g = &t.graph;
    let mut seen = vec![false; g.len()];
    let mut out = vec![start];
    let mut s = start;
    let hint = || {
        format!(
            "train longer (more episodes), or check that \"{}\" can reach \"{}\"",
            g.name(start),
            g.name(goal)
        )
    };
    while s != goal {
        if let Some(here) = seen.get_mut(s) {
            *here = true;
        }
        let Some(next) = t.best_next(s) else {
            let at = if s == start {
                format!("\"{}\" has no way out", g.name(s))
            } else {
                format!(
                    "the policy leads to \"{}\", which has no way out ({})",
                    g.name(s),
                    trail(g, &out)
                )
            };
            return Err(QErr::new(format!(
                "no path from \"{}\" to \"{}\": {at}",
                g.name(start),
                g.name(goal)
            ))
            .hint(hint()));
        };
        out.push(next);
        if seen.get(next) == Some(&true) {
            return Err(QErr::new(format!(
                "no path from \"{}\" to \"{}\": the policy goes round in a loop ({})",
                g.name(start),
                g.name(goal),
                trail(g, &out)
            ))
            .hint(hint()));
        }
        s = next;
    }
    Ok(out)
}

fn names(g: &Graph, list: &[u32]) -> String {
    let v: Vec<&str> = list.iter().map(|&t| g.name(t as usize)).collect();
    format!("[{}]", v.join(", "))
}

/// Why a loaded map does not fit the model `r`, if it does not.
pub fn mismatch(map: &Graph, r: &Graph) -> Option<String> {
    if map.same_shape(r) {
        return None;
    }
    if map.states() != r.states() {
        let show = |g: &Graph| {
            let v: Vec<&str> = g.states().iter().take(12).map(|s| &**s).collect();
            let more = if g.len() > 12 { ", ..." } else { "" };
            format!("[{}{more}]", v.join(", "))
        };
        return Some(format!("its states {} are not R's states {}", show(map), show(r)));
    }
    (0..map.len())
        .find(|&s| map.targets_of(s) != r.targets_of(s))
        .map(|s| {
            format!(
                "its doors from \"{}\" {} are not R's {}",
                map.name(s),
                names(map, map.targets_of(s)),
                names(r, r.targets_of(s))
            )
        })
}

#[cfg(test)]
mod tests {
    use std::rc::Rc;

    use super::*;
    use crate::stdlib::qlearn::model::{Meta, Rewards};

    fn chain(q: Vec<f64>) -> QTable {
        // A <-> B -> C (goal), C -> C
        let doors = vec![
            (Rc::from("A"), vec![Rc::from("B")]),
            (Rc::from("B"), vec![Rc::from("A"), Rc::from("C")]),
            (Rc::from("C"), vec![]),
            (Rc::from("D"), vec![]),
        ];
        let r = Rewards::from_doors(doors, "C").unwrap();
        QTable {
            graph: r.graph,
            q,
            meta: Meta::default(),
            ints: false,
        }
    }

    #[test]
    fn follows_the_best_action() {
        let t = chain(vec![80.0, 64.0, 100.0, 100.0]);
        assert_eq!(path(&t, 0, 2).unwrap(), vec![0, 1, 2]);
        assert_eq!(path(&t, 2, 2).unwrap(), vec![2]);
    }

    #[test]
    fn loops_and_dead_ends_are_errors() {
        let t = chain(vec![80.0, 90.0, 10.0, 100.0]);
        let e = path(&t, 0, 2).unwrap_err();
        assert!(e.msg.contains("goes round in a loop (A -> B -> A)"), "{}", e.msg);
        let e = path(&t, 3, 2).unwrap_err();
        assert!(e.msg.contains("\"D\" has no way out"), "{}", e.msg);
    }

    #[test]
    fn mismatch_names_the_difference() {
        let a = chain(vec![0.0; 4]).graph;
        assert_eq!(mismatch(&a, &a), None);
        let doors = vec![
            (Rc::from("A"), vec![Rc::from("B")]),
            (Rc::from("B"), vec![Rc::from("C")]),
            (Rc::from("C"), vec![]),
            (Rc::from("D"), vec![]),
        ];
        let b = Rewards::from_doors(doors, "C").unwrap().graph;
        let m = mismatch(&a, &b).unwrap();
        assert_eq!(m, "its doors from \"B\" [A, C] are not R's [C]");
    }
}
