//! The rsx values of R and Q, and their conversion to and from the native
//! tables.
//!
//! R is `{states: ["A", ...], r: {"A": {"E": 0}, "B": {"D": 0, "F": 100}, ...}}`:
//! for each state (in order) a map from the states it can move to, to the
//! reward. Q is `{states: [...], goal: "F", q: {"A": {"E": 400.0}, ...},
//! alpha: 0.8, episodes: 1000, seed: 0, stream: 1, ...}`: the same shape
//! with learned values under `q`, then how it was learned. A missing door
//! is simply absent from the inner map.

use crate::value::Text;
use std::rc::Rc;

use indexmap::IndexMap;

use crate::value::{Key, Value};

use super::model::{named_table, unknown_state_in, Doors, Graph, Meta, QErr, QResult, QTable, Rewards};

/// A number as an rsx value: an int when it is whole (and `ints` asks for
/// it), else a float.
fn number(x: f64, ints: bool) -> Value {
    if ints && x.fract() == 0.0 && x.abs() < 9.0e15 {
        Value::Int(x as i64)
    } else {
        Value::Float(x)
    }
}

fn key(s: &str) -> Key {
    Key::str(s)
}

fn table_value(g: &Graph, values: &[f64], ints: bool) -> Value {
    let mut rows = IndexMap::with_capacity(g.len());
    for (s, name) in g.states().iter().enumerate() {
        let mut row = IndexMap::new();
        for (t, v) in g.row(s, values) {
            row.insert(Key::Str(Text::from(g.name(t))), number(v, ints));
        }
        rows.insert(Key::Str(Text::from(&**name)), Value::map(row));
    }
    Value::map(rows)
}

fn states_value(g: &Graph) -> Value {
    Value::list(g.states().iter().map(|s| Value::Str(Text::from(&**s))).collect())
}

/// R as an rsx value (whole rewards print as ints).
pub fn rewards_to_value(m: &Rewards) -> Value {
    let mut out = IndexMap::new();
    out.insert(key("states"), states_value(&m.graph));
    out.insert(key("r"), table_value(&m.graph, &m.r, true));
    Value::map(out)
}

/// Q as an rsx value.
pub fn qtable_to_value(t: &QTable) -> Value {
    let mut out = IndexMap::new();
    out.insert(key("states"), states_value(&t.graph));
    let m = &t.meta;
    if let Some(g) = &m.goal {
        out.insert(key("goal"), Value::Str(Text::from(&**g)));
    }
    out.insert(key("q"), table_value(&t.graph, &t.q, t.ints));
    let mut put = |k: &str, v: Option<Value>| {
        if let Some(v) = v {
            out.insert(key(k), v);
        }
    };
    // A count above the largest int (only a huge --seed) is kept exactly,
    // as a string of digits.
    let int = |n: u64| {
        i64::try_from(n)
            .map(Value::Int)
            .unwrap_or_else(|_| Value::str(&n.to_string()))
    };
    put("alpha", m.alpha.map(Value::Float));
    put("episodes", m.episodes.map(int));
    put("seed", m.seed.map(int));
    put("stream", m.stream.map(int));
    put("learning_rate", m.learning_rate.map(Value::Float));
    put("epsilon", m.epsilon.map(Value::Float));
    put("max_steps", m.max_steps.map(int));
    put("step_reward", m.step_reward.map(Value::Float));
    Value::map(out)
}

/// A state name given by the program.
pub fn state_name(v: &Value, what: &str) -> QResult<Rc<str>> {
    match v {
        Value::Str(s) => Ok(Rc::from(&**s)),
        other => Err(QErr::new(format!(
            "{what} must be a state name (a string), not {}",
            other.type_name()
        ))),
    }
}

fn map_entries(v: &Value, what: &str) -> QResult<Vec<(Key, Value)>> {
    match v {
        Value::Map(m) => Ok(m.borrow().iter().map(|(k, v)| (k.clone(), v.clone())).collect()),
        other => Err(QErr::new(format!(
            "{what} must be a map, not {}",
            other.type_name()
        ))),
    }
}

pub fn list_items(v: &Value, what: &str) -> QResult<Vec<Value>> {
    match v {
        Value::List(l) => Ok(l.borrow().clone()),
        other => Err(QErr::new(format!(
            "{what} must be a list, not {}",
            other.type_name()
        ))),
    }
}

fn key_name(k: &Key, what: &str) -> QResult<Rc<str>> {
    match k {
        Key::Str(s) => Ok(Rc::from(&**s)),
        other => Err(QErr::new(format!(
            "{what} must be state names (strings), not {}",
            other.to_value().type_name()
        ))),
    }
}

/// A field of a map value, `None` when absent.
pub fn field(v: &Value, name: &str) -> Option<Value> {
    match v {
        Value::Map(m) => m.borrow().get(&key(name)).cloned(),
        _ => None,
    }
}

fn need(v: &Value, name: &str, what: &str, shape: &str) -> QResult<Value> {
    if !matches!(v, Value::Map(_)) {
        return Err(QErr::new(format!("{what} must be a map, not {}", v.type_name())).hint(shape.to_string()));
    }
    field(v, name).ok_or_else(|| QErr::new(format!("{what} has no `{name}` field")).hint(shape.to_string()))
}

pub fn number_of(v: &Value, what: &str) -> QResult<f64> {
    match v {
        Value::Int(n) => Ok(*n as f64),
        Value::Float(x) if x.is_finite() => Ok(*x),
        Value::Float(x) => Err(QErr::new(format!(
            "{what} must be a finite number, not {}",
            crate::value::format_float(*x)
        ))),
        other => Err(QErr::new(format!(
            "{what} must be a number, not {}",
            other.type_name()
        ))),
    }
}

pub fn count_of(v: &Value, what: &str) -> QResult<u64> {
    match v {
        Value::Int(n) if *n >= 0 => Ok(*n as u64),
        Value::Int(n) => Err(QErr::new(format!("{what} must be 0 or more, not {n}"))),
        other => Err(QErr::new(format!(
            "{what} must be an int, not {}",
            other.type_name()
        ))),
    }
}

const R_SHAPE: &str =
    "R is what `qlearn.rooms` or `qlearn.matrix` returns: {states: [...], r: {\"A\": {\"E\": 0}, ...}}";
const Q_SHAPE: &str = "Q is what `qlearn.train` or `qlearn.load` returns: {states: [...], q: {\"A\": {\"E\": 400.0}, ...}, ...}";

/// The states list of an R or Q value.
fn states_of(v: &Value, what: &str, shape: &str) -> QResult<Vec<Rc<str>>> {
    let list = list_items(&need(v, "states", what, shape)?, &format!("{what}.states"))?;
    list.iter()
        .map(|s| state_name(s, &format!("every item of {what}.states")))
        .collect()
}

/// Reads the inner maps of `R.r` or `Q.q` into a graph and its values.
fn table_of(states: Vec<Rc<str>>, rows: &Value, what: &str) -> QResult<(Graph, Vec<f64>)> {
    let mut named = Vec::new();
    for (k, row) in map_entries(rows, what)? {
        let s = key_name(&k, &format!("the keys of {what}"))?;
        let mut cells = Vec::new();
        for (k2, v) in map_entries(&row, &format!("{what}[\"{s}\"]"))? {
            let t = key_name(&k2, &format!("the keys of {what}[\"{s}\"]"))?;
            let x = number_of(&v, &format!("{what}[\"{s}\"][\"{t}\"]"))?;
            cells.push((t, x));
        }
        named.push((s, cells));
    }
    named_table(states, named, what)
}

/// R from its rsx value.
pub fn rewards_from_value(v: &Value) -> QResult<Rewards> {
    let states = states_of(v, "R", R_SHAPE)?;
    let rows = need(v, "r", "R", R_SHAPE)?;
    let (graph, r) = table_of(states, &rows, "R.r")?;
    Ok(Rewards { graph, r })
}

/// Q from its rsx value (only `states` and `q` are required).
pub fn qtable_from_value(v: &Value) -> QResult<QTable> {
    let states = states_of(v, "Q", Q_SHAPE)?;
    let rows = need(v, "q", "Q", Q_SHAPE)?;
    let ints = match &rows {
        Value::Map(m) => m.borrow().values().all(|row| match row {
            Value::Map(r) => r.borrow().values().all(|x| matches!(x, Value::Int(_))),
            _ => false,
        }),
        _ => false,
    };
    let (graph, q) = table_of(states, &rows, "Q.q")?;
    let opt = |name: &str| field(v, name).filter(|x| !matches!(x, Value::Nil));
    let num = |name: &str| opt(name).map(|x| number_of(&x, &format!("Q.{name}"))).transpose();
    let cnt = |name: &str| {
        opt(name)
            .map(|x| match &x {
                Value::Str(d) => d
                    .parse::<u64>()
                    .map_err(|_| QErr::new(format!("Q.{name} must be an int, not \"{d}\""))),
                _ => count_of(&x, &format!("Q.{name}")),
            })
            .transpose()
    };
    let goal = opt("goal").map(|g| state_name(&g, "Q.goal")).transpose()?;
    if let Some(g) = &goal {
        graph.lookup(g, "goal in Q.goal")?;
    }
    let meta = Meta {
        goal,
        alpha: num("alpha")?,
        episodes: cnt("episodes")?,
        seed: cnt("seed")?,
        stream: cnt("stream")?,
        learning_rate: num("learning_rate")?,
        epsilon: num("epsilon")?,
        max_steps: cnt("max_steps")?,
        step_reward: num("step_reward")?,
    };
    Ok(QTable { graph, q, meta, ints })
}

/// The door map of `qlearn.rooms`: room name → list of room names.
pub fn doors_from_value(v: &Value) -> QResult<Doors> {
    let entries = map_entries(v, "the door map")
        .map_err(|e| e.hint("write the doors as {\"A\": [\"E\"], \"B\": [\"D\", \"F\"], ...}"))?;
    entries
        .into_iter()
        .map(|(k, list)| {
            let room = key_name(&k, "the rooms of the door map")?;
            let what = format!("the doors of \"{room}\"");
            let doors = list_items(&list, &what)?
                .iter()
                .map(|t| state_name(t, &format!("every door of \"{room}\"")))
                .collect::<QResult<Vec<_>>>()?;
            Ok((room, doors))
        })
        .collect()
}

/// The places of `qlearn.to_svg`: state name → [column, row], for every
/// state.
pub fn places_from_value(v: &Value, g: &Graph) -> QResult<Vec<(f64, f64)>> {
    let mut out: Vec<Option<(f64, f64)>> = vec![None; g.len()];
    for (k, p) in map_entries(v, "the places")
        .map_err(|e| e.hint("give each state its [column, row]: {\"A\": [0, 0], \"B\": [1, 0], ...}"))?
    {
        let name = key_name(&k, "the keys of the places")?;
        let s = g
            .find(&name)
            .ok_or_else(|| unknown_state_in(&name, "state", "the places", g.states()))?;
        let xy = list_items(&p, &format!("the place of \"{name}\""))?;
        let [x, y] = xy.as_slice() else {
            return Err(QErr::new(format!(
                "the place of \"{name}\" must be [column, row], not {} numbers",
                xy.len()
            )));
        };
        let what = format!("the place of \"{name}\"");
        let (x, y) = (number_of(x, &what)?, number_of(y, &what)?);
        if x.abs() > 1e6 || y.abs() > 1e6 {
            return Err(QErr::new(format!("{what} is too far out ({x}, {y})")));
        }
        if let Some(slot) = out.get_mut(s) {
            *slot = Some((x, y));
        }
    }
    out.iter()
        .enumerate()
        .map(|(i, p)| p.ok_or_else(|| QErr::new(format!("the places have no place for \"{}\"", g.name(i)))))
        .collect()
}

/// The states of a matrix: its row numbers, from 0, as names.
fn index_names(n: usize) -> Vec<Rc<str>> {
    (0..n).map(|i| Rc::from(i.to_string().as_str())).collect()
}

/// R from its map form, or from the paper's matrix (a list of rows, -1 or
/// nil for no door, states numbered from 0); true for the matrix.
pub fn rewards_from_any(v: &Value) -> QResult<(Rewards, bool)> {
    match v {
        Value::List(l) => {
            let n = l.borrow().len();
            Ok((Rewards::from_matrix(index_names(n), matrix_from_value(v)?)?, true))
        }
        _ => Ok((rewards_from_value(v)?, false)),
    }
}

/// Q from its map form, or from a matrix as `train` returns for a matrix
/// R (nil where there is no action); true for the matrix.
pub fn qtable_from_any(v: &Value) -> QResult<(QTable, bool)> {
    let Value::List(l) = v else {
        return Ok((qtable_from_value(v)?, false));
    };
    let rows: Vec<Vec<Value>> = l
        .borrow()
        .iter()
        .enumerate()
        .map(|(i, row)| list_items(row, &format!("row {i} of Q")))
        .collect::<QResult<_>>()?;
    let ints = rows
        .iter()
        .flatten()
        .all(|x| matches!(x, Value::Int(_) | Value::Nil));
    let cells = rows
        .iter()
        .enumerate()
        .map(|(i, row)| {
            row.iter()
                .enumerate()
                .map(|(j, x)| match x {
                    Value::Nil => Ok(None),
                    other => number_of(other, &format!("Q[{i}][{j}]")).map(Some),
                })
                .collect()
        })
        .collect::<QResult<Vec<Vec<Option<f64>>>>>()?;
    let table = Rewards::from_matrix(index_names(rows.len()), cells)?;
    Ok((
        QTable {
            graph: table.graph,
            q: table.r,
            meta: Meta::default(),
            ints,
        },
        true,
    ))
}

/// Q in the form of the paper's matrix: row s, column t holds the value of
/// moving from s to t, nil where there is no such move.
pub fn qtable_to_matrix(t: &QTable) -> Value {
    let g = &t.graph;
    let rows = (0..g.len())
        .map(|s| {
            let mut row = vec![Value::Nil; g.len()];
            for (to, v) in g.row(s, &t.q) {
                if let Some(cell) = row.get_mut(to) {
                    *cell = number(v, t.ints);
                }
            }
            Value::list(row)
        })
        .collect();
    Value::list(rows)
}

/// Q in the form it came in: a matrix for a matrix, else the map.
pub fn qtable_to_any(t: &QTable, matrix: bool) -> Value {
    if matrix {
        qtable_to_matrix(t)
    } else {
        qtable_to_value(t)
    }
}

/// A state as the program names it: its number in a matrix, else its name.
pub fn state_value(g: &Graph, s: usize, matrix: bool) -> Value {
    if matrix {
        Value::Int(s as i64)
    } else {
        Value::Str(Text::from(g.name(s)))
    }
}

/// The rows of `qlearn.matrix`: numbers, with -1 or nil for "no action".
pub fn matrix_from_value(rows: &Value) -> QResult<Vec<Vec<Option<f64>>>> {
    list_items(rows, "the rows")?
        .iter()
        .enumerate()
        .map(|(i, row)| {
            list_items(row, &format!("row {i}"))?
                .iter()
                .enumerate()
                .map(|(j, x)| match x {
                    Value::Nil => Ok(None),
                    Value::Int(-1) => Ok(None),
                    other => number_of(other, &format!("entry [{i}][{j}]")).map(Some),
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r_value_round_trips() {
        let doors = vec![
            (Rc::from("A"), vec![Rc::from("B")]),
            (Rc::from("B"), vec![Rc::from("A")]),
        ];
        let r = Rewards::from_doors(doors, "B").unwrap();
        let v = rewards_to_value(&r);
        assert_eq!(
            v.display(),
            "{\"states\": [\"A\", \"B\"], \"r\": {\"A\": {\"B\": 100}, \"B\": {\"A\": 0, \"B\": 100}}}"
        );
        assert_eq!(rewards_from_value(&v).unwrap(), r);
    }

    #[test]
    fn q_value_round_trips() {
        let doors = vec![(Rc::from("A"), vec![Rc::from("B")]), (Rc::from("B"), vec![])];
        let r = Rewards::from_doors(doors, "B").unwrap();
        let t = QTable {
            graph: r.graph.clone(),
            q: vec![100.0, 125.5],
            meta: Meta {
                goal: Some(Rc::from("B")),
                alpha: Some(0.8),
                episodes: Some(3),
                ..Meta::default()
            },
            ints: false,
        };
        let v = qtable_to_value(&t);
        assert_eq!(
            v.display(),
            "{\"states\": [\"A\", \"B\"], \"goal\": \"B\", \"q\": {\"A\": {\"B\": 100.0}, \"B\": {\"B\": 125.5}}, \"alpha\": 0.8, \"episodes\": 3}"
        );
        assert_eq!(qtable_from_value(&v).unwrap(), t);
    }

    #[test]
    fn a_huge_seed_round_trips_exactly() {
        let r = Rewards::from_doors(vec![(Rc::from("A"), vec![])], "A").unwrap();
        let t = QTable {
            graph: r.graph,
            q: vec![0.0],
            meta: Meta {
                seed: Some(u64::MAX - 1),
                ..Meta::default()
            },
            ints: false,
        };
        let v = qtable_to_value(&t);
        assert!(
            v.display().contains("\"seed\": \"18446744073709551614\""),
            "{}",
            v.display()
        );
        assert_eq!(qtable_from_value(&v).unwrap(), t);
    }

    #[test]
    fn bad_values_are_errors() {
        let e = rewards_from_value(&Value::Int(3)).unwrap_err();
        assert!(e.msg.contains("R must be a map"));
        let e = qtable_from_value(&Value::map(IndexMap::new())).unwrap_err();
        assert!(e.msg.contains("no `states` field"));
        let e = matrix_from_value(&Value::list(vec![Value::list(vec![Value::str("x")])])).unwrap_err();
        assert!(e.msg.contains("entry [0][0] must be a number"), "{}", e.msg);
    }
}
