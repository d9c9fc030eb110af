//! Drawing a learned policy: DOT text for Graphviz and a self-contained SVG.
//!
//! States are nodes (the goal drawn double), every action is an arrow
//! labelled with its normalized value (percent of the largest entry), and
//! the best actions of each state (all of them on a tie, when the best is
//! above 0) are bold. The SVG places up to 16 states on a circle and more
//! on a square grid in state order (row by row), unless the caller gives
//! each state its place.

use std::fmt::Write as _;

use super::model::QTable;

const BEST: &str = "#1f4e9c";
const OTHER: &str = "#b4b4b4";
const OTHER_TEXT: &str = "#7a7a7a";
const GOAL_FILL: &str = "#e3f4e1";
const GOAL_STROKE: &str = "#2e7d32";

/// One action as drawn.
struct Arrow {
    from: usize,
    to: usize,
    /// Its value as a percentage of the largest.
    pct: i64,
    /// Whether it is a best action of its state (of a positive value).
    best: bool,
}

/// Every action, state by state.
fn arrows(t: &QTable) -> Vec<Arrow> {
    let n = t.normalized();
    let g = &t.graph;
    let mut out = Vec::with_capacity(g.actions());
    for s in 0..g.len() {
        let top = t.max_of(s);
        for ((to, v), (_, pct)) in g.row(s, &t.q).zip(g.row(s, &n.q)) {
            out.push(Arrow {
                from: s,
                to,
                pct: pct as i64,
                best: top > 0.0 && v == top,
            });
        }
    }
    out
}

fn caption(t: &QTable) -> String {
    let m = &t.meta;
    let mut parts = Vec::new();
    if let Some(g) = &m.goal {
        parts.push(format!("goal {g}"));
    }
    if let Some(a) = m.alpha {
        parts.push(format!("alpha {a}"));
    }
    if let Some(e) = m.episodes {
        parts.push(format!("{e} episodes"));
    }
    if let Some(s) = m.seed {
        parts.push(format!("seed {s}"));
    }
    parts.join(", ")
}

fn dot_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => {}
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The policy as a Graphviz digraph.
pub fn to_dot(t: &QTable) -> String {
    let g = &t.graph;
    let arrows = arrows(t);
    let mut out = String::new();
    out.push_str("digraph qlearn {\n");
    out.push_str("  // bold arrows: the best actions; labels: percent of the largest Q value\n");
    let cap = caption(t);
    if !cap.is_empty() {
        let _ = writeln!(
            out,
            "  graph [label={}, labelloc=t, fontname=\"Helvetica\"];",
            dot_str(&cap)
        );
    }
    out.push_str("  node [shape=circle, fontname=\"Helvetica\"];\n");
    out.push_str("  edge [fontname=\"Helvetica\", fontsize=10];\n");
    let goal = t.meta.goal.as_ref().and_then(|n| g.find(n));
    for s in 0..g.len() {
        if Some(s) == goal {
            let _ = writeln!(
                out,
                "  {} [shape=doublecircle, style=filled, fillcolor=\"{GOAL_FILL}\", color=\"{GOAL_STROKE}\"];",
                dot_str(g.name(s))
            );
        } else {
            let _ = writeln!(out, "  {};", dot_str(g.name(s)));
        }
    }
    for a in &arrows {
        let (from, to) = (dot_str(g.name(a.from)), dot_str(g.name(a.to)));
        let style = if a.best {
            format!("penwidth=3, color=\"{BEST}\", fontcolor=\"{BEST}\"")
        } else {
            format!("color=\"{OTHER}\", fontcolor=\"{OTHER_TEXT}\"")
        };
        let _ = writeln!(out, "  {from} -> {to} [label=\"{}\", {style}];", a.pct);
    }
    out.push_str("}\n");
    out
}

fn xml(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

#[derive(Clone, Copy)]
struct P {
    x: f64,
    y: f64,
}

impl P {
    fn add(self, o: P, k: f64) -> P {
        P {
            x: self.x + o.x * k,
            y: self.y + o.y * k,
        }
    }
    fn to(self, o: P) -> P {
        P {
            x: o.x - self.x,
            y: o.y - self.y,
        }
    }
    fn len(self) -> f64 {
        (self.x * self.x + self.y * self.y).sqrt()
    }
    fn unit(self) -> P {
        let l = self.len().max(1e-9);
        P {
            x: self.x / l,
            y: self.y / l,
        }
    }
}

const NODE_R: f64 = 22.0;

/// Node centres, and the direction a self-loop points (away from the
/// middle of the drawing).
fn layout(n: usize) -> (Vec<P>, Vec<P>) {
    if n <= 16 {
        let radius = (n as f64 * 30.0).max(130.0);
        let c = P { x: radius, y: radius };
        let pos: Vec<P> = (0..n)
            .map(|i| {
                let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * i as f64 / n as f64;
                P {
                    x: c.x + radius * a.cos(),
                    y: c.y + radius * a.sin(),
                }
            })
            .collect();
        let out = pos
            .iter()
            .map(|p| c.to(*p).unit())
            .map(|u| if u.len() < 0.5 { P { x: 0.0, y: -1.0 } } else { u })
            .collect();
        (pos, out)
    } else {
        let cols = (n as f64).sqrt().ceil() as usize;
        let step = 96.0;
        let pos = (0..n)
            .map(|i| P {
                x: (i % cols) as f64 * step,
                y: (i / cols) as f64 * step,
            })
            .collect();
        (pos, vec![P { x: 0.0, y: -1.0 }; n])
    }
}

/// Grid spacing of given places, in pixels.
pub const PLACE_STEP: f64 = 96.0;

/// The policy as an SVG document. `places`, when given, puts state `i` at
/// column `places[i].0`, row `places[i].1` (grid units, any numbers).
pub fn to_svg(t: &QTable, places: Option<&[(f64, f64)]>) -> String {
    let g = &t.graph;
    let arrows = arrows(t);
    let (mut pos, out_dir) = match places {
        Some(pl) => {
            let pos: Vec<P> = pl
                .iter()
                .map(|&(x, y)| P {
                    x: x * PLACE_STEP,
                    y: y * PLACE_STEP,
                })
                .collect();
            let dirs = away_from_neighbours(g, &pos);
            (pos, dirs)
        }
        None => layout(g.len()),
    };
    let margin = 110.0;
    let top = 56.0;
    let (min_x, min_y) = pos
        .iter()
        .fold((f64::MAX, f64::MAX), |(a, b), p| (a.min(p.x), b.min(p.y)));
    for p in pos.iter_mut() {
        p.x += margin - min_x;
        p.y += margin + top - min_y;
    }
    let (max_x, max_y) = pos
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), p| (a.max(p.x), b.max(p.y)));
    let (w, h) = ((max_x + margin).max(360.0), max_y + margin + 28.0);
    let goal = t.meta.goal.as_ref().and_then(|n| g.find(n));
    let radius = |i: usize| if Some(i) == goal { NODE_R + 4.0 } else { NODE_R };

    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"Helvetica, Arial, sans-serif\">"
    );
    s.push_str("  <defs>\n");
    for (id, color) in [("best", BEST), ("other", OTHER)] {
        let _ = writeln!(
            s,
            "    <marker id=\"arrow-{id}\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"7\" markerHeight=\"7\" markerUnits=\"userSpaceOnUse\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"{color}\"/></marker>"
        );
    }
    s.push_str("  </defs>\n");
    let _ = writeln!(s, "  <rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(
        s,
        "  <text x=\"16\" y=\"26\" font-size=\"17\" font-weight=\"bold\" fill=\"#222\">Learned policy</text>"
    );
    let cap = caption(t);
    if !cap.is_empty() {
        let _ = writeln!(
            s,
            "  <text x=\"16\" y=\"46\" font-size=\"12\" fill=\"#555\">{}</text>",
            xml(&cap)
        );
    }
    let _ = writeln!(
        s,
        "  <text x=\"16\" y=\"{:.0}\" font-size=\"11\" fill=\"#555\">bold arrows: best actions; labels: percent of the largest Q value</text>",
        h - 12.0
    );

    // Other arrows first, best ones on top.
    for pass in [false, true] {
        let _ = writeln!(s, "  <g class=\"{}\">", if pass { "best" } else { "other" });
        for a in arrows.iter().filter(|a| a.best == pass) {
            let (st, to, pct) = (a.from, a.to, a.pct);
            // A place for every state (layout and places give one each).
            let (Some(&from_at), Some(&dir), Some(&to_at)) = (pos.get(st), out_dir.get(st), pos.get(to))
            else {
                continue;
            };
            let (color, width, marker, text, weight) = if pass {
                (BEST, 3.0, "best", BEST, "bold")
            } else {
                (OTHER, 1.3, "other", OTHER_TEXT, "normal")
            };
            let (path, label) = if to == st {
                loop_path(from_at, dir, radius(st))
            } else {
                arc_path(from_at, to_at, radius(st), radius(to))
            };
            let _ = writeln!(
                s,
                "    <path d=\"{path}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"{width}\" marker-end=\"url(#arrow-{marker})\"><title>{} → {}: {}</title></path>",
                xml(g.name(st)),
                xml(g.name(to)),
                pct
            );
            let _ = writeln!(
                s,
                "    <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" font-weight=\"{weight}\" fill=\"{text}\" text-anchor=\"middle\" dy=\"0.35em\">{}</text>",
                label.x, label.y, pct
            );
        }
        s.push_str("  </g>\n");
    }

    s.push_str("  <g class=\"states\">\n");
    for (i, p) in pos.iter().enumerate() {
        let name = g.name(i);
        let size = (15.0f64).min(2.6 * NODE_R / (name.chars().count().max(1) as f64));
        if Some(i) == goal {
            let _ = writeln!(
                s,
                "    <circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{:.1}\" fill=\"{GOAL_FILL}\" stroke=\"{GOAL_STROKE}\" stroke-width=\"2\"/>",
                p.x,
                p.y,
                NODE_R + 4.0
            );
            let _ = writeln!(
                s,
                "    <circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{NODE_R:.1}\" fill=\"{GOAL_FILL}\" stroke=\"{GOAL_STROKE}\" stroke-width=\"2\"/>",
                p.x, p.y
            );
        } else {
            let _ = writeln!(
                s,
                "    <circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{NODE_R:.1}\" fill=\"white\" stroke=\"#333\" stroke-width=\"1.5\"/>",
                p.x, p.y
            );
        }
        let _ = writeln!(
            s,
            "    <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{size:.1}\" fill=\"#111\" text-anchor=\"middle\" dy=\"0.35em\">{}</text>",
            p.x,
            p.y,
            xml(name)
        );
    }
    s.push_str("  </g>\n</svg>\n");
    s
}

/// A gently bent arrow from node `a` to node `b` (the arrow back from `b`
/// bends the other way), and where its label goes.
fn arc_path(a: P, b: P, ra: f64, rb: f64) -> (String, P) {
    let d = a.to(b);
    let len = d.len();
    let u = d.unit();
    let normal = P { x: u.y, y: -u.x };
    let mid = a.add(d, 0.5);
    let ctrl = mid.add(normal, (len * 0.12).clamp(8.0, 40.0));
    let start = a.add(a.to(ctrl).unit(), ra + 1.0);
    let end = b.add(b.to(ctrl).unit(), rb + 2.0);
    // The curve's midpoint, pushed a little further out for the label.
    let top = P {
        x: 0.25 * start.x + 0.5 * ctrl.x + 0.25 * end.x,
        y: 0.25 * start.y + 0.5 * ctrl.y + 0.25 * end.y,
    };
    let label = top.add(normal, 9.0);
    (
        format!(
            "M{:.1},{:.1} Q{:.1},{:.1} {:.1},{:.1}",
            start.x, start.y, ctrl.x, ctrl.y, end.x, end.y
        ),
        label,
    )
}

/// For each state of a laid-out grid, the direction its self-loop points:
/// away from the states it has actions to or from (their arrows and labels
/// lie that way), upwards when they balance out.
fn away_from_neighbours(g: &super::model::Graph, pos: &[P]) -> Vec<P> {
    let mut pull = vec![P { x: 0.0, y: 0.0 }; pos.len()];
    for s in 0..g.len() {
        for &t in g.targets_of(s) {
            let t = t as usize;
            let (Some(&a), Some(&b)) = (pos.get(s), pos.get(t)) else {
                continue;
            };
            if t == s || a.to(b).len() < 1e-9 {
                continue;
            }
            let d = a.to(b).unit();
            if let Some(p) = pull.get_mut(s) {
                *p = p.add(d, 1.0);
            }
            if let Some(p) = pull.get_mut(t) {
                *p = p.add(d, -1.0);
            }
        }
    }
    pull.into_iter()
        .map(|p| {
            if p.len() < 1e-6 {
                P { x: 0.0, y: -1.0 }
            } else {
                // Opposite to where the neighbours are.
                P { x: -p.x, y: -p.y }.unit()
            }
        })
        .collect()
}

/// A loop from a node back to itself, pointing `dir`, and its label spot.
fn loop_path(c: P, dir: P, r: f64) -> (String, P) {
    let ang = dir.y.atan2(dir.x);
    let at = |da: f64, r: f64| P {
        x: c.x + r * (ang + da).cos(),
        y: c.y + r * (ang + da).sin(),
    };
    let spread = 0.45;
    let start = at(-spread, r + 1.0);
    let end = at(spread, r + 2.0);
    let c1 = at(-spread * 1.6, r * 3.2);
    let c2 = at(spread * 1.6, r * 3.2);
    let label = at(0.0, r * 3.0 + 8.0);
    (
        format!(
            "M{:.1},{:.1} C{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}",
            start.x, start.y, c1.x, c1.y, c2.x, c2.y, end.x, end.y
        ),
        label,
    )
}

#[cfg(test)]
mod tests {
    use std::rc::Rc;

    use super::*;
    use crate::stdlib::qlearn::model::{Meta, Rewards};

    fn table() -> QTable {
        let doors = vec![
            (Rc::from("A"), vec![Rc::from("B<&>")]),
            (Rc::from("B<&>"), vec![Rc::from("A")]),
        ];
        let r = Rewards::from_doors(doors, "B<&>").unwrap();
        // A->B, B->A, B->B
        QTable {
            graph: r.graph,
            q: vec![500.0, 400.0, 500.0],
            meta: Meta {
                goal: Some(Rc::from("B<&>")),
                ..Meta::default()
            },
            ints: false,
        }
    }

    #[test]
    fn dot_marks_best_actions() {
        let d = to_dot(&table());
        assert!(d.contains("\"A\" -> \"B<&>\" [label=\"100\", penwidth=3"), "{d}");
        assert!(d.contains("\"B<&>\" -> \"A\" [label=\"80\", color="), "{d}");
        assert!(
            d.contains("\"B<&>\" -> \"B<&>\" [label=\"100\", penwidth=3"),
            "{d}"
        );
        assert!(d.contains("\"B<&>\" [shape=doublecircle"));
    }

    #[test]
    fn svg_is_escaped_and_balanced() {
        let s = to_svg(&table(), None);
        assert!(s.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(s.contains(">B&lt;&amp;&gt;</text>"));
        assert!(!s.contains("B<&>"));
        assert_eq!(s.matches("<path d=\"M").count(), 3 + 2);
        assert_eq!(s.matches("<g").count(), s.matches("</g>").count());
        assert_eq!(s.matches("stroke-width=\"3\"").count(), 2);
    }

    #[test]
    fn places_put_states_where_asked() {
        let s = to_svg(&table(), Some(&[(0.0, 0.0), (2.0, 1.0)]));
        // Shifted by the margin (110) and the title (56).
        assert!(s.contains("<circle cx=\"110.0\" cy=\"166.0\" r=\"22.0\""), "{s}");
        assert!(s.contains("<circle cx=\"302.0\" cy=\"262.0\" r=\"22.0\""), "{s}");
    }

    /// In a grid laid out by `places`, a self-loop and its label point
    /// away from the state's neighbours, not into their arrows.
    #[test]
    fn a_self_loop_points_away_from_the_neighbours() {
        // B (the goal, with its self-loop) at the lower right of A.
        let s = to_svg(&table(), Some(&[(0.0, 0.0), (1.0, 1.0)]));
        let lines: Vec<&str> = s.lines().collect();
        let at = lines
            .iter()
            .position(|l| l.contains("<title>B&lt;&amp;&gt; → B&lt;&amp;&gt;"))
            .expect("the self-loop");
        let label = lines[at + 1];
        let num = |key: &str| -> f64 {
            let from = label.find(key).unwrap() + key.len();
            label[from..].split('"').next().unwrap().parse().unwrap()
        };
        // B's centre: (1, 1) grid units from A at (110, 166).
        let (bx, by) = (110.0 + PLACE_STEP, 166.0 + PLACE_STEP);
        assert!(num("x=\"") > bx + 20.0 && num("y=\"") > by + 20.0, "{label}");
        let dirs = away_from_neighbours(&table().graph, &[P { x: 0.0, y: 0.0 }, P { x: 1.0, y: 1.0 }]);
        assert!(
            (dirs[1].x - dirs[1].y).abs() < 1e-9 && dirs[1].x > 0.0,
            "({}, {})",
            dirs[1].x,
            dirs[1].y
        );
    }

    #[test]
    fn big_tables_use_a_grid() {
        let (pos, _) = layout(25);
        assert_eq!(pos[6].x, 96.0);
        assert_eq!(pos[6].y, 96.0);
    }
}
