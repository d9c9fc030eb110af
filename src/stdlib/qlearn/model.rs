//! The tables Q-learning works on: named states, each with its actions (the
//! states it can move to) in compressed sparse rows, carrying rewards (R) or
//! learned values (Q).
//!
//! Actions of a state are always kept in the order of the states (the
//! columns of the paper's matrix), so every table built from the same
//! doors has the same layout, whatever order the doors were listed in.

use std::collections::HashMap;
use std::rc::Rc;

use crate::source::Span;
use crate::value::error::RtError;

/// A problem with a model or a call, before it gets a source span.
#[derive(Clone, Debug, PartialEq)]
pub struct QErr {
    pub msg: String,
    pub hint: Option<String>,
}

impl QErr {
    pub fn new(msg: impl Into<String>) -> QErr {
        QErr {
            msg: msg.into(),
            hint: None,
        }
    }

    pub fn hint(mut self, hint: impl Into<String>) -> QErr {
        self.hint = Some(hint.into());
        self
    }

    /// The run-time error shown at `span`, the message prefixed with the
    /// function that failed.
    pub fn at(self, func: &str, span: Span) -> Box<RtError> {
        let mut e = RtError::new(format!("`qlearn.{func}`: {}", self.msg), span);
        e.hint = self.hint;
        Box::new(e)
    }
}

pub type QResult<T> = Result<T, QErr>;

/// A door map: each room with the rooms it has a door to.
pub type Doors = Vec<(Rc<str>, Vec<Rc<str>>)>;

/// A table by names: each state with (next state, value) pairs.
pub type NamedRows = Vec<(Rc<str>, Vec<(Rc<str>, f64)>)>;

/// States and the actions between them.
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    states: Vec<Rc<str>>,
    index: HashMap<Rc<str>, u32>,
    /// Actions of state `s` are `offsets[s]..offsets[s + 1]`.
    offsets: Vec<u32>,
    /// The state each action leads to.
    targets: Vec<u32>,
}

/// Most states a table may have (keeps indexes in `u32`).
pub const MAX_STATES: usize = 1 << 24;

impl Graph {
    /// Builds the graph from state names and, per state, the indexes of the
    /// states it can move to (any order; duplicates are dropped).
    pub fn new(states: Vec<Rc<str>>, mut actions: Vec<Vec<u32>>) -> QResult<Graph> {
        if states.is_empty() {
            return Err(QErr::new("there are no states"));
        }
        if states.len() > MAX_STATES {
            return Err(QErr::new(format!(
                "{} states is too many (the limit is {MAX_STATES})",
                states.len()
            )));
        }
        if actions.len() != states.len() {
            return Err(QErr::new(format!(
                "{} rows of actions for {} states",
                actions.len(),
                states.len()
            )));
        }
        let mut index = HashMap::with_capacity(states.len());
        for (i, s) in states.iter().enumerate() {
            if index.insert(s.clone(), i as u32).is_some() {
                return Err(QErr::new(format!("state \"{s}\" is listed twice")));
            }
        }
        let mut offsets = Vec::with_capacity(states.len() + 1);
        let mut targets = Vec::new();
        offsets.push(0);
        for row in actions.iter_mut() {
            row.sort_unstable();
            row.dedup();
            if row.last().is_some_and(|&t| t as usize >= states.len()) {
                return Err(QErr::new("an action leads to a state that is not listed"));
            }
            targets.extend_from_slice(row);
            if targets.len() > u32::MAX as usize {
                return Err(QErr::new("too many actions"));
            }
            offsets.push(targets.len() as u32);
        }
        Ok(Graph {
            states,
            index,
            offsets,
            targets,
        })
    }

    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    pub fn states(&self) -> &[Rc<str>] {
        &self.states
    }

    /// The name of state `s` (empty for a state the graph does not have).
    pub fn name(&self, s: usize) -> &str {
        self.states.get(s).map(|n| &**n).unwrap_or_default()
    }

    /// The action indexes of state `s` (none for a state the graph does
    /// not have).
    #[inline]
    pub fn range(&self, s: usize) -> std::ops::Range<usize> {
        match (self.offsets.get(s), self.offsets.get(s + 1)) {
            (Some(&lo), Some(&hi)) => lo as usize..hi as usize,
            _ => 0..0,
        }
    }

    /// The states that `s` can move to.
    #[inline]
    pub fn targets_of(&self, s: usize) -> &[u32] {
        self.targets.get(self.range(s)).unwrap_or_default()
    }

    /// The actions of `s` as (the state each leads to, its entry in
    /// `values`, a per-action vector such as R's rewards or Q's values).
    pub fn row<'a>(&'a self, s: usize, values: &'a [f64]) -> impl Iterator<Item = (usize, f64)> + 'a {
        let values = values.get(self.range(s)).unwrap_or_default();
        self.targets_of(s)
            .iter()
            .zip(values)
            .map(|(&t, &v)| (t as usize, v))
    }

    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    pub fn targets(&self) -> &[u32] {
        &self.targets
    }

    /// Total number of actions.
    pub fn actions(&self) -> usize {
        self.targets.len()
    }

    /// The action of `s` that leads to `t`, if there is one.
    pub fn action(&self, s: usize, t: usize) -> Option<usize> {
        let start = self.range(s).start;
        self.targets_of(s)
            .binary_search(&(t as u32))
            .ok()
            .map(|i| start + i)
    }

    pub fn find(&self, name: &str) -> Option<usize> {
        self.index.get(name).map(|&i| i as usize)
    }

    /// The index of a state named by the user, or an error that says which
    /// name was meant.
    pub fn lookup(&self, name: &str, what: &str) -> QResult<usize> {
        self.find(name)
            .ok_or_else(|| unknown_state(name, what, &self.states))
    }

    /// Whether two graphs have the same states and doors.
    pub fn same_shape(&self, other: &Graph) -> bool {
        self.states == other.states && self.offsets == other.offsets && self.targets == other.targets
    }
}

/// "unknown state" with the closest name as a hint.
pub fn unknown_state(name: &str, what: &str, states: &[Rc<str>]) -> QErr {
    unknown_state_in(name, what, "", states)
}

/// "unknown state "X" in PLACE" with the closest name as a hint.
pub fn unknown_state_in(name: &str, what: &str, place: &str, states: &[Rc<str>]) -> QErr {
    let place = if place.is_empty() {
        String::new()
    } else {
        format!(" in {place}")
    };
    let mut e = QErr::new(format!("unknown {what} \"{name}\"{place}"));
    if let Some(same) = states.iter().find(|s| s.eq_ignore_ascii_case(name)) {
        e = e.hint(format!(
            "did you mean \"{same}\"? State names keep their case (a bare map key like `{{a: ...}}` is lower case; write \"A\" to keep it)"
        ));
    } else if let Some(best) = states
        .iter()
        .map(|s| (strsim::jaro_winkler(s, name), s))
        .filter(|(d, _)| *d > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
    {
        e = e.hint(format!("did you mean \"{}\"?", best.1));
    } else if states.len() <= 12 {
        let names: Vec<String> = states.iter().map(|s| format!("\"{s}\"")).collect();
        e = e.hint(format!("the states are {}", names.join(", ")));
    }
    e
}

/// A table given by names: for some states, the states they move to with a
/// value each. `what` names the table in errors (`Q.q`, a file).
pub fn named_table(states: Vec<Rc<str>>, rows: NamedRows, what: &str) -> QResult<(Graph, Vec<f64>)> {
    let mut index: HashMap<&str, u32> = HashMap::with_capacity(states.len());
    for (i, s) in states.iter().enumerate() {
        if index.insert(s, i as u32).is_some() {
            return Err(QErr::new(format!("state \"{s}\" is listed twice")));
        }
    }
    let mut actions: Vec<Vec<(u32, f64)>> = vec![Vec::new(); states.len()];
    for (s, cells) in rows {
        let Some(row) = index.get(&*s).and_then(|&i| actions.get_mut(i as usize)) else {
            return Err(unknown_state_in(&s, "state", what, &states));
        };
        for (t, x) in cells {
            let Some(&j) = index.get(&*t) else {
                return Err(unknown_state_in(
                    &t,
                    "state",
                    &format!("{what}[\"{s}\"]"),
                    &states,
                ));
            };
            row.push((j, x));
        }
    }
    for row in actions.iter_mut() {
        row.sort_by_key(|(t, _)| *t);
        if let Some((t, _)) = row.iter().zip(row.iter().skip(1)).find(|(a, b)| a.0 == b.0) {
            let name = states.get(t.0 as usize).map(|n| &**n).unwrap_or_default();
            return Err(QErr::new(format!("{what} lists an action into \"{name}\" twice")));
        }
    }
    let targets = actions
        .iter()
        .map(|r| r.iter().map(|(t, _)| *t).collect())
        .collect();
    let values = actions.iter().flat_map(|r| r.iter().map(|(_, x)| *x)).collect();
    drop(index);
    Ok((Graph::new(states, targets)?, values))
}

/// The reward model R: a graph with the reward of every action.
#[derive(Clone, Debug, PartialEq)]
pub struct Rewards {
    pub graph: Graph,
    pub r: Vec<f64>,
}

/// The reward the paper gives a door into the goal (and the goal's loop).
pub const GOAL_REWARD: f64 = 100.0;

impl Rewards {
    /// R from a door map: for each room (in order) the rooms it has a door
    /// to. A door is worth 0, a door into the goal 100, and the goal gets a
    /// self-loop worth 100 (the paper's Table 1).
    pub fn from_doors(doors: Doors, goal: &str) -> QResult<Rewards> {
        if doors.is_empty() {
            return Err(QErr::new("the door map has no rooms"));
        }
        let states: Vec<Rc<str>> = doors.iter().map(|(s, _)| s.clone()).collect();
        let index: HashMap<&str, u32> = states.iter().enumerate().map(|(i, s)| (&**s, i as u32)).collect();
        let Some(&g) = index.get(goal) else {
            return Err(unknown_state(goal, "goal", &states));
        };
        let mut rows = Vec::with_capacity(doors.len());
        for (i, (room, list)) in doors.iter().enumerate() {
            let mut row = Vec::with_capacity(list.len() + 1);
            for t in list {
                match index.get(&**t) {
                    Some(&j) => row.push(j),
                    None => {
                        let e = unknown_state_in(t, "room", &format!("the doors of \"{room}\""), &states);
                        let hint = e
                            .hint
                            .clone()
                            .unwrap_or_else(|| "every door must lead to a room of the map".into());
                        return Err(e.hint(hint));
                    }
                }
            }
            if i as u32 == g {
                row.push(g);
            }
            rows.push(row);
        }
        let graph = Graph::new(states, rows)?;
        let r = (0..graph.len())
            .flat_map(|s| graph.targets_of(s).iter().copied())
            .map(|t| if t == g { GOAL_REWARD } else { 0.0 })
            .collect();
        Ok(Rewards { graph, r })
    }

    /// R from a square matrix: `rows[s][a]` is the reward of moving from
    /// state `s` to state `a`, `None` where there is no such action.
    pub fn from_matrix(states: Vec<Rc<str>>, rows: Vec<Vec<Option<f64>>>) -> QResult<Rewards> {
        let n = states.len();
        if rows.len() != n {
            return Err(
                QErr::new(format!("the matrix has {} rows for {n} states", rows.len()))
                    .hint("give one row per state, in the order of the states"),
            );
        }
        for (i, (row, state)) in rows.iter().zip(&states).enumerate() {
            if row.len() != n {
                return Err(QErr::new(format!(
                    "row {i} (state \"{state}\") has {} entries for {n} states",
                    row.len()
                ))
                .hint("the matrix must be square: one column per state"));
            }
        }
        let actions = rows
            .iter()
            .map(|row| {
                row.iter()
                    .enumerate()
                    .filter(|(_, x)| x.is_some())
                    .map(|(j, _)| j as u32)
                    .collect()
            })
            .collect();
        let graph = Graph::new(states, actions)?;
        let mut r = Vec::with_capacity(graph.actions());
        for (s, row) in rows.iter().enumerate() {
            r.extend(
                graph
                    .targets_of(s)
                    .iter()
                    .filter_map(|&t| row.get(t as usize).copied().flatten()),
            );
        }
        Ok(Rewards { graph, r })
    }

    /// The states from which the goal can be reached.
    pub fn reaches(&self, goal: usize) -> Vec<bool> {
        let g = &self.graph;
        let mut incoming: Vec<Vec<u32>> = vec![Vec::new(); g.len()];
        for s in 0..g.len() {
            for &t in g.targets_of(s) {
                if let Some(list) = incoming.get_mut(t as usize) {
                    list.push(s as u32);
                }
            }
        }
        let mut seen = vec![false; g.len()];
        let mut todo = Vec::new();
        if let Some(at_goal) = seen.get_mut(goal) {
            *at_goal = true;
            todo.push(goal as u32);
        }
        while let Some(t) = todo.pop() {
            for &s in incoming.get(t as usize).map(Vec::as_slice).unwrap_or_default() {
                if let Some(seen_s) = seen.get_mut(s as usize).filter(|x| !**x) {
                    *seen_s = true;
                    todo.push(s);
                }
            }
        }
        seen
    }
}

/// How a Q table was learned (all optional: a hand-made table has none).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Meta {
    pub goal: Option<Rc<str>>,
    pub alpha: Option<f64>,
    pub episodes: Option<u64>,
    pub seed: Option<u64>,
    pub stream: Option<u64>,
    pub learning_rate: Option<f64>,
    pub epsilon: Option<f64>,
    pub max_steps: Option<u64>,
    pub step_reward: Option<f64>,
}

/// A learned table Q: a graph with the value of every action.
#[derive(Clone, Debug, PartialEq)]
pub struct QTable {
    pub graph: Graph,
    pub q: Vec<f64>,
    pub meta: Meta,
    /// The values are whole percentages (the result of `normalize`).
    pub ints: bool,
}

impl QTable {
    /// The best action of `s`: the largest value, the first in state order
    /// on a tie; `None` when `s` has no actions.
    pub fn best(&self, s: usize) -> Option<usize> {
        let actions = self.graph.range(s);
        let start = actions.start;
        let mut best: Option<(usize, f64)> = None;
        for (i, &v) in self.q.get(actions)?.iter().enumerate() {
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((start + i, v));
            }
        }
        best.map(|(a, _)| a)
    }

    /// The state the best action of `s` leads to (see [`QTable::best`]).
    pub fn best_next(&self, s: usize) -> Option<usize> {
        let a = self.best(s)?;
        self.graph.targets().get(a).map(|&t| t as usize)
    }

    /// The largest value of `s`'s actions (0 when it has none).
    pub fn max_of(&self, s: usize) -> f64 {
        self.best(s).and_then(|a| self.q.get(a)).copied().unwrap_or(0.0)
    }

    /// The largest absolute value in the table.
    pub fn max_abs(&self) -> f64 {
        self.q.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// Every value as a percentage of the largest absolute value, rounded
    /// to the nearest integer, halves away from zero (all 0 when the table
    /// is all 0).
    pub fn normalized(&self) -> QTable {
        let m = self.max_abs();
        let q = self
            .q
            .iter()
            .map(|v| if m > 0.0 { (v / m * 100.0).round() } else { 0.0 })
            .collect();
        QTable {
            graph: self.graph.clone(),
            q,
            meta: self.meta.clone(),
            ints: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<Rc<str>> {
        v.iter().map(|s| Rc::from(*s)).collect()
    }

    fn paper() -> Rewards {
        let doors = vec![
            ("A", vec!["E"]),
            ("B", vec!["F", "D"]),
            ("C", vec!["D"]),
            ("D", vec!["B", "C", "E"]),
            ("E", vec!["A", "D", "F"]),
            ("F", vec!["B", "E"]),
        ];
        let doors = doors.into_iter().map(|(s, l)| (Rc::from(s), names(&l))).collect();
        Rewards::from_doors(doors, "F").unwrap()
    }

    #[test]
    fn doors_give_the_papers_matrix() {
        let r = paper();
        let g = &r.graph;
        // Row B: door to D (0) and to the goal F (100), in state order.
        assert_eq!(g.targets_of(1), &[3, 5]);
        assert_eq!(&r.r[g.range(1)], &[0.0, 100.0]);
        // The goal gets its self-loop.
        assert_eq!(g.targets_of(5), &[1, 4, 5]);
        assert_eq!(&r.r[g.range(5)], &[0.0, 0.0, 100.0]);
        assert_eq!(g.action(2, 3), Some(g.range(2).start));
        assert_eq!(g.action(2, 1), None);
    }

    #[test]
    fn matrix_and_doors_agree() {
        let m = |x: i32| if x < 0 { None } else { Some(x as f64) };
        let rows = [
            [-1, -1, -1, -1, 0, -1],
            [-1, -1, -1, 0, -1, 100],
            [-1, -1, -1, 0, -1, -1],
            [-1, 0, 0, -1, 0, -1],
            [0, -1, -1, 0, -1, 100],
            [-1, 0, -1, -1, 0, 100],
        ];
        let rows = rows.iter().map(|r| r.iter().map(|&x| m(x)).collect()).collect();
        let r = Rewards::from_matrix(names(&["A", "B", "C", "D", "E", "F"]), rows).unwrap();
        assert_eq!(r, paper());
    }

    #[test]
    fn shape_errors() {
        let e = Rewards::from_matrix(names(&["A", "B"]), vec![vec![Some(0.0), None]]).unwrap_err();
        assert!(e.msg.contains("1 rows for 2 states"), "{}", e.msg);
        let e = Rewards::from_matrix(names(&["A"]), vec![vec![Some(0.0), None]]).unwrap_err();
        assert!(e.msg.contains("2 entries for 1 states"), "{}", e.msg);
        let e = Graph::new(names(&["A", "A"]), vec![vec![], vec![]]).unwrap_err();
        assert!(e.msg.contains("twice"));
    }

    #[test]
    fn unknown_names_get_hints() {
        let doors = vec![(Rc::from("a"), names(&["B"])), (Rc::from("b"), vec![])];
        let e = Rewards::from_doors(doors, "b").unwrap_err();
        assert_eq!(e.msg, "unknown room \"B\" in the doors of \"a\"");
        assert!(e.hint.unwrap().contains("did you mean \"b\""));
        let e = paper().graph.lookup("Z", "state").unwrap_err();
        assert!(e.hint.unwrap().contains("\"A\", \"B\""));
    }

    #[test]
    fn reachability() {
        let doors = vec![
            (Rc::from("A"), names(&["B"])),
            (Rc::from("B"), names(&["A"])),
            (Rc::from("C"), names(&["A"])),
        ];
        let r = Rewards::from_doors(doors, "C").unwrap();
        assert_eq!(r.reaches(2), vec![false, false, true]);
        assert_eq!(paper().reaches(5), vec![true; 6]);
    }

    #[test]
    fn normalize_rounds_halves_away_from_zero() {
        let r = paper();
        let mut q = vec![0.0; r.graph.actions()];
        q[0] = 200.0;
        q[1] = 1.0; // 0.5 % -> 1
        q[2] = -1.0; // -0.5 % -> -1
        q[3] = 101.0; // 50.5 % -> 51
        let t = QTable {
            graph: r.graph,
            q,
            meta: Meta::default(),
            ints: false,
        };
        let n = t.normalized();
        assert_eq!(&n.q[..4], &[100.0, 1.0, -1.0, 51.0]);
        assert!(n.ints);
    }
}
