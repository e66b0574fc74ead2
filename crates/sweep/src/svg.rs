//! `--report FILE.svg`: the best KCs × task points as a heat map of collision-free counts.

use std::fmt::Write;

use crate::table::{KcRow, PointRow};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A colour from white-ish (few) to deep green (many); grey for an unreachable pair.
fn colour(count: u32, max: u32, reach_ok: bool) -> String {
    if !reach_ok {
        return "#d9d9d9".into();
    }
    if count == 0 {
        return "#f4cccc".into();
    }
    let t = f64::from(count) / f64::from(max.max(1));
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    format!(
        "#{:02x}{:02x}{:02x}",
        lerp(229.0, 0.0),
        lerp(245.0, 109.0),
        lerp(224.0, 44.0)
    )
}

/// The heat map: one row per KC of `top` (in the given order: rank order), one column per
/// task point; each cell shows the collision-free count (red: IK solutions exist but all
/// collide, or none; grey: beyond the reach bound). `points` are the rows of those KCs.
#[must_use]
pub fn heat_map_svg(top: &[KcRow], points: &[PointRow], task_points: u32) -> String {
    let cell = 34.0;
    let label_w = 430.0;
    let head = 70.0;
    let cols = task_points.max(1) as f64;
    let width = label_w + cell * cols + 30.0;
    let height = head + cell * top.len().max(1) as f64 + 60.0;
    let max = points.iter().map(|p| p.collision_free).max().unwrap_or(0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="10" y="22" font-size="15" font-weight="bold">Best {} KCs × {task_points} task points: collision-free IK solutions</text>"#,
        top.len()
    );
    let _ = writeln!(
        s,
        r##"<text x="10" y="42" fill="#555">rows in ranking order (rank · kc · DOF · modules); grey: beyond reach, red: no collision-free solution</text>"##
    );
    for c in 0..task_points {
        let x = label_w + cell * f64::from(c) + cell / 2.0;
        let _ = writeln!(
            s,
            r#"<text x="{x}" y="{}" text-anchor="middle">p{c}</text>"#,
            head - 6.0
        );
    }
    for (i, kc) in top.iter().enumerate() {
        let y = head + cell * i as f64;
        let mut label = format!(
            "#{} · a{:06} · {} DOF · {}",
            kc.rank, kc.kc, kc.dof, kc.modules
        );
        if label.chars().count() > 68 {
            label = label.chars().take(66).collect::<String>() + "…";
        }
        let _ = writeln!(
            s,
            r#"<text x="10" y="{}">{}</text>"#,
            y + cell / 2.0 + 4.0,
            escape(&label)
        );
        for p in points.iter().filter(|p| p.kc == kc.kc) {
            let x = label_w + cell * f64::from(p.point);
            let _ = writeln!(
                s,
                r#"<rect x="{x}" y="{y}" width="{cell}" height="{cell}" fill="{}" stroke="white"><title>a{:06} p{}: {} solutions, {} collision-free</title></rect>"#,
                colour(p.collision_free, max, p.reach_ok),
                kc.kc,
                p.point,
                p.solutions,
                p.collision_free
            );
            let fill = if max > 0 && p.collision_free * 2 > max {
                "white"
            } else {
                "black"
            };
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" text-anchor="middle" fill="{fill}">{}</text>"#,
                x + cell / 2.0,
                y + cell / 2.0 + 4.0,
                p.collision_free
            );
        }
    }
    let y = head + cell * top.len().max(1) as f64 + 30.0;
    let _ = writeln!(
        s,
        r##"<text x="10" y="{y}" fill="#555">colour scale: 0 … {max} collision-free solutions</text>"##
    );
    s.push_str("</svg>\n");
    s
}
