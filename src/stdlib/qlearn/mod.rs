//! `import qlearn`: tabular Q-learning (the seed paper, section 3).
//!
//! The rsx-level API and its documentation are in `stdlib/qlearn.rsx`;
//! this is the native half: building R ([`model`]), training ([`train`]),
//! following the policy ([`policy`]), the shared map file ([`persist`]),
//! drawings ([`draw`]) and the progress bar ([`progress`]). [`convert`]
//! maps the tables to and from their rsx values.

pub mod convert;
pub mod draw;
pub mod model;
pub mod persist;
pub mod policy;
pub mod progress;
pub mod train;

use std::rc::Rc;

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::native::Ctx;
use crate::native::{required, NativeDef};
use crate::source::Span;
use crate::value::error::{RtError, RtResult};
use crate::value::{Key, Value};

use convert::{
    count_of, number_of, qtable_from_any, qtable_to_any, qtable_to_value, rewards_from_any,
    rewards_from_value, rewards_to_value, state_value,
};
use model::{Meta, QErr, QResult, QTable, Rewards};
use train::Params;

/// The natives of `qlearn` (documented in `stdlib/qlearn.rsx`).
pub static NATIVES: &[NativeDef] = &crate::native::table(
    3,
    [
        native!("rooms", 2, Some(2), rooms),
        native!("matrix", 2, Some(2), matrix),
        native!("train", 3, Some(4), train),
        native!("path", 3, Some(3), path),
        native!("best", 2, Some(2), best),
        native!("normalize", 1, Some(1), normalize),
        native!("save", 2, Some(2), save),
        native!("load", 1, Some(2), load),
        native!("to_dot", 1, Some(1), to_dot),
        native!("to_svg", 1, Some(3), to_svg),
    ],
);

/// Runs `f`, turning its error into a run-time error of `qlearn.name`.
fn wrap<T>(name: &str, span: Span, f: impl FnOnce() -> QResult<T>) -> RtResult<T> {
    f().map_err(|e| e.at(name, span))
}

/// The state `v` names: a state name, or in a matrix (`matrix`) the
/// number of its row.
fn goal_of(model: &model::Graph, v: &Value, what: &str, matrix: bool) -> QResult<usize> {
    let name = match v {
        Value::Int(n) if matrix => Rc::from(n.to_string().as_str()),
        _ if matrix => {
            return Err(QErr::new(format!(
                "{what} must be a row number of the matrix, not {}",
                v.type_name()
            )))
        }
        _ => convert::state_name(v, what)?,
    };
    model.lookup(&name, what)
}

fn file_of(v: &Value) -> QResult<String> {
    match v {
        Value::Str(s) if !s.is_empty() => Ok(s.to_string()),
        Value::Str(_) => Err(QErr::new("the file name is empty")),
        other => Err(QErr::new(format!(
            "the file must be a string, not {}",
            other.type_name()
        ))),
    }
}

fn rooms(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [doors, goal] = required::<2>("qlearn.rooms", args, span)?;
    wrap("rooms", span, || {
        let doors = convert::doors_from_value(doors)?;
        let goal = convert::state_name(goal, "the goal")?;
        Ok(rewards_to_value(&Rewards::from_doors(doors, &goal)?))
    })
}

fn matrix(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [states, rows] = required::<2>("qlearn.matrix", args, span)?;
    wrap("matrix", span, || {
        let states = convert::list_items(states, "the states")?
            .iter()
            .map(|s| convert::state_name(s, "every state"))
            .collect::<QResult<Vec<Rc<str>>>>()?;
        let rows = convert::matrix_from_value(rows)?;
        Ok(rewards_to_value(&Rewards::from_matrix(states, rows)?))
    })
}

const OPTIONS: &[&str] = &[
    "alpha",
    "episodes",
    "learning_rate",
    "epsilon",
    "max_steps",
    "step_reward",
];

/// The options form of `train`: `{alpha: .., episodes: .., ...}`.
fn options(v: &Value) -> QResult<Params> {
    let Value::Map(m) = v else {
        return Err(QErr::new("expected alpha and episodes, or a map of options"));
    };
    let m = m.borrow();
    for k in m.keys() {
        let name = match k {
            Key::Str(s) => s.to_string(),
            other => other.to_value().display(),
        };
        if !OPTIONS.contains(&name.as_str()) {
            let mut e = QErr::new(format!("unknown option `{name}`"));
            let close = OPTIONS.iter().find(|o| strsim::jaro_winkler(o, &name) > 0.8);
            e = match close {
                Some(o) => e.hint(format!("did you mean `{o}`?")),
                None => e.hint(format!("the options are {}", OPTIONS.join(", "))),
            };
            return Err(e);
        }
    }
    let get = |k: &str| m.get(&Key::str(k)).filter(|v| !matches!(v, Value::Nil));
    let need = |k: &str| {
        get(k).ok_or_else(|| {
            QErr::new(format!("the options need `{k}`"))
                .hint("write qlearn.train(R, goal, {alpha: 0.8, episodes: 1000, ...})")
        })
    };
    let mut p = Params::paper(
        number_of(need("alpha")?, "alpha")?,
        count_of(need("episodes")?, "episodes")?,
    );
    if let Some(v) = get("learning_rate") {
        p.learning_rate = number_of(v, "learning_rate")?;
    }
    if let Some(v) = get("epsilon") {
        p.epsilon = number_of(v, "epsilon")?;
    }
    if let Some(v) = get("max_steps") {
        p.max_steps = Some(count_of(v, "max_steps")?);
    }
    if let Some(v) = get("step_reward") {
        p.step_reward = number_of(v, "step_reward")?;
    }
    Ok(p)
}

fn train(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [r, goal, third] = required::<3>("qlearn.train", args, span)?;
    let it = cx.host();
    let (model, matrix, goal, params) = wrap("train", span, || {
        let (model, matrix) = rewards_from_any(r)?;
        let goal = goal_of(&model.graph, goal, "goal", matrix)?;
        let params = match args.get(3) {
            None => options(third)?,
            Some(episodes) => Params::paper(number_of(third, "alpha")?, count_of(episodes, "episodes")?),
        };
        params.check(&model, goal)?;
        Ok((model, matrix, goal, params))
    })?;
    it.streams += 1;
    let stream = it.streams;
    let mut rng = ChaCha8Rng::seed_from_u64(it.seed);
    rng.set_stream(stream);
    let interrupt = it.interrupt.clone();
    let mut progress = progress::Progress::new(params.episodes);
    // `--record`, `--live`: the progress on `/rsx/qlearn`.
    let observer = it.observer.clone();
    let episodes = params.episodes;
    let out = train::train(&model, goal, &params, &mut rng, |t| {
        progress.update(t.episode);
        if let Some(obs) = &observer {
            obs.training(&crate::robot::observe::Training {
                episode: t.episode,
                episodes,
                steps: t.updates,
                episode_steps: t.episode_steps,
                reward: t.reward,
            });
        }
        !interrupt.is_raised()
    });
    progress.finish();
    let Some(out) = out else {
        return Err(crate::native::stopped_in(it, span));
    };
    let meta = Meta {
        goal: model.graph.states().get(goal).cloned(),
        alpha: Some(params.alpha),
        episodes: Some(params.episodes),
        seed: Some(it.seed),
        stream: Some(stream),
        learning_rate: Some(params.learning_rate),
        epsilon: Some(params.epsilon),
        max_steps: params.max_steps,
        step_reward: Some(params.step_reward),
    };
    let t = QTable {
        graph: model.graph,
        q: out.q,
        meta,
        ints: false,
    };
    Ok(qtable_to_any(&t, matrix))
}

fn path(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [q, start, goal] = required::<3>("qlearn.path", args, span)?;
    wrap("path", span, || {
        let (t, matrix) = qtable_from_any(q)?;
        let start = goal_of(&t.graph, start, "start state", matrix)?;
        let goal = goal_of(&t.graph, goal, "goal", matrix)?;
        let p = policy::path(&t, start, goal)?;
        Ok(Value::list(
            p.into_iter().map(|s| state_value(&t.graph, s, matrix)).collect(),
        ))
    })
}

fn best(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [q, state] = required::<2>("qlearn.best", args, span)?;
    wrap("best", span, || {
        let (t, matrix) = qtable_from_any(q)?;
        let s = goal_of(&t.graph, state, "state", matrix)?;
        Ok(match t.best_next(s) {
            Some(target) => state_value(&t.graph, target, matrix),
            None => Value::Nil,
        })
    })
}

fn normalize(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [q] = required::<1>("qlearn.normalize", args, span)?;
    wrap("normalize", span, || {
        let (t, matrix) = qtable_from_any(q)?;
        Ok(qtable_to_any(&t.normalized(), matrix))
    })
}

fn save(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [q, file] = required::<2>("qlearn.save", args, span)?;
    let files = cx.host().files.clone();
    refuse_writes(&files, "save", span)?;
    wrap("save", span, || {
        let (t, _) = qtable_from_any(q)?;
        let file = file_of(file)?;
        persist::save_as(&t, &files.writable(&file).map_err(QErr::new)?, &file)?;
        Ok(Value::Nil)
    })
}

/// A program that may write no files (`rsx compile`) ends at a write:
/// `try` cannot catch the refusal, so it cannot go on differently from a
/// run that wrote the file.
fn refuse_writes(files: &crate::host::files::Files, func: &str, span: Span) -> RtResult<()> {
    match &files.no_writes {
        Some(why) => Err(RtError::refused(format!("`qlearn.{func}`: {why}"), span)),
        None => Ok(()),
    }
}

fn load(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [file] = required::<1>("qlearn.load", args, span)?;
    let files = cx.host().files.clone();
    wrap("load", span, || {
        let file = file_of(file)?;
        let t = persist::load_as(&files.path(&file), &file)?;
        if let Some(r) = args.get(1) {
            let r = rewards_from_value(r)?;
            if let Some(why) = policy::mismatch(&t.graph, &r.graph) {
                return Err(QErr::new(format!("\"{file}\" does not fit R: {why}"))
                    .hint("the map was learned on other rooms; train again on this R"));
            }
        }
        Ok(qtable_to_value(&t))
    })
}

fn to_dot(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [q] = required::<1>("qlearn.to_dot", args, span)?;
    wrap("to_dot", span, || {
        Ok(Value::str(&draw::to_dot(&qtable_from_any(q)?.0)))
    })
}

fn to_svg(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [q] = required::<1>("qlearn.to_svg", args, span)?;
    let files = cx.host().files.clone();
    if !matches!(args.get(1), None | Some(Value::Nil)) {
        refuse_writes(&files, "to_svg", span)?;
    }
    wrap("to_svg", span, || {
        let (t, _) = qtable_from_any(q)?;
        let places = match args.get(2) {
            None | Some(Value::Nil) => None,
            Some(v) => Some(convert::places_from_value(v, &t.graph)?),
        };
        let svg = draw::to_svg(&t, places.as_deref());
        match args.get(1) {
            None | Some(Value::Nil) => {}
            Some(f) => {
                let name = file_of(f)?;
                let path = files.writable(&name).map_err(QErr::new)?;
                persist::write_file_as(&path, &name, svg.as_bytes())?
            }
        }
        Ok(Value::str(&svg))
    })
}
