//! Random flat panels for property tests and benches, built with truck-modeling: outlines as
//! body panels have them (a quadrilateral, a rounded rectangle, a door-like polygon of five to
//! seven rounded corners, an L or a T with rounded corners), 0–4 holes of each kind (round,
//! slot, rounded rectangle) anywhere inside, and welds anywhere, near holes and edges too.
//! The same seed gives the same panel.

use crate::cad::welds::Weld;
use crate::geometry::model::Face;
use glam::{DVec2, DVec3};
use truck_modeling::{builder, Point3, Vertex, Wire};

/// The outline kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outline {
    /// Four straight sides, the corners moved off a rectangle.
    Quad,
    /// A rectangle with a fillet at each corner.
    Rounded,
    /// A convex polygon of five to seven corners, each filleted.
    Door,
    /// An L: one concave corner; every corner filleted.
    L,
    /// A T: two concave corners; every corner filleted.
    T,
}

impl Outline {
    pub const ALL: [Outline; 5] = [
        Outline::Quad,
        Outline::Rounded,
        Outline::Door,
        Outline::L,
        Outline::T,
    ];
}

/// The hole kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoleKind {
    Round,
    /// Two half circles joined by straight sides.
    Slot,
    /// A rounded rectangle.
    RoundedRect,
}

/// One hole: where, what, how big (its enclosing radius `reach`).
#[derive(Clone, Debug)]
pub struct Hole {
    pub kind: HoleKind,
    pub centre: DVec2,
    /// Half its width across (the radius of a round hole).
    pub radius: f64,
    /// Half its length along `angle` (a slot's or rectangle's; the radius of a round one).
    pub half_length: f64,
    pub angle: f64,
}

impl Hole {
    /// Radius of the circle that holds it.
    pub fn reach(&self) -> f64 {
        self.half_length.max(self.radius)
    }
}

/// A random panel: its face, welds, the element size it is meant for, and what it is.
#[derive(Clone)]
pub struct Panel {
    pub seed: u64,
    pub outline: Outline,
    pub holes: Vec<Hole>,
    pub face: Face,
    pub welds: Vec<Weld>,
    pub size: f64,
}

impl std::fmt::Debug for Panel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "panel seed {} ({:?}, {} holes {:?}, {} welds, size {:.2})",
            self.seed,
            self.outline,
            self.holes.len(),
            self.holes.iter().map(|h| h.kind).collect::<Vec<_>>(),
            self.welds.len(),
            self.size
        )
    }
}

/// splitmix64: small, fast and the same everywhere.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// A corner of an outline polygon and its fillet radius (0: sharp).
struct Corner {
    at: DVec2,
    radius: f64,
}

/// The panel of `seed` with the outline `outline` (None: drawn by the seed too).
pub fn panel(seed: u64, outline: Option<Outline>) -> Panel {
    built(seed, outline).0
}

/// A random sheet solid: the panel of `seed` swept `thickness` along +z (0.5–3, drawn by
/// the seed), its faces as the solid has them (bottom, top, a strip per boundary edge), and
/// the panel's welds each on the bottom, the top or half way, by turns.
#[derive(Clone)]
pub struct SheetPanel {
    pub panel: Panel,
    pub thickness: f64,
    pub faces: Vec<Face>,
    pub welds: Vec<Weld>,
}

impl std::fmt::Debug for SheetPanel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "sheet of {:?}, thickness {:.3}",
            self.panel, self.thickness
        )
    }
}

/// The sheet solid of the panel of `seed` (see [`SheetPanel`]).
pub fn sheet_panel(seed: u64, outline: Option<Outline>) -> SheetPanel {
    let (panel, face) = built(seed, outline);
    let mut rng = Rng(seed ^ 0x5bee_7e57);
    let thickness = rng.range(0.5, 3.0);
    let solid = builder::tsweep(&face, truck_modeling::Vector3::new(0.0, 0.0, thickness));
    let faces = solid
        .boundaries()
        .iter()
        .flat_map(|shell| shell.face_iter())
        .enumerate()
        .map(|(k, f)| Face::from_truck(f, k))
        .collect();
    let welds = panel
        .welds
        .iter()
        .enumerate()
        .map(|(k, w)| Weld {
            point: w.point + DVec3::Z * thickness * [0.0, 1.0, 0.5][k % 3],
            ..w.clone()
        })
        .collect();
    SheetPanel {
        panel,
        thickness,
        faces,
        welds,
    }
}

/// The panel of `seed` and its truck face.
fn built(seed: u64, outline: Option<Outline>) -> (Panel, truck_modeling::Face) {
    let mut rng = Rng(seed ^ 0x5eed_0f9a_4e15);
    let outline = outline.unwrap_or(Outline::ALL[rng.below(Outline::ALL.len())]);
    let size = [4.0, 5.0, 6.0, 8.0][rng.below(4)];
    let corners = outline_corners(outline, &mut rng, size);
    let outer = outline_polyline(&corners);
    let holes = place_holes(&mut rng, &outer, size);
    let welds = place_welds(&mut rng, &outer, &holes, size);
    let mut wires = vec![outline_wire(&corners)];
    wires.extend(holes.iter().map(hole_wire));
    let face = builder::try_attach_plane(&wires)
        .unwrap_or_else(|e| panic!("panel seed {seed}: truck cannot attach a plane: {e:?}"));
    let panel = Panel {
        seed,
        outline,
        holes,
        face: Face::from_truck(&face, 0),
        welds,
        size,
    };
    (panel, face)
}

fn outline_corners(outline: Outline, rng: &mut Rng, size: f64) -> Vec<Corner> {
    let (w, h) = (rng.range(150.0, 450.0), rng.range(100.0, 300.0));
    let fillet = |rng: &mut Rng| rng.range(2.0 * size, 0.12 * w.min(h));
    let c = |x: f64, y: f64, r: f64| Corner {
        at: DVec2::new(x, y),
        radius: r,
    };
    match outline {
        Outline::Quad => {
            let j = 0.08 * w.min(h);
            let mut jit = || rng.range(-j, j);
            vec![
                c(jit(), jit(), 0.0),
                c(w + jit(), jit(), 0.0),
                c(w + jit(), h + jit(), 0.0),
                c(jit(), h + jit(), 0.0),
            ]
        }
        Outline::Rounded => {
            let r = fillet(rng);
            vec![c(0.0, 0.0, r), c(w, 0.0, r), c(w, h, r), c(0.0, h, r)]
        }
        Outline::Door => {
            // a convex polygon: corners round an ellipse at jittered angles
            let n = 5 + rng.below(3);
            let step = std::f64::consts::TAU / n as f64;
            let start = rng.range(0.0, step);
            (0..n)
                .map(|k| {
                    let a = start + step * (k as f64 + rng.range(-0.2, 0.2));
                    let r = rng.range(2.0 * size, 0.08 * w.min(h));
                    c(0.5 * w * a.cos(), 0.5 * h * a.sin(), r)
                })
                .collect()
        }
        Outline::L => {
            let (a, b) = (rng.range(0.35, 0.65) * w, rng.range(0.35, 0.65) * h);
            let r = |rng: &mut Rng| rng.range(1.5 * size, 0.25 * a.min(b).min(w - a).min(h - b));
            vec![
                c(0.0, 0.0, r(rng)),
                c(w, 0.0, r(rng)),
                c(w, b, r(rng)),
                c(a, b, r(rng)),
                c(a, h, r(rng)),
                c(0.0, h, r(rng)),
            ]
        }
        Outline::T => {
            // a bar across the top and a stem below its middle
            let stem = rng.range(0.3, 0.5) * w;
            let (x0, x1) = (0.5 * (w - stem), 0.5 * (w + stem));
            let b = rng.range(0.4, 0.65) * h;
            let lim = 0.25 * stem.min(h - b).min(x0).min(b);
            let r = |rng: &mut Rng| rng.range(1.5 * size, lim.max(1.6 * size));
            vec![
                c(x0, 0.0, r(rng)),
                c(x1, 0.0, r(rng)),
                c(x1, b, r(rng)),
                c(w, b, r(rng)),
                c(w, h, r(rng)),
                c(0.0, h, r(rng)),
                c(0.0, b, r(rng)),
                c(x0, b, r(rng)),
            ]
        }
    }
}

/// A fillet at corner `k`: its two tangent points and the arc's middle, None for a sharp one.
fn fillet(corners: &[Corner], k: usize) -> Option<(DVec2, DVec2, DVec2)> {
    let n = corners.len();
    let (p, v, q) = (
        corners[(k + n - 1) % n].at,
        corners[k].at,
        corners[(k + 1) % n].at,
    );
    let r = corners[k].radius;
    if r <= 0.0 {
        return None;
    }
    let (d1, d2) = ((v - p).normalize(), (q - v).normalize());
    let turn = d1.angle_to(d2).abs();
    let theta = std::f64::consts::PI - turn;
    let t = r / (0.5 * theta).tan();
    // never more than 40 % of either side
    let t = t.min(0.4 * v.distance(p)).min(0.4 * v.distance(q));
    let r = t * (0.5 * theta).tan();
    let (a, b) = (v - d1 * t, v + d2 * t);
    let bis = (d2 - d1).normalize();
    let centre = v + bis * (r / (0.5 * theta).sin());
    let mid = centre + (v - centre).normalize() * r;
    Some((a, b, mid))
}

/// The outline sampled as a closed polyline (arcs by 16 points each), for placing holes and
/// welds inside it.
fn outline_polyline(corners: &[Corner]) -> Vec<DVec2> {
    let mut out = vec![];
    for k in 0..corners.len() {
        match fillet(corners, k) {
            None => out.push(corners[k].at),
            Some((a, b, mid)) => {
                // the arc through a, mid, b, sampled by angle about its centre
                let centre = circle_centre(a, mid, b);
                let (r, a0) = ((a - centre).length(), (a - centre).to_angle());
                let mut sweep = (b - centre).to_angle() - a0;
                let mid_sweep = ((mid - centre).to_angle() - a0).rem_euclid(std::f64::consts::TAU);
                sweep = sweep.rem_euclid(std::f64::consts::TAU);
                if mid_sweep > sweep {
                    sweep -= std::f64::consts::TAU;
                }
                for j in 0..=16 {
                    let ang = a0 + sweep * j as f64 / 16.0;
                    out.push(centre + DVec2::from_angle(ang) * r);
                }
            }
        }
    }
    out
}

fn circle_centre(a: DVec2, b: DVec2, c: DVec2) -> DVec2 {
    let d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
    let sq = |p: DVec2| p.length_squared();
    DVec2::new(
        (sq(a) * (b.y - c.y) + sq(b) * (c.y - a.y) + sq(c) * (a.y - b.y)) / d,
        (sq(a) * (c.x - b.x) + sq(b) * (a.x - c.x) + sq(c) * (b.x - a.x)) / d,
    )
}

fn p3(p: DVec2) -> Point3 {
    Point3::new(p.x, p.y, 0.0)
}

/// The outline as a truck wire: lines between the fillets' tangent points and the arcs.
fn outline_wire(corners: &[Corner]) -> Wire {
    let n = corners.len();
    // per corner: its start and end point (one vertex for a sharp corner)
    let ends: Vec<(Vertex, Vertex, Option<DVec2>)> = (0..n)
        .map(|k| match fillet(corners, k) {
            None => {
                let v = builder::vertex(p3(corners[k].at));
                (v.clone(), v, None)
            }
            Some((a, b, mid)) => (builder::vertex(p3(a)), builder::vertex(p3(b)), Some(mid)),
        })
        .collect();
    let mut edges = vec![];
    for k in 0..n {
        let (a, b, mid) = &ends[k];
        if let Some(mid) = mid {
            edges.push(builder::circle_arc(a, b, p3(*mid)));
        }
        edges.push(builder::line(b, &ends[(k + 1) % n].0));
    }
    edges.into()
}

/// A hole as a truck wire, clockwise (a hole of a counter-clockwise outline).
fn hole_wire(h: &Hole) -> Wire {
    let rot = DVec2::from_angle(h.angle);
    let at = |x: f64, y: f64| h.centre + rot.rotate(DVec2::new(x, y));
    let v = |x: f64, y: f64| builder::vertex(p3(at(x, y)));
    let (r, l) = (h.radius, h.half_length);
    let wire: Wire = match h.kind {
        HoleKind::Round => {
            let (a, b) = (v(r, 0.0), v(-r, 0.0));
            vec![
                builder::circle_arc(&a, &b, p3(at(0.0, r))),
                builder::circle_arc(&b, &a, p3(at(0.0, -r))),
            ]
            .into()
        }
        HoleKind::Slot => {
            let s = l - r;
            let pts = [v(-s, -r), v(s, -r), v(s, r), v(-s, r)];
            vec![
                builder::line(&pts[0], &pts[1]),
                builder::circle_arc(&pts[1], &pts[2], p3(at(l, 0.0))),
                builder::line(&pts[2], &pts[3]),
                builder::circle_arc(&pts[3], &pts[0], p3(at(-l, 0.0))),
            ]
            .into()
        }
        HoleKind::RoundedRect => {
            let c = 0.35 * r;
            let (x, y) = (l - c, r - c);
            let pts = [
                v(-x, -r),
                v(x, -r),
                v(l, -y),
                v(l, y),
                v(x, r),
                v(-x, r),
                v(-l, y),
                v(-l, -y),
            ];
            let k = std::f64::consts::FRAC_1_SQRT_2;
            let mids = [
                at(x + c * k, -y - c * k),
                at(x + c * k, y + c * k),
                at(-x - c * k, y + c * k),
                at(-x - c * k, -y - c * k),
            ];
            (0..4)
                .flat_map(|j| {
                    [
                        builder::line(&pts[2 * j], &pts[2 * j + 1]),
                        builder::circle_arc(&pts[2 * j + 1], &pts[(2 * j + 2) % 8], p3(mids[j])),
                    ]
                })
                .collect()
        }
    };
    wire.inverse()
}

/// Distance from `p` to the closed polyline `poly`.
fn to_polyline(poly: &[DVec2], p: DVec2) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            (a + ab * t).distance(p)
        })
        .fold(f64::INFINITY, f64::min)
}

fn inside(poly: &[DVec2], p: DVec2) -> bool {
    crate::geometry::param::inside_polygon(poly, p)
}

/// 0–4 holes of random kinds and sizes, each clear of the outline and of the others by a gap
/// of half an element to a few.
fn place_holes(rng: &mut Rng, outer: &[DVec2], size: f64) -> Vec<Hole> {
    let want = rng.below(5);
    let (lo, hi) = outer.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let mut holes: Vec<Hole> = vec![];
    for _ in 0..50 * want {
        if holes.len() == want {
            break;
        }
        let kind = [HoleKind::Round, HoleKind::Slot, HoleKind::RoundedRect][rng.below(3)];
        let radius = rng.range(0.5 * size, 3.0 * size).max(2.0);
        let half_length = match kind {
            HoleKind::Round => radius,
            _ => radius * rng.range(1.3, 3.0),
        };
        let h = Hole {
            kind,
            centre: DVec2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y)),
            radius,
            half_length,
            angle: rng.range(0.0, std::f64::consts::PI),
        };
        let gap = rng.range(0.5, 4.0) * size;
        let clear = inside(outer, h.centre)
            && to_polyline(outer, h.centre) > h.reach() + gap
            && holes
                .iter()
                .all(|o| o.centre.distance(h.centre) > o.reach() + h.reach() + gap);
        if clear {
            holes.push(h);
        }
    }
    holes
}

/// Up to a dozen welds: anywhere on the panel, and some near a hole or an edge.
fn place_welds(rng: &mut Rng, outer: &[DVec2], holes: &[Hole], size: f64) -> Vec<Weld> {
    let (lo, hi) = outer.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let want = rng.below(13);
    let mut out: Vec<DVec2> = vec![];
    for _ in 0..100 * want.max(1) {
        if out.len() >= want {
            break;
        }
        let p = match rng.below(3) {
            0 if !holes.is_empty() => {
                let h = &holes[rng.below(holes.len())];
                h.centre
                    + DVec2::from_angle(rng.range(0.0, std::f64::consts::TAU))
                        * (h.reach() + rng.range(0.3, 3.0) * size)
            }
            _ => DVec2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y)),
        };
        // on the panel, off the holes, and not on top of another weld
        let ok = inside(outer, p)
            && to_polyline(outer, p) > 0.1 * size
            && holes
                .iter()
                .all(|h| h.centre.distance(p) > h.reach() + 0.2 * size)
            && out.iter().all(|q| q.distance(p) > 0.5 * size);
        if ok {
            out.push(p);
        }
    }
    out.iter()
        .enumerate()
        .map(|(k, p)| Weld {
            id: format!("W{}", k + 1),
            point: DVec3::new(p.x, p.y, 0.0),
            line: k + 2,
            diameter: None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_gives_the_same_panel_and_every_kind_is_built() {
        for outline in Outline::ALL {
            for seed in 0..20 {
                let a = panel(seed, Some(outline));
                let b = panel(seed, Some(outline));
                assert_eq!(a.face.vertices, b.face.vertices);
                assert_eq!(a.welds.len(), b.welds.len());
                assert_eq!(a.face.loops.len(), 1 + a.holes.len());
            }
        }
        let kinds: std::collections::HashSet<_> = (0..200)
            .flat_map(|s| panel(s, None).holes)
            .map(|h| format!("{:?}", h.kind))
            .collect();
        assert_eq!(kinds.len(), 3);
    }
}
