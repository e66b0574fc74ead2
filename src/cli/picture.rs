//! `modik solve --picture`: one panel per solution, like the reference paper's Fig. 5/6.
//!
//! Each panel draws the arm in one fixed oblique 3-D view (the same scale in every panel,
//! so the configurations compare at a glance): the URDF collision geometry of every link
//! as filled outlines (the exact silhouettes of boxes, cylinders, spheres and capsules
//! under orthographic projection, meshes as the outline of their convex hull, back to
//! front), the kinematic skeleton through the link
//! frames on top, each joint with a short stroke along its axis, the target frame as an
//! x/y/z triad (red/green/blue), the tip as a dot, and the floor (base z = 0) with the
//! skeleton's shadow for depth. The SVG is written by hand; PNG is that SVG rendered with
//! resvg.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use modik_collision::{ObstacleShape, Obstacles, mesh_hull_vertices};
use modik_kinematics::nalgebra::{Isometry3, Point3, Vector3};
use modik_kinematics::urdf_rs::Geometry;
use modik_kinematics::{Chain, isometry_from_urdf_pose};

use super::common::LoadedRobot;
use super::targets::Target;

/// Panels drawn at most; more solutions than this are listed in the table only.
pub(crate) const MAX_PANELS: usize = 16;

const PANEL_W: f64 = 330.0;
const PANEL_DRAW_H: f64 = 300.0;
const GAP: f64 = 12.0;
const COLUMNS: usize = 4;
const FONT: &str = "DejaVu Sans, Verdana, Arial, sans-serif";
/// View direction: azimuth and elevation of the eye (rad). The x axis comes toward the
/// viewer and to the left, y goes right, z up: the usual right-handed robot view.
const AZIMUTH: f64 = 0.61;
const ELEVATION: f64 = 0.42;
const CIRCLE_POINTS: usize = 32;

/// SVG or PNG, from the file name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PictureFormat {
    /// Hand-written SVG.
    Svg,
    /// The SVG rendered by resvg.
    Png,
}

impl PictureFormat {
    /// From the extension of `path` (`.svg` or `.png`, any case); `flag` names the option
    /// in the error.
    pub(crate) fn from_path(path: &Path, flag: &str) -> Result<PictureFormat> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("svg") => Ok(PictureFormat::Svg),
            Some("png") => Ok(PictureFormat::Png),
            _ => bail!(
                "{flag} {}: the file name must end in .svg or .png",
                path.display()
            ),
        }
    }

    /// The bytes of the file: `svg` itself, or rendered to PNG.
    pub(crate) fn encode(self, svg: String) -> Result<Vec<u8>> {
        match self {
            PictureFormat::Svg => Ok(svg.into_bytes()),
            PictureFormat::Png => svg_to_png(&svg),
        }
    }
}

/// One panel: a joint vector and its captions.
#[derive(Debug, Clone)]
pub(crate) struct Panel {
    /// First caption line, e.g. "solution 3 of 8".
    pub(crate) title: String,
    /// Joint values as people read them ("12.3°"), in chain order.
    pub(crate) values: Vec<String>,
    /// Last caption line (errors, collision state).
    pub(crate) detail: String,
    /// The joint vector (rad or m).
    pub(crate) q: Vec<f64>,
    /// Links or obstacles in collision, drawn in red (empty: none, or not checked).
    pub(crate) colliding: Vec<String>,
}

/// The fixed view: orthographic, eye at (azimuth, elevation).
#[derive(Debug, Clone, Copy)]
struct View {
    right: Vector3<f64>,
    up: Vector3<f64>,
    toward_eye: Vector3<f64>,
}

impl View {
    fn oblique() -> View {
        let (sa, ca) = AZIMUTH.sin_cos();
        let (se, ce) = ELEVATION.sin_cos();
        View {
            right: Vector3::new(-sa, ca, 0.0),
            up: Vector3::new(-se * ca, -se * sa, ce),
            toward_eye: Vector3::new(ce * ca, ce * sa, se),
        }
    }

    /// Screen coordinates in metres (x right, y up).
    fn project(&self, p: &Point3<f64>) -> [f64; 2] {
        [p.coords.dot(&self.right), p.coords.dot(&self.up)]
    }

    fn depth(&self, p: &Point3<f64>) -> f64 {
        p.coords.dot(&self.toward_eye)
    }
}

/// One collision shape of a link, in the link frame.
#[derive(Debug, Clone)]
enum Shape {
    /// Points whose projected convex hull is the silhouette (boxes, cylinders).
    Hull(Vec<Point3<f64>>),
    /// Spheres (centre, radius): a capsule is two, a sphere one.
    Discs(Vec<(Point3<f64>, f64)>),
}

fn circle(radius: f64, z: f64) -> impl Iterator<Item = Point3<f64>> {
    (0..CIRCLE_POINTS).map(move |k| {
        let a = std::f64::consts::TAU * k as f64 / CIRCLE_POINTS as f64;
        Point3::new(radius * a.cos(), radius * a.sin(), z)
    })
}

impl Shape {
    fn cuboid(size: [f64; 3]) -> Shape {
        let h = size.map(|s| s / 2.0);
        Shape::Hull(
            (0..8)
                .map(|k| {
                    let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                    Point3::new(s(1) * h[0], s(2) * h[1], s(4) * h[2])
                })
                .collect(),
        )
    }

    fn cylinder(radius: f64, length: f64) -> Shape {
        Shape::Hull(
            circle(radius, -length / 2.0)
                .chain(circle(radius, length / 2.0))
                .collect(),
        )
    }

    fn sphere(radius: f64) -> Shape {
        Shape::Discs(vec![(Point3::origin(), radius)])
    }
}

/// Obstacles as shapes in the base frame.
fn obstacle_shapes(obstacles: &Obstacles) -> Vec<(String, Isometry3<f64>, Shape)> {
    obstacles
        .obstacles
        .iter()
        .map(|o| {
            let shape = match o.shape {
                ObstacleShape::Box { size } => Shape::cuboid(size),
                ObstacleShape::Sphere { radius } => Shape::sphere(radius),
                ObstacleShape::Cylinder { radius, length } => Shape::cylinder(radius, length),
            };
            (o.name.clone(), o.pose(), shape)
        })
        .collect()
}

/// The collision shapes of every link of the chain, in chain order, each in its link frame:
/// primitives as their exact silhouette points, meshes as the vertices of their convex hull
/// (the shape `--mesh convex-hull` checks). Built once per picture, before any solving, so a
/// mesh that cannot be found stops the run with the paths tried.
#[derive(Debug, Clone)]
pub(crate) struct LinkShapes(Vec<Vec<(Isometry3<f64>, Shape)>>);

impl LinkShapes {
    /// Reads the shapes of `robot`; `package://` meshes are looked up under
    /// `package_paths`, then beside the URDF, as `modik collide` finds them.
    pub(crate) fn load(robot: &LoadedRobot, package_paths: &[PathBuf]) -> Result<LinkShapes> {
        let urdf_dir = robot.folder();
        let links = robot.chain.links().iter().map(|frame| {
            let Some(link) = robot.urdf.links.iter().find(|l| l.name == frame.name) else {
                return Ok(Vec::new());
            };
            link.collision
                .iter()
                .map(|c| {
                    let origin = isometry_from_urdf_pose(&c.origin);
                    let shape = match &c.geometry {
                        Geometry::Box { size } => Shape::cuboid([size[0], size[1], size[2]]),
                        Geometry::Cylinder { radius, length } => Shape::cylinder(*radius, *length),
                        Geometry::Capsule { radius, length } => Shape::Discs(vec![
                            (Point3::new(0.0, 0.0, -length / 2.0), *radius),
                            (Point3::new(0.0, 0.0, length / 2.0), *radius),
                        ]),
                        Geometry::Sphere { radius } => Shape::sphere(*radius),
                        Geometry::Mesh { filename, scale } => {
                            let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
                            let points = mesh_hull_vertices(
                                &link.name,
                                filename,
                                scale,
                                &urdf_dir,
                                package_paths,
                            )
                            .with_context(|| format!("--picture: {}", robot.path.display()))?;
                            Shape::Hull(points.iter().map(|p| Point3::from(*p)).collect())
                        }
                    };
                    Ok((origin, shape))
                })
                .collect::<Result<Vec<_>>>()
        });
        Ok(LinkShapes(links.collect::<Result<Vec<_>>>()?))
    }
}

/// 2-D convex hull (Andrew's monotone chain), counter-clockwise.
fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// A filled silhouette.
#[derive(Debug)]
struct Outline {
    points: Vec<[f64; 2]>,
    /// Link or obstacle name.
    name: String,
    /// An obstacle rather than a link.
    obstacle: bool,
}

/// What one panel shows, in view coordinates (metres).
#[derive(Debug)]
struct Scene {
    /// Link and obstacle outlines, back to front.
    outlines: Vec<Outline>,
    /// Skeleton through the path links' frames, base to tip.
    skeleton: Vec<[f64; 2]>,
    /// The skeleton dropped onto the floor.
    shadow: Vec<[f64; 2]>,
    /// Joint positions with the two ends of the axis stroke.
    joints: Vec<([f64; 2], [f64; 2], [f64; 2])>,
    /// Tip position.
    tip: [f64; 2],
}

/// The silhouette of `shape` placed at `t`, with the depth of its centre.
fn silhouette(view: &View, t: &Isometry3<f64>, shape: &Shape) -> (f64, Vec<[f64; 2]>) {
    let pts: Vec<[f64; 2]> = match shape {
        Shape::Hull(p) => p.iter().map(|p| view.project(&(t * p))).collect(),
        // an orthographic sphere is a disc of its own radius
        Shape::Discs(discs) => discs
            .iter()
            .flat_map(|(c, r)| {
                let c = view.project(&(t * c));
                circle(*r, 0.0).map(move |p| [c[0] + p.x, c[1] + p.y])
            })
            .collect(),
    };
    (view.depth(&(t * Point3::origin())), convex_hull(pts))
}

fn scene(
    chain: &Chain,
    shapes: &[Vec<(Isometry3<f64>, Shape)>],
    obstacles: &[(String, Isometry3<f64>, Shape)],
    view: &View,
    q: &[f64],
    axis_len: f64,
) -> Result<Scene> {
    let mut poses = vec![Isometry3::identity(); chain.links().len()];
    chain
        .link_poses(q, &mut poses)
        .context("drawing a solution")?;
    let mut outlines: Vec<(f64, Outline)> = Vec::new();
    let mut outline = |pose: &Isometry3<f64>, shape, name: &str, obstacle: bool| {
        let (depth, points) = silhouette(view, pose, shape);
        let name = name.to_string();
        outlines.push((
            depth,
            Outline {
                points,
                name,
                obstacle,
            },
        ));
    };
    for ((pose, link_shapes), frame) in poses.iter().zip(shapes).zip(chain.links()) {
        for (origin, shape) in link_shapes {
            outline(&(pose * origin), shape, &frame.name, false);
        }
    }
    for (name, pose, shape) in obstacles {
        outline(pose, shape, name, true);
    }
    outlines.sort_by(|a, b| a.0.total_cmp(&b.0));
    // the path is the base link, then each path link in order, up to the tip link
    let tip_index = chain
        .links()
        .iter()
        .position(|l| l.name == chain.tip_link())
        .unwrap_or(chain.links().len() - 1);
    let path: Vec<Point3<f64>> = poses[..=tip_index]
        .iter()
        .map(|p| p * Point3::origin())
        .collect();
    let joints = chain
        .joints()
        .iter()
        .filter_map(|j| {
            let k = chain.links().iter().position(|l| l.name == j.child_link)?;
            let p = poses[k] * Point3::origin();
            let a = poses[k].rotation * j.axis.into_inner() * (axis_len / 2.0);
            Some((
                view.project(&p),
                view.project(&(p - a)),
                view.project(&(p + a)),
            ))
        })
        .collect();
    let tip = poses[tip_index] * Point3::origin();
    Ok(Scene {
        outlines: outlines.into_iter().map(|(_, o)| o).collect(),
        skeleton: path.iter().map(|p| view.project(p)).collect(),
        shadow: path
            .iter()
            .map(|p| view.project(&Point3::new(p.x, p.y, 0.0)))
            .collect(),
        joints,
        tip: view.project(&tip),
    })
}

/// Axis-aligned bounds of 2-D points.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    min: [f64; 2],
    max: [f64; 2],
}

impl Bounds {
    fn empty() -> Bounds {
        Bounds {
            min: [f64::INFINITY; 2],
            max: [f64::NEG_INFINITY; 2],
        }
    }

    fn add(&mut self, p: [f64; 2]) {
        self.min = [self.min[0].min(p[0]), self.min[1].min(p[1])];
        self.max = [self.max[0].max(p[0]), self.max[1].max(p[1])];
    }

    fn size(&self) -> [f64; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn polyline(points: &[[f64; 2]], map: &impl Fn([f64; 2]) -> [f64; 2]) -> String {
    points
        .iter()
        .map(|&p| {
            let p = map(p);
            format!("{:.1},{:.1}", p[0], p[1])
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A 3-D line segment.
type Segment = (Point3<f64>, Point3<f64>);

/// The floor grid (base z = 0) covering the arm's footprint, step 0.1 m (0.5 m for big
/// scenes), as 3-D segments.
fn floor_grid(footprint: &[Point3<f64>]) -> (f64, Vec<Segment>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in footprint {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let step = if span > 3.0 { 0.5 } else { 0.1 };
    let lo = lo.map(|v| (v / step).floor() * step - step);
    let hi = hi.map(|v| (v / step).ceil() * step + step);
    let mut lines = Vec::new();
    let count = |a: f64, b: f64| ((b - a) / step).round() as usize;
    for i in 0..=count(lo[0], hi[0]) {
        let x = lo[0] + i as f64 * step;
        lines.push((Point3::new(x, lo[1], 0.0), Point3::new(x, hi[1], 0.0)));
    }
    for i in 0..=count(lo[1], hi[1]) {
        let y = lo[1] + i as f64 * step;
        lines.push((Point3::new(lo[0], y, 0.0), Point3::new(hi[0], y, 0.0)));
    }
    (step, lines)
}

/// Characters of 10.5 px text that fit across a panel (about 5.9 px each, with margins).
const DETAIL_CHARS: usize = 50;

/// The detail text of a panel in lines that fit its width: split at ` · `, then at spaces.
fn detail_lines(detail: &str) -> Vec<String> {
    let mut lines = Vec::new();
    for part in detail.split(" · ") {
        let mut line = String::new();
        for word in part.split(' ') {
            if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > DETAIL_CHARS {
                lines.push(std::mem::take(&mut line));
                line.push_str("  ");
            }
            if !line.trim().is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        lines.push(line);
    }
    lines
}

/// Draws the panels as one SVG document. `header` lines go on top.
pub(crate) fn draw_svg(
    robot: &LoadedRobot,
    target: &Target,
    header: &[String],
    panels: &[Panel],
    shapes: &LinkShapes,
    obstacles: &Obstacles,
) -> Result<String> {
    let chain = &robot.chain;
    let view = View::oblique();
    let obstacle_shapes = obstacle_shapes(obstacles);
    let reach = chain.lambda_kc().max(0.1);
    let axis_len = 0.08 * reach;
    let scenes = panels
        .iter()
        .map(|p| scene(chain, &shapes.0, &obstacle_shapes, &view, &p.q, axis_len))
        .collect::<Result<Vec<_>>>()?;

    // 3-D points of everything drawn, for the floor footprint
    let target_pos = Point3::from(target.position());
    let mut footprint = vec![Point3::origin(), target_pos];
    for p in panels {
        let mut poses = vec![Isometry3::identity(); chain.links().len()];
        chain.link_poses(&p.q, &mut poses)?;
        footprint.extend(poses.iter().map(|t| t * Point3::origin()));
    }
    let (grid_step, grid) = floor_grid(&footprint);
    let triad_len = 0.1 * reach;
    let triad: Vec<(Point3<f64>, &str, &str)> = match target {
        Target::Pose(t) => [("#d62728", "x"), ("#2ca02c", "y"), ("#1f77b4", "z")]
            .iter()
            .enumerate()
            .map(|(k, &(colour, label))| {
                let mut axis = Vector3::zeros();
                axis[k] = triad_len;
                (t * Point3::from(axis), colour, label)
            })
            .collect(),
        Target::Position(_) => Vec::new(),
        Target::Axis { position, axis, .. } => {
            let tip = Point3::from(position + axis.normalize() * (1.5 * triad_len));
            vec![(tip, "#1f77b4", "axis")]
        }
    };

    let mut b = Bounds::empty();
    for s in &scenes {
        s.outlines
            .iter()
            .flat_map(|o| &o.points)
            .for_each(|&p| b.add(p));
        s.skeleton.iter().for_each(|&p| b.add(p));
    }
    for (a, c) in &grid {
        b.add(view.project(a));
        b.add(view.project(c));
    }
    b.add(view.project(&target_pos));
    for (p, _, _) in &triad {
        b.add(view.project(p));
    }
    let size = b.size();
    let margin = 14.0;
    let scale = ((PANEL_W - 2.0 * margin) / size[0].max(1e-6))
        .min((PANEL_DRAW_H - 2.0 * margin) / size[1].max(1e-6));
    let centre = [(b.min[0] + b.max[0]) / 2.0, (b.min[1] + b.max[1]) / 2.0];

    let value_lines = |p: &Panel| -> Vec<String> {
        let per_line = if p.values.len() <= 6 { 6 } else { 4 };
        p.values
            .chunks(per_line)
            .enumerate()
            .map(|(k, c)| format!("{}{}", if k == 0 { "q = " } else { "      " }, c.join(", ")))
            .collect()
    };
    let caption_lines = panels
        .iter()
        .map(|p| value_lines(p).len())
        .max()
        .unwrap_or(1);
    // the detail (errors, the colliding pair) wraps inside the panel instead of running
    // past its right edge
    let detail_count = panels
        .iter()
        .map(|p| detail_lines(&p.detail).len())
        .max()
        .unwrap_or(1);
    let caption_h = 24.0 + 15.0 * caption_lines as f64 + 13.0 * detail_count as f64 + 3.0;
    let panel_h = caption_h + PANEL_DRAW_H;
    let n = panels.len().max(1);
    let cols = n.min(COLUMNS);
    let rows = n.div_ceil(cols);
    let header_h = 20.0 + 17.0 * header.len() as f64 + 16.0;
    let width = (cols as f64 * (PANEL_W + GAP) + GAP).max(760.0);
    let height = header_h + rows as f64 * (panel_h + GAP) + GAP;
    let left = (width - (cols as f64 * (PANEL_W + GAP) - GAP)) / 2.0;

    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="{FONT}">"#
    );
    let _ = writeln!(
        svg,
        r##"<rect width="100%" height="100%" fill="#ffffff"/>"##
    );
    for (k, line) in header.iter().enumerate() {
        let (size, weight) = if k == 0 { (15, "bold") } else { (13, "normal") };
        let _ = writeln!(
            svg,
            r##"<text x="{GAP}" y="{:.1}" font-size="{size}" font-weight="{weight}" fill="#222">{}</text>"##,
            24.0 + 17.0 * k as f64,
            escape(line)
        );
    }
    let _ = writeln!(
        svg,
        r##"<text x="{GAP}" y="{:.1}" font-size="11" fill="#666">target frame: x red, y green, z blue · tip: black dot · grey: floor (base z = 0, grid {} m) and the arm's shadow · blue: collision geometry{}</text>"##,
        header_h - 8.0,
        grid_step,
        if obstacles.is_empty() {
            ""
        } else {
            " · brown: obstacles · red: bodies in collision"
        }
    );
    if panels.is_empty() {
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" font-size="14" fill="#a00">nothing to draw</text>"##,
            left + 10.0,
            header_h + 30.0
        );
    }
    for (i, (panel, sc)) in panels.iter().zip(&scenes).enumerate() {
        let x0 = left + (i % cols) as f64 * (PANEL_W + GAP);
        let y0 = header_h + (i / cols) as f64 * (panel_h + GAP);
        let oy = y0 + caption_h + PANEL_DRAW_H / 2.0;
        let ox = x0 + PANEL_W / 2.0;
        let map = |p: [f64; 2]| {
            [
                ox + scale * (p[0] - centre[0]),
                oy - scale * (p[1] - centre[1]),
            ]
        };
        let _ = writeln!(
            svg,
            r##"<g><rect x="{x0:.1}" y="{y0:.1}" width="{PANEL_W}" height="{panel_h:.1}" rx="6" fill="#fbfbfd" stroke="{}" stroke-width="{}"/>"##,
            if panel.colliding.is_empty() {
                "#c8c8d0"
            } else {
                "#c0392b"
            },
            if panel.colliding.is_empty() { 1 } else { 2 }
        );
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" font-size="13" font-weight="bold" fill="#222">{}</text>"##,
            x0 + 10.0,
            y0 + 20.0,
            escape(&panel.title)
        );
        for (k, line) in value_lines(panel).iter().enumerate() {
            let _ = writeln!(
                svg,
                r##"<text x="{:.1}" y="{:.1}" font-size="11.5" fill="#222">{}</text>"##,
                x0 + 10.0,
                y0 + 38.0 + 15.0 * k as f64,
                escape(line)
            );
        }
        let lines = detail_lines(&panel.detail);
        for (k, line) in lines.iter().enumerate() {
            let _ = writeln!(
                svg,
                r##"<text x="{:.1}" y="{:.1}" font-size="10.5" fill="#666">{}</text>"##,
                x0 + 10.0,
                y0 + caption_h - 6.0 - 13.0 * (lines.len() - 1 - k) as f64,
                escape(line)
            );
        }
        for (a, c) in &grid {
            let (a, c) = (map(view.project(a)), map(view.project(c)));
            let _ = writeln!(
                svg,
                r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#e4e4e8" stroke-width="1"/>"##,
                a[0], a[1], c[0], c[1]
            );
        }
        let _ = writeln!(
            svg,
            r##"<polyline points="{}" fill="none" stroke="#cfcfd6" stroke-width="4" stroke-linecap="round" stroke-linejoin="round"/>"##,
            polyline(&sc.shadow, &map)
        );
        // base frame axes at the origin, short and thin
        for (k, colour) in ["#d62728", "#2ca02c", "#1f77b4"].iter().enumerate() {
            let mut axis = Vector3::zeros();
            axis[k] = 0.5 * triad_len;
            let (a, c) = (
                map(view.project(&Point3::origin())),
                map(view.project(&Point3::from(axis))),
            );
            let _ = writeln!(
                svg,
                r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="1.5" opacity="0.6"/>"##,
                a[0], a[1], c[0], c[1]
            );
        }
        for outline in &sc.outlines {
            let (fill, stroke) = if panel.colliding.contains(&outline.name) {
                ("#f1948a", "#b03a2e")
            } else if outline.obstacle {
                ("#c9b79c", "#7a6446")
            } else {
                ("#a9c1dc", "#3d5f86")
            };
            let _ = writeln!(
                svg,
                r##"<polygon points="{}" fill="{fill}" fill-opacity="0.55" stroke="{stroke}" stroke-width="1"/>"##,
                polyline(&outline.points, &map)
            );
        }
        let _ = writeln!(
            svg,
            r##"<polyline points="{}" fill="none" stroke="#1d2733" stroke-width="3" stroke-linecap="round" stroke-linejoin="round"/>"##,
            polyline(&sc.skeleton, &map)
        );
        for (p, a, c) in &sc.joints {
            let (p, a, c) = (map(*p), map(*a), map(*c));
            let _ = writeln!(
                svg,
                r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#e08a00" stroke-width="3" stroke-linecap="round"/><circle cx="{:.1}" cy="{:.1}" r="3.5" fill="#ffffff" stroke="#1d2733" stroke-width="1.5"/>"##,
                a[0], a[1], c[0], c[1], p[0], p[1]
            );
        }
        let t = map(view.project(&target_pos));
        let _ = writeln!(
            svg,
            r##"<circle cx="{:.1}" cy="{:.1}" r="9" fill="none" stroke="#d62728" stroke-width="1.5" stroke-dasharray="3,2"/>"##,
            t[0], t[1]
        );
        for (end, colour, label) in &triad {
            let e = map(view.project(end));
            let _ = writeln!(
                svg,
                r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="2.5" stroke-linecap="round"/><text x="{:.1}" y="{:.1}" font-size="11" font-weight="bold" fill="{colour}">{label}</text>"##,
                t[0],
                t[1],
                e[0],
                e[1],
                e[0] + 3.0,
                e[1] - 3.0
            );
        }
        let tip = map(sc.tip);
        let _ = writeln!(
            svg,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#000000"/></g>"##,
            tip[0], tip[1]
        );
    }
    svg.push_str("</svg>\n");
    Ok(svg)
}

/// Renders an SVG to PNG with resvg, with the system fonts for the text.
pub(crate) fn svg_to_png(svg: &str) -> Result<Vec<u8>> {
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    if opt.fontdb.is_empty() {
        stderr_line!("warning: no system fonts found: the PNG has no text (the SVG does)");
    }
    let tree = usvg::Tree::from_str(svg, &opt).context("rendering the picture")?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .context("picture too large to render")?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
        .encode_png()
        .map_err(|e| anyhow::anyhow!("encoding the PNG: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colliding_pair_label_wraps_inside_the_panel() {
        // regression: the label ran past the panel's right edge
        let detail = "E_P 1.2e-16 m, E_O 3.4e-16 rad · collision: panda_link5_collision_sphere x \
                      panda_hand_tcp_collision_box_with_a_long_name";
        let lines = detail_lines(detail);
        assert!(lines.len() >= 3, "{lines:?}");
        for l in &lines {
            let longest_word = l.split(' ').map(str::len).max().unwrap_or(0);
            assert!(
                l.chars().count() <= DETAIL_CHARS.max(longest_word + 2),
                "{l}"
            );
        }
        assert_eq!(
            lines.join(" ").split_whitespace().count(),
            detail.split_whitespace().count() - 1
        );
    }

    #[test]
    fn hull_of_a_square_with_inner_points() {
        let h = convex_hull(vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [0.5, 0.5],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.2, 0.7],
        ]);
        assert_eq!(h, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    }

    #[test]
    fn view_is_right_handed_and_orthonormal() {
        let v = View::oblique();
        assert!((v.right.cross(&v.up) - v.toward_eye).norm() < 1e-12);
        assert!(v.right.dot(&v.up).abs() < 1e-12);
        // z points up on screen, y to the right, x toward the viewer
        assert!(v.up.z > 0.9 && v.right.y > 0.5 && v.toward_eye.x > 0.5);
    }

    #[test]
    fn picture_format_from_extension() {
        assert_eq!(
            PictureFormat::from_path(Path::new("a/b.SVG"), "--picture").unwrap(),
            PictureFormat::Svg
        );
        assert_eq!(
            PictureFormat::from_path(Path::new("b.png"), "--picture").unwrap(),
            PictureFormat::Png
        );
        assert!(PictureFormat::from_path(Path::new("b.jpg"), "--picture").is_err());
    }
}
