//! Converting rsx values to JSON for the wire, and back (the `msg`
//! module's messages, the scenario log). Not a standard module itself.

use indexmap::IndexMap;
use serde_json::Value as Json;

use crate::value::{Key, Value};

/// JSON for a value: lists, maps (keys become strings), numbers, strings,
/// booleans and nil. Functions cannot be sent.
pub fn to_json(v: &Value) -> Result<Json, String> {
    to_json_depth(v, 0)
}

fn to_json_depth(v: &Value, depth: usize) -> Result<Json, String> {
    if depth > 64 {
        return Err("the value is nested too deeply to send".into());
    }
    Ok(match v {
        Value::Nil => Json::Null,
        Value::Bool(b) => Json::Bool(*b),
        Value::Int(n) => Json::from(*n),
        Value::Float(x) => serde_json::Number::from_f64(*x)
            .map(Json::Number)
            .ok_or_else(|| format!("{x} cannot be sent (not a finite number)"))?,
        Value::Str(s) => Json::String(s.to_string()),
        Value::List(l) => Json::Array(
            l.borrow()
                .iter()
                .map(|x| to_json_depth(x, depth + 1))
                .collect::<Result<_, _>>()?,
        ),
        Value::Map(m) => {
            let mut out = serde_json::Map::new();
            for (k, x) in m.borrow().iter() {
                let key = match k {
                    Key::Str(s) => s.to_string(),
                    Key::Int(n) => n.to_string(),
                    Key::Bool(b) => b.to_string(),
                };
                out.insert(key, to_json_depth(x, depth + 1)?);
            }
            Json::Object(out)
        }
        Value::Func(_) | Value::Native(_) => return Err("a function cannot be sent in a message".into()),
    })
}

/// The rsx value of received JSON.
pub fn from_json(j: &Json) -> Value {
    match j {
        Json::Null => Value::Nil,
        Json::Bool(b) => Value::Bool(*b),
        Json::Number(n) => match n.as_i64() {
            Some(i) => Value::Int(i),
            None => Value::Float(n.as_f64().unwrap_or(0.0)),
        },
        Json::String(s) => Value::str(s),
        Json::Array(items) => Value::list(items.iter().map(from_json).collect()),
        Json::Object(m) => {
            let mut out = IndexMap::with_capacity(m.len());
            for (k, v) in m {
                out.insert(Key::str(k), from_json(v));
            }
            Value::map(out)
        }
    }
}
