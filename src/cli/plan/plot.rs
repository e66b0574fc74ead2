//! `modik plan --plot`: joint torques and power over time for the optimal and the worst
//! path, as a hand-written SVG (PNG: rendered by resvg, as `modik solve --picture`).

use std::fmt::Write as _;

use modik_dynamics::SegmentSamples;

const PANEL_W: f64 = 520.0;
const PANEL_H: f64 = 250.0;
const MARGIN_L: f64 = 70.0;
const MARGIN_T: f64 = 70.0;
const GAP_X: f64 = 90.0;
const GAP_Y: f64 = 80.0;
/// Joint colours (Tableau 10), cycled for longer chains.
const COLOURS: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
    "#9c755f", "#bab0ac",
];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One path's samples on a common time axis: (t, value per joint).
fn series(
    segments: &[SegmentSamples],
    pick: fn(&SegmentSamples) -> &Vec<Vec<f64>>,
) -> Vec<(f64, Vec<f64>)> {
    let timed = segments
        .iter()
        .any(|s| s.time.last().is_some_and(|t| *t > 0.0));
    let mut out = Vec::new();
    let mut offset = 0.0;
    for seg in segments {
        for (k, (t, v)) in seg.time.iter().zip(pick(seg)).enumerate() {
            // segments that take no time are spread over sample numbers instead
            let x = if timed { offset + t } else { offset + k as f64 };
            out.push((x, v.clone()));
        }
        offset = out.last().map_or(0.0, |(x, _)| *x);
    }
    out
}

fn panel(
    svg: &mut String,
    x0: f64,
    y0: f64,
    title: &str,
    unit: &str,
    data: &[(f64, Vec<f64>)],
    timed: bool,
) {
    let (tmin, tmax) = data
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (t, _)| {
            (a.min(*t), b.max(*t))
        });
    let (vmin, vmax) = data
        .iter()
        .flat_map(|(_, v)| v.iter())
        .filter(|v| v.is_finite())
        .fold((0.0f64, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    let span_t = if tmax > tmin { tmax - tmin } else { 1.0 };
    let pad = 0.05 * (vmax - vmin).max(1e-9);
    let (vmin, vmax) = (vmin - pad, vmax + pad);
    let sx = |t: f64| x0 + (t - tmin) / span_t * PANEL_W;
    let sy = |v: f64| y0 + PANEL_H - (v - vmin) / (vmax - vmin) * PANEL_H;
    let _ = writeln!(
        svg,
        r##"<rect x="{x0:.1}" y="{y0:.1}" width="{PANEL_W}" height="{PANEL_H}" fill="#fafafa" stroke="#999"/>"##
    );
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" font-size="14">{}</text>"#,
        x0,
        y0 - 10.0,
        escape(title)
    );
    // zero line and y range
    if vmin < 0.0 && vmax > 0.0 {
        let _ = writeln!(
            svg,
            r##"<line x1="{x0:.1}" x2="{:.1}" y1="{y:.1}" y2="{y:.1}" stroke="#bbb" stroke-dasharray="4 3"/>"##,
            x0 + PANEL_W,
            y = sy(0.0)
        );
    }
    for v in [vmin + pad, vmax - pad] {
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{v:.1}</text>"#,
            x0 - 6.0,
            sy(v) + 4.0
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end" transform="rotate(-90 {:.1} {:.1})">{}</text>"#,
        x0 - 45.0,
        y0 + PANEL_H / 2.0,
        x0 - 45.0,
        y0 + PANEL_H / 2.0,
        escape(unit)
    );
    let axis = if timed { "t (s)" } else { "sample" };
    for (t, anchor) in [(tmin, "start"), (tmax, "end")] {
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="{anchor}">{t:.2}</text>"#,
            sx(t),
            y0 + PANEL_H + 15.0
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle">{axis}</text>"#,
        x0 + PANEL_W / 2.0,
        y0 + PANEL_H + 15.0
    );
    let joints = data.first().map_or(0, |(_, v)| v.len());
    for j in 0..joints {
        let points: Vec<String> = data
            .iter()
            .filter(|(_, v)| v[j].is_finite())
            .map(|(t, v)| format!("{:.2},{:.2}", sx(*t), sy(v[j])))
            .collect();
        let _ = writeln!(
            svg,
            r#"<polyline fill="none" stroke="{}" stroke-width="1.6" points="{}"/>"#,
            COLOURS[j % COLOURS.len()],
            points.join(" ")
        );
    }
}

/// The plot: one column per path (label, segments), torque above, power below.
pub(super) fn draw(
    title: &str,
    joints: &[&str],
    paths: &[(String, &Vec<SegmentSamples>)],
) -> String {
    let width = MARGIN_L + paths.len() as f64 * (PANEL_W + GAP_X);
    let height = MARGIN_T + 2.0 * (PANEL_H + GAP_Y) + 30.0;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        svg,
        r#"<rect width="100%" height="100%" fill="white"/><text x="{MARGIN_L}" y="26" font-size="17">{}</text>"#,
        escape(title)
    );
    // legend
    let mut x = MARGIN_L;
    for (j, name) in joints.iter().enumerate() {
        let _ = writeln!(
            svg,
            r#"<rect x="{x:.1}" y="38" width="14" height="4" fill="{}"/><text x="{:.1}" y="44" font-size="12">{}</text>"#,
            COLOURS[j % COLOURS.len()],
            x + 18.0,
            escape(name)
        );
        x += 30.0 + 7.5 * name.chars().count() as f64;
    }
    for (c, (label, segments)) in paths.iter().enumerate() {
        let x0 = MARGIN_L + c as f64 * (PANEL_W + GAP_X);
        let timed = segments
            .iter()
            .any(|s| s.time.last().is_some_and(|t| *t > 0.0));
        let tau = series(segments, |s| &s.tau);
        let power = series(segments, |s| &s.power);
        panel(
            &mut svg,
            x0,
            MARGIN_T + 20.0,
            &format!("{label}: joint torque"),
            "τ (N·m)",
            &tau,
            timed,
        );
        panel(
            &mut svg,
            x0,
            MARGIN_T + 20.0 + PANEL_H + GAP_Y,
            &format!("{label}: joint power τ·q̇"),
            "P (W)",
            &power,
            timed,
        );
    }
    svg.push_str("</svg>\n");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_has_one_line_per_joint_and_panel() {
        let seg = SegmentSamples {
            time: vec![0.0, 0.5, 1.0],
            tau: vec![vec![1.0, -2.0], vec![3.0, 0.5], vec![1.0, -2.0]],
            power: vec![vec![0.0, 0.0], vec![2.0, -1.0], vec![0.0, 0.0]],
        };
        let segs = vec![seg.clone(), seg];
        let svg = draw(
            "t <x>",
            &["a", "b"],
            &[("best".into(), &segs), ("worst".into(), &segs)],
        );
        assert_eq!(svg.matches("<polyline").count(), 2 * 2 * 2);
        assert!(svg.contains("t &lt;x&gt;") && svg.ends_with("</svg>\n"));
        // the second segment continues the time axis
        assert_eq!(series(&segs, |s| &s.tau).last().unwrap().0, 2.0);
    }
}
