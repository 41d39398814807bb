//! A small SVG writer for top views of a scenario (x right, y up, metres), in the spirit of
//! the thesis's figures: robot bases as dots with their ids, workspaces as circles, SSG edges as
//! lines between bases, obstacles as their footprints, objects' starts (filled) and goals
//! (hollow), and polylines (a route, a tool's path) in an arm's colour.
//!
//! Everything is added in world coordinates; [`TopView::to_svg`] fits the `viewBox` around all
//! of it with a margin and flips y, so that up in the world is up on the page. Elements carry a
//! `class` (`workspace`, `base`, `edge`, `obstacle`, `start`, `goal`, `meet`, `label`, or the
//! class given to a polyline) so that they can be styled or counted. Drawing order, bottom to
//! top: obstacles, workspaces, edges, polylines, points, bases, labels.
//!
//! ```
//! use relay::svg::{Marker, TopView};
//! let mut v = TopView::new();
//! v.add_workspace([0.0, 0.0], 0.3, TopView::colour(0));
//! v.add_base([0.0, 0.0], "r1", TopView::colour(0));
//! v.add_point([0.2, 0.0], Marker::Filled, TopView::colour(0), Some("cup"));
//! let svg = v.to_svg();
//! assert!(svg.starts_with("<svg") && svg.contains("class=\"workspace\""));
//! ```
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use motion::scene::Geometry;
use nalgebra::{Isometry3, Point3, Vector3};

/// A point in the world's xy plane (metres).
pub type Xy = [f64; 2];

/// The per-arm palette (Okabe–Ito's colour-blind-safe colours, then Tableau's), used in turn.
const PALETTE: [&str; 12] = [
    "#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#f0e442", "#000000",
    "#8c564b", "#7f7f7f", "#bcbd22", "#17becf",
];

/// Colour of obstacles (fill and outline).
const OBSTACLE_FILL: &str = "#b0b0b0";
const OBSTACLE_STROKE: &str = "#606060";
const EDGE_COLOUR: &str = "#444444";

/// How a point is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A filled disc (an object's start).
    Filled,
    /// A ring (an object's goal).
    Hollow,
    /// A diamond (a meet point).
    Diamond,
}

/// The top-view footprint of a solid: its outline projected onto the xy plane.
#[derive(Debug, Clone, PartialEq)]
pub enum Footprint {
    /// A disc.
    Circle {
        /// Centre.
        centre: Xy,
        /// Radius (metres).
        radius: f64,
    },
    /// A convex polygon, counter-clockwise.
    Polygon(Vec<Xy>),
}

impl Footprint {
    /// The footprint of `geometry` standing at `pose`: a box is the convex hull of its
    /// projected corners (a rotated rectangle when it turns about z only); a sphere, and a
    /// cylinder or capsule whose axis is vertical, is a circle (a tilted one is the hull of
    /// its projected ends); a convex mesh is the hull of its projected points; a triangle mesh
    /// is its bounding circle about the pose's origin (as [`crate::graph::bounding_sphere`]).
    pub fn of(geometry: &Geometry, pose: &Isometry3<f64>) -> Footprint {
        let centre = xy(&Point3::from(pose.translation.vector));
        let axis = pose.rotation * Vector3::z();
        let upright = axis.z.abs() > 1.0 - 1e-9;
        // Points of a circle of `r` about the local point `c`, perpendicular to local z.
        let ring = |c: Vector3<f64>, r: f64| {
            (0..48).map(move |i| {
                let a = f64::from(i) * std::f64::consts::TAU / 48.0;
                Point3::from(c + Vector3::new(r * a.cos(), r * a.sin(), 0.0))
            })
        };
        match geometry {
            Geometry::Box { size } => {
                let h = size / 2.0;
                let corners = (0..8).map(|i| {
                    let s = |bit: i32, v: f64| if i & bit == 0 { -v } else { v };
                    Point3::new(s(1, h.x), s(2, h.y), s(4, h.z))
                });
                Footprint::hull_of(pose, corners)
            }
            Geometry::Sphere { radius } => Footprint::Circle {
                centre,
                radius: *radius,
            },
            Geometry::Cylinder { radius, .. } if upright => Footprint::Circle {
                centre,
                radius: *radius,
            },
            Geometry::Capsule { radius, .. } if upright => Footprint::Circle {
                centre,
                radius: *radius,
            },
            Geometry::Cylinder { radius, length } => {
                let half = Vector3::new(0.0, 0.0, length / 2.0);
                let pts: Vec<Point3<f64>> =
                    ring(half, *radius).chain(ring(-half, *radius)).collect();
                Footprint::hull_of(pose, pts)
            }
            Geometry::Capsule { radius, length } => {
                // A capsule's shadow: the hull of its two end spheres' shadows, each a circle
                // of its radius about the projected end centre.
                let half = pose.rotation * Vector3::new(0.0, 0.0, length / 2.0);
                let c = pose.translation.vector;
                let pts: Vec<Xy> = [c + half, c - half]
                    .iter()
                    .flat_map(|e| {
                        (0..48).map(move |i| {
                            let a = f64::from(i) * std::f64::consts::TAU / 48.0;
                            [e.x + radius * a.cos(), e.y + radius * a.sin()]
                        })
                    })
                    .collect();
                Footprint::Polygon(convex_hull(pts))
            }
            Geometry::ConvexMesh { points } => Footprint::hull_of(pose, points.iter().copied()),
            Geometry::TriangleMesh { vertices, .. } => Footprint::Circle {
                centre,
                radius: vertices.iter().map(|p| p.coords.norm()).fold(0.0, f64::max),
            },
        }
    }

    fn hull_of(pose: &Isometry3<f64>, local: impl IntoIterator<Item = Point3<f64>>) -> Footprint {
        Footprint::Polygon(convex_hull(
            local.into_iter().map(|p| xy(&(pose * p))).collect(),
        ))
    }

    fn points(&self) -> Vec<Xy> {
        match self {
            Footprint::Circle { centre, radius } => vec![
                [centre[0] - radius, centre[1] - radius],
                [centre[0] + radius, centre[1] + radius],
            ],
            Footprint::Polygon(p) => p.clone(),
        }
    }
}

fn xy(p: &Point3<f64>) -> Xy {
    [p.x, p.y]
}

/// The convex hull of `pts`, counter-clockwise (Andrew's monotone chain); collinear points
/// are dropped.
fn convex_hull(mut pts: Vec<Xy>) -> Vec<Xy> {
    pts.retain(|p| p.iter().all(|v| v.is_finite()));
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: Xy, a: Xy, b: Xy| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<Xy> = Vec::with_capacity(pts.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Xy>> = if pass == 0 {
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

/// One drawn element, in world coordinates.
#[derive(Debug, Clone)]
enum Element {
    Obstacle(Footprint, Option<String>),
    Workspace {
        centre: Xy,
        radius: f64,
        colour: String,
    },
    Edge(Xy, Xy),
    Polyline {
        class: String,
        points: Vec<Xy>,
        colour: String,
        dashed: bool,
    },
    Point {
        at: Xy,
        marker: Marker,
        colour: String,
        label: Option<String>,
    },
    Base {
        at: Xy,
        label: String,
        colour: String,
    },
    Label {
        at: Xy,
        text: String,
    },
}

impl Element {
    fn layer(&self) -> u8 {
        match self {
            Element::Obstacle(..) => 0,
            Element::Workspace { .. } => 1,
            Element::Edge(..) => 2,
            Element::Polyline { .. } => 3,
            Element::Point { .. } => 4,
            Element::Base { .. } => 5,
            Element::Label { .. } => 6,
        }
    }

    /// The world points the view must hold.
    fn extent(&self) -> Vec<Xy> {
        match self {
            Element::Obstacle(f, _) => f.points(),
            Element::Workspace { centre, radius, .. } => Footprint::Circle {
                centre: *centre,
                radius: *radius,
            }
            .points(),
            Element::Edge(a, b) => vec![*a, *b],
            Element::Polyline { points, .. } => points.clone(),
            Element::Point { at, .. } | Element::Base { at, .. } | Element::Label { at, .. } => {
                vec![*at]
            }
        }
    }
}

/// A top view under construction: add elements in world coordinates (metres, x right, y up),
/// then render with [`TopView::to_svg`] or write with [`TopView::write`].
///
/// Elements with a non-finite coordinate, or a workspace or footprint with a radius that is
/// not finite and positive, are not drawn (see [`TopView::skipped`]).
#[derive(Debug, Clone, Default)]
pub struct TopView {
    title: Option<String>,
    elements: Vec<Element>,
    skipped: usize,
    width_px: Option<f64>,
}

impl TopView {
    /// An empty view.
    pub fn new() -> Self {
        Self::default()
    }

    /// The colour of arm `i` (scenario order) in the palette, which repeats after 12 arms.
    pub fn colour(i: usize) -> &'static str {
        PALETTE[i % PALETTE.len()]
    }

    /// Sets the title (drawn at the top left and given as the SVG's `<title>`).
    pub fn set_title(&mut self, title: &str) -> &mut Self {
        self.title = Some(title.to_owned());
        self
    }

    /// Sets the width of the picture in pixels (default 800); the height follows the view's
    /// aspect ratio.
    pub fn set_width_px(&mut self, px: f64) -> &mut Self {
        if px.is_finite() && px > 0.0 {
            self.width_px = Some(px);
        }
        self
    }

    /// How many elements were not drawn because of non-finite coordinates or bad radii.
    pub fn skipped(&self) -> usize {
        self.skipped
    }

    fn push(&mut self, e: Element) -> &mut Self {
        let radius_ok = |r: f64| r.is_finite() && r > 0.0;
        let ok = e.extent().iter().flatten().all(|v| v.is_finite())
            && match &e {
                Element::Workspace { radius, .. } => radius_ok(*radius),
                Element::Obstacle(Footprint::Circle { radius, .. }, _) => radius_ok(*radius),
                Element::Obstacle(Footprint::Polygon(p), _) => !p.is_empty(),
                Element::Polyline { points, .. } => points.len() >= 2,
                _ => true,
            };
        if ok {
            self.elements.push(e);
        } else {
            self.skipped += 1;
        }
        self
    }

    /// A robot's base: a dot in the arm's colour with its id beside it.
    pub fn add_base(&mut self, at: Xy, label: &str, colour: &str) -> &mut Self {
        self.push(Element::Base {
            at,
            label: label.to_owned(),
            colour: colour.to_owned(),
        })
    }

    /// A workspace: a circle (e.g. the reach sphere's section at its centre's height), outlined
    /// and lightly filled in the arm's colour.
    pub fn add_workspace(&mut self, centre: Xy, radius: f64, colour: &str) -> &mut Self {
        self.push(Element::Workspace {
            centre,
            radius,
            colour: colour.to_owned(),
        })
    }

    /// An edge of the graph: a line between two points (the two bases).
    pub fn add_edge(&mut self, from: Xy, to: Xy) -> &mut Self {
        self.push(Element::Edge(from, to))
    }

    /// An obstacle's footprint, grey, with an optional label at its centre.
    pub fn add_obstacle(&mut self, footprint: Footprint, label: Option<&str>) -> &mut Self {
        self.push(Element::Obstacle(footprint, label.map(str::to_owned)))
    }

    /// A point: an object's start ([`Marker::Filled`]), goal ([`Marker::Hollow`]) or a meet
    /// point ([`Marker::Diamond`]), with an optional label.
    pub fn add_point(
        &mut self,
        at: Xy,
        marker: Marker,
        colour: &str,
        label: Option<&str>,
    ) -> &mut Self {
        self.push(Element::Point {
            at,
            marker,
            colour: colour.to_owned(),
            label: label.map(str::to_owned),
        })
    }

    /// A polyline (a route, a tool's path) of at least two points, with the SVG class `class`,
    /// solid or dashed.
    pub fn add_polyline(
        &mut self,
        class: &str,
        points: &[Xy],
        colour: &str,
        dashed: bool,
    ) -> &mut Self {
        self.push(Element::Polyline {
            class: class.to_owned(),
            points: points.to_vec(),
            colour: colour.to_owned(),
            dashed,
        })
    }

    /// Free text at a world point.
    pub fn add_label(&mut self, at: Xy, text: &str) -> &mut Self {
        self.push(Element::Label {
            at,
            text: text.to_owned(),
        })
    }

    /// The view's world box `[min_x, min_y, max_x, max_y]` around every element, with a margin
    /// of 8 % of the larger side (at least 5 cm); a 2 m square about the origin when empty.
    pub fn bounds(&self) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in self.elements.iter().flat_map(Element::extent) {
            b = [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ];
        }
        if !b[0].is_finite() {
            return [-1.0, -1.0, 1.0, 1.0];
        }
        let side = (b[2] - b[0]).max(b[3] - b[1]);
        let m = (0.08 * side).max(0.05);
        [b[0] - m, b[1] - m, b[2] + m, b[3] + m]
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let [x0, y0, x1, y1] = self.bounds();
        let (w, h) = (x1 - x0, y1 - y0);
        let scale = w.max(h);
        // Sizes relative to the view, so that a 1 m cell and a 20 m hall look alike.
        let stroke = scale * 0.003;
        let font = scale * 0.025;
        let dot = scale * 0.008;
        let width_px = self.width_px.unwrap_or(800.0);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" \
             viewBox=\"{} {} {} {}\" font-family=\"sans-serif\">",
            n(width_px),
            n(width_px * h / w),
            n(x0),
            n(-y1),
            n(w),
            n(h)
        );
        if let Some(t) = &self.title {
            let _ = writeln!(s, "<title>{}</title>", escape(t));
        }
        let _ = writeln!(
            s,
            "<rect class=\"background\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"white\"/>",
            n(x0),
            n(-y1),
            n(w),
            n(h)
        );
        let mut order: Vec<&Element> = self.elements.iter().collect();
        order.sort_by_key(|e| e.layer());
        for e in order {
            match e {
                Element::Obstacle(f, label) => {
                    let paint = format!(
                        "fill=\"{OBSTACLE_FILL}\" fill-opacity=\"0.7\" stroke=\"{OBSTACLE_STROKE}\" \
                         stroke-width=\"{}\"",
                        n(stroke)
                    );
                    let centre = match f {
                        Footprint::Circle { centre, radius } => {
                            let _ = writeln!(
                                s,
                                "<circle class=\"obstacle\" cx=\"{}\" cy=\"{}\" r=\"{}\" {paint}/>",
                                n(centre[0]),
                                n(-centre[1]),
                                n(*radius)
                            );
                            *centre
                        }
                        Footprint::Polygon(p) => {
                            let _ = writeln!(
                                s,
                                "<polygon class=\"obstacle\" points=\"{}\" {paint}/>",
                                points_attr(p)
                            );
                            let k = p.len() as f64;
                            [
                                p.iter().map(|q| q[0]).sum::<f64>() / k,
                                p.iter().map(|q| q[1]).sum::<f64>() / k,
                            ]
                        }
                    };
                    if let Some(l) = label {
                        text(
                            &mut s,
                            "obstacle-label",
                            centre,
                            0.0,
                            font * 0.8,
                            "#303030",
                            "middle",
                            l,
                        );
                    }
                }
                Element::Workspace {
                    centre,
                    radius,
                    colour,
                } => {
                    let _ = writeln!(
                        s,
                        "<circle class=\"workspace\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{c}\" \
                         fill-opacity=\"0.08\" stroke=\"{c}\" stroke-width=\"{}\"/>",
                        n(centre[0]),
                        n(-centre[1]),
                        n(*radius),
                        n(stroke),
                        c = escape(colour)
                    );
                }
                Element::Edge(a, b) => {
                    let _ = writeln!(
                        s,
                        "<line class=\"edge\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" \
                         stroke=\"{EDGE_COLOUR}\" stroke-width=\"{}\"/>",
                        n(a[0]),
                        n(-a[1]),
                        n(b[0]),
                        n(-b[1]),
                        n(stroke * 1.5)
                    );
                }
                Element::Polyline {
                    class,
                    points,
                    colour,
                    dashed,
                } => {
                    let dash = if *dashed {
                        format!(
                            " stroke-dasharray=\"{} {}\"",
                            n(stroke * 6.0),
                            n(stroke * 4.0)
                        )
                    } else {
                        String::new()
                    };
                    let _ = writeln!(
                        s,
                        "<polyline class=\"{}\" points=\"{}\" fill=\"none\" stroke=\"{}\" \
                         stroke-width=\"{}\" stroke-linejoin=\"round\"{dash}/>",
                        escape(class),
                        points_attr(points),
                        escape(colour),
                        n(stroke * 2.5)
                    );
                }
                Element::Point {
                    at,
                    marker,
                    colour,
                    label,
                } => {
                    let c = escape(colour);
                    let r = dot * 1.3;
                    match marker {
                        Marker::Filled => {
                            let _ = writeln!(
                                s,
                                "<circle class=\"start\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{c}\"/>",
                                n(at[0]),
                                n(-at[1]),
                                n(r)
                            );
                        }
                        Marker::Hollow => {
                            let _ = writeln!(
                                s,
                                "<circle class=\"goal\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"white\" \
                                 stroke=\"{c}\" stroke-width=\"{}\"/>",
                                n(at[0]),
                                n(-at[1]),
                                n(r),
                                n(stroke * 1.5)
                            );
                        }
                        Marker::Diamond => {
                            let d = r * 1.3;
                            let p = [
                                [at[0] - d, at[1]],
                                [at[0], at[1] + d],
                                [at[0] + d, at[1]],
                                [at[0], at[1] - d],
                            ];
                            let _ = writeln!(
                                s,
                                "<polygon class=\"meet\" points=\"{}\" fill=\"{c}\" stroke=\"white\" \
                                 stroke-width=\"{}\"/>",
                                points_attr(&p),
                                n(stroke)
                            );
                        }
                    }
                    if let Some(l) = label {
                        text(
                            &mut s,
                            "point-label",
                            *at,
                            r * 1.6,
                            font * 0.8,
                            colour,
                            "start",
                            l,
                        );
                    }
                }
                Element::Base { at, label, colour } => {
                    let _ = writeln!(
                        s,
                        "<circle class=\"base\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\" \
                         stroke=\"white\" stroke-width=\"{}\"/>",
                        n(at[0]),
                        n(-at[1]),
                        n(dot * 1.5),
                        escape(colour),
                        n(stroke)
                    );
                    text(
                        &mut s,
                        "base-label",
                        *at,
                        dot * 2.0,
                        font,
                        colour,
                        "start",
                        label,
                    );
                }
                Element::Label { at, text: t } => {
                    text(&mut s, "label", *at, 0.0, font, "#202020", "middle", t);
                }
            }
        }
        if let Some(t) = &self.title {
            text(
                &mut s,
                "title",
                [x0 + font * 0.5, y1 - font * 1.2],
                0.0,
                font,
                "#202020",
                "start",
                t,
            );
        }
        s.push_str("</svg>\n");
        s
    }

    /// Writes [`TopView::to_svg`] to `path` whole or not at all: to a temporary file beside
    /// it, then renamed over it; on failure the temporary file is removed.
    pub fn write(&self, path: &Path) -> Result<(), SvgWriteError> {
        write_whole(path, self.to_svg().as_bytes())
    }
}

/// Writing a file (an SVG, a `relay view` page or screenshot) failed.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot write: {source}", path.display())]
pub struct SvgWriteError {
    /// The file that was to be written.
    pub path: PathBuf,
    /// Why it could not be.
    #[source]
    pub source: std::io::Error,
}

/// Writes `bytes` to `path` whole or not at all (any file, not only SVG): to a temporary file
/// beside it, then renamed.
pub fn write_whole(path: &Path, bytes: &[u8]) -> Result<(), SvgWriteError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out.svg".into());
    let tmp_name = format!(".{name}.{}.tmp", std::process::id());
    let tmp = match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(d) => d.join(tmp_name),
        None => PathBuf::from(tmp_name),
    };
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        SvgWriteError {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// A number for an attribute: up to six decimals, no trailing zeros.
fn n(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_owned() }
}

fn points_attr(p: &[Xy]) -> String {
    p.iter()
        .map(|q| format!("{},{}", n(q[0]), n(-q[1])))
        .collect::<Vec<_>>()
        .join(" ")
}

#[allow(clippy::too_many_arguments)]
fn text(
    s: &mut String,
    class: &str,
    at: Xy,
    dx: f64,
    size: f64,
    colour: &str,
    anchor: &str,
    body: &str,
) {
    let _ = writeln!(
        s,
        "<text class=\"{class}\" x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{}\" \
         text-anchor=\"{anchor}\" dominant-baseline=\"middle\">{}</text>",
        n(at[0] + dx),
        n(-at[1]),
        n(size),
        escape(colour),
        escape(body)
    );
}

/// `s` with XML's five special characters escaped (for text and attribute values).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn a_yawed_box_has_a_rotated_rectangle_footprint() {
        let pose = Isometry3::from_parts(
            Translation3::new(1.0, 2.0, 0.5),
            UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_4),
        );
        let f = Footprint::of(
            &Geometry::Box {
                size: Vector3::new(2.0, 2.0, 1.0),
            },
            &pose,
        );
        let Footprint::Polygon(p) = f else {
            panic!("a polygon")
        };
        assert_eq!(p.len(), 4);
        let s = 2f64.sqrt();
        for q in [
            [1.0 + s, 2.0],
            [1.0, 2.0 + s],
            [1.0 - s, 2.0],
            [1.0, 2.0 - s],
        ] {
            assert!(
                p.iter()
                    .any(|c| (c[0] - q[0]).abs() < 1e-9 && (c[1] - q[1]).abs() < 1e-9),
                "{q:?} in {p:?}"
            );
        }
    }

    #[test]
    fn upright_cylinders_are_circles_and_tilted_ones_are_not() {
        let g = Geometry::Cylinder {
            radius: 0.1,
            length: 1.0,
        };
        let up = Isometry3::translation(0.5, 0.0, 0.0);
        assert_eq!(
            Footprint::of(&g, &up),
            Footprint::Circle {
                centre: [0.5, 0.0],
                radius: 0.1
            }
        );
        let lying = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, 0.0),
        );
        let Footprint::Polygon(p) = Footprint::of(&g, &lying) else {
            panic!("a polygon")
        };
        // Lying along x: 1.0 long, 0.2 wide.
        let xs = p.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
        let ys = p.iter().map(|q| q[1]).fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (xs - 0.5).abs() < 1e-9 && (ys - 0.1).abs() < 1e-3,
            "{xs} {ys}"
        );
    }

    #[test]
    fn labels_are_escaped_and_y_points_up() {
        let mut v = TopView::new();
        v.add_base([0.0, 1.0], "a<b>&\"c\"", TopView::colour(0));
        v.add_base([0.0, -1.0], "low", TopView::colour(1));
        let svg = v.to_svg();
        assert!(svg.contains("a&lt;b&gt;&amp;&quot;c&quot;"), "{svg}");
        assert!(!svg.contains("a<b>"));
        // World y = 1 is drawn above world y = -1: SVG y = -1 vs 1.
        assert!(
            svg.contains("cy=\"-1\"") && svg.contains("cy=\"1\""),
            "{svg}"
        );
    }

    #[test]
    fn the_view_box_holds_every_element_with_a_margin() {
        let mut v = TopView::new();
        v.add_workspace([0.0, 0.0], 1.0, "#000");
        v.add_point([3.0, 0.5], Marker::Hollow, "#000", None);
        let [x0, y0, x1, y1] = v.bounds();
        assert!(x0 < -1.0 && y0 < -1.0 && x1 > 3.0 && y1 > 1.0);
        assert!((x0 - (-1.0 - 0.32)).abs() < 1e-12);
    }

    #[test]
    fn non_finite_elements_are_skipped() {
        let mut v = TopView::new();
        v.add_workspace([f64::NAN, 0.0], 1.0, "#000")
            .add_workspace([0.0, 0.0], -1.0, "#000")
            .add_polyline("route", &[[0.0, 0.0]], "#000", false)
            .add_edge([0.0, 0.0], [1.0, 0.0]);
        assert_eq!(v.skipped(), 3);
        assert!(!v.to_svg().contains("NaN"));
    }

    #[test]
    fn hull_drops_inner_and_collinear_points() {
        let h = convex_hull(vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [0.5, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
        ]);
        assert_eq!(h, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    }
}
