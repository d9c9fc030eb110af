//! The shared map on disk: a Q table as JSON (state names, values, and how
//! it was learned), written atomically, read back with every field checked.
//!
//! The file looks like
//! ```json
//! {
//!   "format": "rsx-qlearn",
//!   "version": 1,
//!   "states": ["A", "B", "C", "D", "E", "F"],
//!   "goal": "F",
//!   "alpha": 0.8,
//!   "episodes": 1000,
//!   "seed": 0,
//!   "stream": 1,
//!   "q": {
//!     "A": {"E": 400.0},
//!     "B": {"D": 320.0, "F": 500.0}
//!   }
//! }
//! ```
//! A write goes to a temporary file in the same directory, is flushed to
//! disk, and is renamed over the target, so a crash leaves either the old
//! file or the new one, never half of one.

use std::io::Write;
use std::path::Path;
use std::rc::Rc;

use serde_json::Value as Json;

use super::model::{named_table, Meta, QErr, QResult, QTable};

/// The `format` field of a map file.
pub const FORMAT: &str = "rsx-qlearn";
/// The version this build writes and reads.
pub const VERSION: u64 = 1;
/// Largest map file `load` reads.
pub const MAX_FILE: u64 = 64 << 20;

fn json<T: serde::Serialize + ?Sized>(v: &T) -> String {
    // Serializing strings and numbers into a String cannot fail.
    serde_json::to_string(v).unwrap_or_default()
}

fn number(x: f64, ints: bool) -> String {
    if ints && x.fract() == 0.0 && x.abs() < 9.0e15 {
        format!("{}", x as i64)
    } else {
        json(&x)
    }
}

/// The JSON text of a Q table.
pub fn to_json(t: &QTable) -> QResult<String> {
    if t.q.iter().any(|x| !x.is_finite()) {
        return Err(QErr::new("Q holds a value that is not a finite number"));
    }
    let g = &t.graph;
    let m = &t.meta;
    let mut out = String::with_capacity(64 + 32 * g.actions());
    out.push_str("{\n");
    out.push_str(&format!(
        "  \"format\": {},\n  \"version\": {VERSION},\n",
        json(FORMAT)
    ));
    let names: Vec<String> = g.states().iter().map(|s| json(&**s)).collect();
    out.push_str(&format!("  \"states\": [{}],\n", names.join(", ")));
    let mut field = |k: &str, v: Option<String>| {
        if let Some(v) = v {
            out.push_str(&format!("  \"{k}\": {v},\n"));
        }
    };
    field("goal", m.goal.as_deref().map(json));
    field("alpha", m.alpha.map(|x| json(&x)));
    field("episodes", m.episodes.map(|x| x.to_string()));
    field("seed", m.seed.map(|x| x.to_string()));
    field("stream", m.stream.map(|x| x.to_string()));
    field("learning_rate", m.learning_rate.map(|x| json(&x)));
    field("epsilon", m.epsilon.map(|x| json(&x)));
    field("max_steps", m.max_steps.map(|x| x.to_string()));
    field("step_reward", m.step_reward.map(|x| json(&x)));
    out.push_str("  \"q\": {");
    for s in 0..g.len() {
        out.push_str(if s == 0 { "\n    " } else { ",\n    " });
        out.push_str(&json(g.name(s)));
        out.push_str(": {");
        for (i, (to, v)) in g.row(s, &t.q).enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            out.push_str(&json(g.name(to)));
            out.push_str(": ");
            out.push_str(&number(v, t.ints));
        }
        out.push('}');
    }
    out.push_str("\n  }\n}\n");
    Ok(out)
}

/// A Q table from JSON text; `name` is the file for messages.
pub fn from_json(text: &str, name: &str) -> QResult<QTable> {
    let not_map = |why: String| {
        QErr::new(format!("\"{name}\" is not a Q map: {why}"))
            .hint("a Q map is a file written by `qlearn.save`")
    };
    let root: Json = serde_json::from_str(text).map_err(|e| not_map(e.to_string()))?;
    let Json::Object(top) = root else {
        return Err(not_map("it is not a JSON object".to_string()));
    };
    match top.get("format") {
        Some(Json::String(f)) if f == FORMAT => {}
        Some(other) => return Err(not_map(format!("its format is {other}, not \"{FORMAT}\""))),
        None => return Err(not_map("it has no \"format\" field".to_string())),
    }
    match top.get("version") {
        Some(Json::Number(n)) if n.as_u64() == Some(VERSION) => {}
        Some(other) => {
            return Err(QErr::new(format!(
                "\"{name}\" is a Q map of version {other}; this rsx reads version {VERSION}"
            )))
        }
        None => return Err(not_map("it has no \"version\" field".to_string())),
    }
    let bad = |field: &str, want: &str| not_map(format!("its {field} must be {want}"));
    let opt = |k: &str| top.get(k).filter(|v| !v.is_null());
    let float = |k: &str| {
        opt(k)
            .map(|v| {
                v.as_f64()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| bad(k, "a number"))
            })
            .transpose()
    };
    let count = |k: &str| {
        let q = format!("\"{k}\"");
        opt(k)
            .map(|v| v.as_u64().ok_or_else(|| bad(&q, "a whole number, 0 or more")))
            .transpose()
    };
    let text_of = |v: &Json, k: &str| v.as_str().map(Rc::<str>::from).ok_or_else(|| bad(k, "a string"));

    let Some(Json::Array(list)) = top.get("states") else {
        return Err(bad("\"states\"", "a list of state names"));
    };
    let states = list
        .iter()
        .map(|v| text_of(v, "\"states\""))
        .collect::<QResult<Vec<_>>>()?;
    let Some(Json::Object(rows_in)) = top.get("q") else {
        return Err(bad("\"q\"", "an object of rows: {\"A\": {\"E\": 400.0}, ...}"));
    };
    let mut ints = true;
    let mut rows = Vec::with_capacity(rows_in.len());
    for (s, cells_in) in rows_in {
        let Json::Object(cells_in) = cells_in else {
            return Err(bad(&format!("q[{}]", json(s)), "an object"));
        };
        let mut row = Vec::with_capacity(cells_in.len());
        for (t, x) in cells_in {
            let field = format!("q[{}][{}]", json(s), json(t));
            let Json::Number(x) = x else {
                return Err(bad(&field, "a number"));
            };
            ints &= x.is_i64() || x.is_u64();
            let v = x
                .as_f64()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&field, "a finite number"))?;
            row.push((Rc::from(t.as_str()), v));
        }
        rows.push((Rc::from(s.as_str()), row));
    }
    let (graph, q) = named_table(states, rows, "its q").map_err(|e| QErr {
        msg: format!("\"{name}\" is not a valid Q map: {}", e.msg),
        hint: e.hint,
    })?;
    let goal = opt("goal").map(|v| text_of(v, "\"goal\"")).transpose()?;
    if let Some(g) = &goal {
        if graph.find(g).is_none() {
            return Err(not_map(format!("its goal \"{g}\" is not one of its states")));
        }
    }
    let meta = Meta {
        goal,
        alpha: float("alpha")?,
        episodes: count("episodes")?,
        seed: count("seed")?,
        stream: count("stream")?,
        learning_rate: float("learning_rate")?,
        epsilon: float("epsilon")?,
        max_steps: count("max_steps")?,
        step_reward: float("step_reward")?,
    };
    Ok(QTable { graph, q, meta, ints })
}

/// Writes `bytes` to `path` atomically: a temporary file beside it, flushed
/// to disk, then renamed over `path` (and the directory flushed too).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    // The directory's own error (no such directory, ...) says more than
    // tempfile's, which names the temporary file.
    if !std::fs::metadata(dir)?.is_dir() {
        let msg = format!("\"{}\" is not a directory", dir.display());
        return Err(std::io::Error::new(std::io::ErrorKind::NotADirectory, msg));
    }
    let mut tmp = tempfile::Builder::new()
        .prefix(".rsx-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| std::io::Error::from(e.kind()))?;
    tmp.write_all(bytes)?;
    tmp.flush()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    #[cfg(unix)]
    {
        // Make the rename itself durable; not every file system allows it.
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// The error of a failed write, for the user: about `shown` (the name as
/// the program wrote it), without the name of the temporary file.
pub fn write_error(shown: &str, e: std::io::Error) -> QErr {
    QErr::new(format!("cannot write \"{shown}\": {e}"))
}

/// Writes `bytes` to `path` atomically, with a user-facing error.
pub fn write_file(path: &Path, bytes: &[u8]) -> QResult<()> {
    write_file_as(path, &path.display().to_string(), bytes)
}

/// [`write_file`], naming the file `shown` in errors.
pub fn write_file_as(path: &Path, shown: &str, bytes: &[u8]) -> QResult<()> {
    write_atomic(path, bytes).map_err(|e| write_error(shown, e))
}

/// Saves a Q table to `path`.
pub fn save(t: &QTable, path: &Path) -> QResult<()> {
    save_as(t, path, &path.display().to_string())
}

/// [`save`], naming the file `shown` in errors.
pub fn save_as(t: &QTable, path: &Path, shown: &str) -> QResult<()> {
    write_file_as(path, shown, to_json(t)?.as_bytes())
}

/// Loads a Q table from `path`.
pub fn load(path: &Path) -> QResult<QTable> {
    load_as(path, &path.display().to_string())
}

/// [`load`], naming the file `name` in errors.
pub fn load_as(path: &Path, name: &str) -> QResult<QTable> {
    let cannot = |e: std::io::Error| QErr::new(format!("cannot read \"{name}\": {e}"));
    let meta = std::fs::metadata(path).map_err(cannot)?;
    if meta.is_dir() {
        return Err(QErr::new(format!("cannot read \"{name}\": it is a directory")));
    }
    if meta.len() > MAX_FILE {
        return Err(QErr::new(format!(
            "\"{name}\" is {} bytes; a Q map may have at most {MAX_FILE}",
            meta.len()
        )));
    }
    let bytes = std::fs::read(path).map_err(cannot)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| QErr::new(format!("\"{name}\" is not a Q map: it is not UTF-8 text")))?;
    from_json(&text, name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stdlib::qlearn::model::Rewards;

    fn table() -> QTable {
        let doors = vec![
            (Rc::from("A \"1\""), vec![Rc::from("B")]),
            (Rc::from("B"), vec![Rc::from("A \"1\"")]),
        ];
        let r = Rewards::from_doors(doors, "B").unwrap();
        QTable {
            graph: r.graph,
            q: vec![500.0, 0.1 + 0.2, 499.99999999999994],
            meta: Meta {
                goal: Some(Rc::from("B")),
                alpha: Some(0.8),
                episodes: Some(10),
                seed: Some(u64::MAX),
                stream: Some(1),
                ..Meta::default()
            },
            ints: false,
        }
    }

    #[test]
    fn json_round_trips_exactly() {
        let t = table();
        let text = to_json(&t).unwrap();
        assert!(
            text.contains("\"q\": {\n    \"A \\\"1\\\"\": {\"B\": 500.0},"),
            "{text}"
        );
        assert_eq!(from_json(&text, "x").unwrap(), t);
        let n = t.normalized();
        let text = to_json(&n).unwrap();
        assert!(text.contains("{\"B\": 100}"), "{text}");
        assert_eq!(from_json(&text, "x").unwrap(), n);
    }

    #[test]
    fn bad_files_are_refused() {
        let err = |text: &str| from_json(text, "m.json").unwrap_err().msg;
        assert!(err("{").contains("\"m.json\" is not a Q map: EOF"));
        assert!(err("[1]").contains("is not a Q map"));
        assert!(err("{\"format\": \"x\"}").contains("its format is \"x\""));
        assert!(err("{\"format\": \"rsx-qlearn\", \"version\": 2}").contains("version 2"));
        let good = to_json(&table()).unwrap();
        assert!(err(&good.replace("\"states\"", "\"statez\""))
            .contains("its \"states\" must be a list of state names"));
        assert!(err(&good.replace("\"B\": 500.0", "\"C\": 500.0")).contains("unknown state \"C\" in its q"));
        assert!(err(&good.replace("500.0", "\"x\"")).contains("not a Q map"));
        assert!(err(&good.replace("\"goal\": \"B\"", "\"goal\": \"Z\"")).contains("goal \"Z\""));
        assert!(err(&good.replace("\"B\"]", "\"A \\\"1\\\"\"]")).contains("twice"));
        assert!(
            err(&good.replace("\"seed\": 18446744073709551615", "\"seed\": -1"))
                .contains("its \"seed\" must be a whole")
        );
        assert!(
            err(&good.replace("\"goal\": \"B\"", "\"goal\": 3")).contains("its \"goal\" must be a string")
        );
        assert!(err(&good.replace("{\"B\": 500.0}", "[]")).contains("must be an object"));
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.json");
        save(&table(), &p).unwrap();
        let mut t = table();
        t.q[0] = 1.0;
        save(&t, &p).unwrap();
        assert_eq!(load(&p).unwrap(), t);
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("m.json")]);
        let e = load(&dir.path().join("nope.json")).unwrap_err();
        assert!(e.msg.contains("cannot read"));
        let e = save(&t, &dir.path().join("no/such/dir/m.json")).unwrap_err();
        assert!(e.msg.contains("cannot write"));
    }
}
