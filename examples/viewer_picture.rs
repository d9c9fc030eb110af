//! Draws a recording (`rsx run --record FILE.mcap`) as an SVG picture: the
//! last `/rsx/arena` scene (floor, landmarks, the path walked, the robot)
//! and a plot of the `/rsx/servo/N` positions over the first seconds, as
//! Foxglove's 3D and Plot panels show them. It made `docs/viewer.png`:
//!
//!     rsx run examples/walker.rsx --virtual-time --record walker.mcap
//!     cargo run --example viewer_picture -- walker.mcap walker.svg
//!     rsvg-convert walker.svg -o docs/viewer.png
//!
//! A documentation tool, not part of rsx.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use foxglove::messages::SceneUpdate;
use foxglove::Decode;

/// Seconds of the servo plot.
const PLOT_SECONDS: f64 = 6.0;
const COLORS: [&str; 6] = ["#4e98e2", "#f5774d", "#61cbb4", "#f7df71", "#dc86dc", "#a0a0a0"];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(input), Some(output)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: viewer_picture RECORDING.mcap OUT.svg");
        std::process::exit(2);
    };
    let bytes = std::fs::read(input).expect("the recording");
    let mut scene = None;
    let mut servos: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a message");
        let t = m.log_time as f64 / 1e9;
        if m.channel.topic.ends_with("/arena") {
            scene = Some(SceneUpdate::decode(&m.data[..]).expect("a SceneUpdate"));
        } else if let Some(n) = m.channel.topic.strip_prefix("/rsx/servo/") {
            if t <= PLOT_SECONDS {
                let v: serde_json::Value = serde_json::from_slice(&m.data).expect("JSON");
                let pos = v["pos"].as_f64().unwrap_or(0.0);
                servos.entry(format!("servo {n}")).or_default().push((t, pos));
            }
        }
    }
    let mut svg = String::new();
    let (w, h) = (1000.0, 460.0);
    let _ = writeln!(
        svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="DejaVu Sans, sans-serif" font-size="13"><rect width="{w}" height="{h}" fill="#15151f"/>"##
    );
    if let Some(s) = &scene {
        arena(&mut svg, s, 20.0, 40.0, 400.0);
    }
    plot(&mut svg, &servos, 470.0, 40.0, 510.0, 380.0);
    svg.push_str("</svg>\n");
    std::fs::write(output, svg).expect("write the SVG");
}

fn arena(svg: &mut String, s: &SceneUpdate, x0: f64, y0: f64, size: f64) {
    let _ = writeln!(
        svg,
        r##"<text x="{x0}" y="{}" fill="#e0e0e0">/rsx/arena (3D panel, from above)</text>"##,
        y0 - 12.0
    );
    let Some(floor) = s
        .entities
        .iter()
        .find(|e| e.id == "floor")
        .and_then(|e| e.cubes.first())
    else {
        return;
    };
    let fsize = floor.size.unwrap_or_default();
    let scale = size / fsize.x.max(fsize.y);
    let px = |x: f64| x0 + x * scale;
    let py = |y: f64| y0 + size - y * scale;
    let _ = writeln!(
        svg,
        r##"<rect x="{x0}" y="{y0}" width="{}" height="{}" fill="#8c8c85"/>"##,
        fsize.x * scale,
        fsize.y * scale
    );
    // A grid every 20 cm, as the panel's grid layer draws it.
    for k in 0..=10 {
        let d = f64::from(k) * 0.2 * scale;
        let _ = writeln!(
            svg,
            r##"<path d="M{} {y0}V{} M{x0} {}H{}" stroke="#9e9e97" stroke-width="1"/>"##,
            x0 + d,
            y0 + size,
            y0 + d,
            x0 + size
        );
    }
    let color = |c: Option<foxglove::messages::Color>| {
        let c = c.unwrap_or_default();
        format!(
            "rgb({},{},{})",
            (c.r * 255.0) as u8,
            (c.g * 255.0) as u8,
            (c.b * 255.0) as u8
        )
    };
    if let Some(marks) = s.entities.iter().find(|e| e.id == "landmarks") {
        for (c, t) in marks.cylinders.iter().zip(&marks.texts) {
            let p = c.pose.and_then(|p| p.position).unwrap_or_default();
            let r = c.size.unwrap_or_default().x / 2.0 * scale;
            let _ = writeln!(
                svg,
                r##"<circle cx="{}" cy="{}" r="{r}" fill="{}" stroke="#333" stroke-width="0.5"/><text x="{}" y="{}" fill="#ffffff" text-anchor="middle" font-size="12">{}</text>"##,
                px(p.x),
                py(p.y),
                color(c.color),
                px(p.x),
                py(p.y) - r - 4.0,
                t.text
            );
        }
    }
    if let Some(line) = s
        .entities
        .iter()
        .find(|e| e.id == "path")
        .and_then(|e| e.lines.first())
    {
        let pts: Vec<String> = line
            .points
            .iter()
            .map(|p| format!("{:.1},{:.1}", px(p.x), py(p.y)))
            .collect();
        let _ = writeln!(
            svg,
            r##"<polyline points="{}" fill="none" stroke="#ff9a1a" stroke-width="3"/>"##,
            pts.join(" ")
        );
    }
    if let Some(arrow) = s
        .entities
        .iter()
        .find(|e| e.id == "robot")
        .and_then(|e| e.arrows.first())
    {
        let pose = arrow.pose.unwrap_or_default();
        let p = pose.position.unwrap_or_default();
        let q = pose.orientation.unwrap_or_default();
        let yaw = 2.0 * q.z.atan2(q.w);
        let len = (arrow.shaft_length + arrow.head_length) * scale;
        let (dx, dy) = (yaw.cos() * len, -yaw.sin() * len);
        let (bx, by) = (px(p.x), py(p.y));
        let _ = writeln!(
            svg,
            r##"<line x1="{bx}" y1="{by}" x2="{}" y2="{}" stroke="#e6261a" stroke-width="7" stroke-linecap="round"/><circle cx="{bx}" cy="{by}" r="7" fill="#e6261a"/>"##,
            bx + dx,
            by + dy
        );
    }
}

fn plot(svg: &mut String, series: &BTreeMap<String, Vec<(f64, f64)>>, x0: f64, y0: f64, w: f64, h: f64) {
    let _ = writeln!(
        svg,
        r##"<text x="{x0}" y="{}" fill="#e0e0e0">/rsx/servo/N.pos (Plot panel), first {PLOT_SECONDS} s</text><rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="#1f1f2b" stroke="#444"/>"##,
        y0 - 12.0
    );
    let (lo, hi) = series
        .values()
        .flatten()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &(_, v)| (lo.min(v), hi.max(v)));
    let (lo, hi) = if lo < hi {
        (lo - 50.0, hi + 50.0)
    } else {
        (-100.0, 100.0)
    };
    let px = |t: f64| x0 + t / PLOT_SECONDS * w;
    let py = |v: f64| y0 + h - (v - lo) / (hi - lo) * h;
    for k in 0..=6 {
        let t = f64::from(k);
        let _ = writeln!(
            svg,
            r##"<path d="M{} {y0}V{}" stroke="#333"/><text x="{}" y="{}" fill="#aaa" text-anchor="middle">{t} s</text>"##,
            px(t),
            y0 + h,
            px(t),
            y0 + h + 16.0
        );
    }
    for v in [lo + 50.0, 0.0, hi - 50.0] {
        let _ = writeln!(
            svg,
            r##"<path d="M{x0} {}H{}" stroke="#333"/><text x="{}" y="{}" fill="#aaa" text-anchor="end">{v:.0}</text>"##,
            py(v),
            x0 + w,
            x0 - 4.0,
            py(v) + 4.0
        );
    }
    for (i, (name, pts)) in series.iter().enumerate() {
        let c = COLORS.get(i % COLORS.len()).unwrap_or(&"#fff");
        let d: Vec<String> = pts
            .iter()
            .map(|&(t, v)| format!("{:.1},{:.1}", px(t), py(v)))
            .collect();
        let _ = writeln!(
            svg,
            r##"<polyline points="{}" fill="none" stroke="{c}" stroke-width="2"/><rect x="{}" y="{}" width="12" height="3" fill="{c}"/><text x="{}" y="{}" fill="#ddd" font-size="12">{name}</text>"##,
            d.join(" "),
            x0 + 10.0 + i as f64 * 80.0,
            y0 + 12.0,
            x0 + 26.0 + i as f64 * 80.0,
            y0 + 17.0
        );
    }
}
