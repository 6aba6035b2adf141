//! Property tests of `--fallback tri` over random planar faces with a hole, built with
//! truck-modeling: the triangles cover exactly the face (area of the polygon minus the hole),
//! all face the same way, edges used once lie on the face's boundary, and welds are vertices.

use proptest::prelude::*;
use std::collections::HashMap;
use truck_modeling::{builder, Point3, Wire};
use weldmap::fill::{fill_face, FillOptions};
use weldmap::model::Face;
use weldmap::welds::Weld;

/// A star-shaped polygon: vertex k at angle 2πk/n + jitter, radius r_k, about `c`.
fn star(c: (f64, f64), radii: &[f64], jitter: &[f64]) -> Vec<(f64, f64)> {
    let n = radii.len();
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * (k as f64 + 0.3 * jitter[k]) / n as f64;
            (c.0 + radii[k] * a.cos(), c.1 + radii[k] * a.sin())
        })
        .collect()
}

fn wire(pts: &[(f64, f64)]) -> Wire {
    let v: Vec<_> = pts
        .iter()
        .map(|&(x, y)| builder::vertex(Point3::new(x, y, 0.0)))
        .collect();
    (0..v.len())
        .map(|k| builder::line(&v[k], &v[(k + 1) % v.len()]))
        .collect::<Vec<_>>()
        .into()
}

fn area(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len();
    0.5 * (0..n)
        .map(|i| pts[i].0 * pts[(i + 1) % n].1 - pts[(i + 1) % n].0 * pts[i].1)
        .sum::<f64>()
}

/// Is (x, y) inside the closed polygon (even-odd)?
fn inside(pts: &[(f64, f64)], p: (f64, f64)) -> bool {
    let n = pts.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) / (b.1 - a.1) * (b.0 - a.0) {
            c = !c;
        }
    }
    c
}

/// Distance from (x, y) to the closed polygon's boundary.
fn to_boundary(pts: &[(f64, f64)], p: (f64, f64)) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            ((a.0 + t * dx - p.0).powi(2) + (a.1 + t * dy - p.1).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(32)))]
    #[test]
    fn fills_cover_the_face_exactly_and_keep_welds(
        outer_r in proptest::collection::vec(40.0f64..60.0, 3..9),
        outer_j in proptest::collection::vec(-1.0f64..1.0, 9),
        hole_r in proptest::collection::vec(8.0f64..15.0, 3..7),
        hole_j in proptest::collection::vec(-1.0f64..1.0, 7),
        hole_c in (-8.0f64..8.0, -8.0f64..8.0),
        size in 3.0f64..12.0,
        welds in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 0..6),
    ) {
        let outer = star((0.0, 0.0), &outer_r, &outer_j);
        let mut hole = star(hole_c, &hole_r, &hole_j);
        // the hole well inside the outer boundary (sampled along its edges)
        let n = hole.len();
        prop_assume!((0..10 * n).all(|k| {
            let (a, b) = (hole[k / 10], hole[(k / 10 + 1) % n]);
            let t = (k % 10) as f64 / 10.0;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            inside(&outer, p) && to_boundary(&outer, p) > 2.0
        }));
        hole.reverse();
        let f = builder::try_attach_plane(&[wire(&outer), wire(&hole)]).unwrap();
        let face = Face::from_truck(&f, 0);
        // welds in the ring between hole and outer boundary, 1 mm clear of both
        let ws: Vec<Weld> = welds
            .iter()
            .enumerate()
            .map(|(k, &(a, t))| {
                let ang = std::f64::consts::TAU * a;
                let (r0, r1) = (24.0, 33.0);
                let r = r0 + t * (r1 - r0);
                Weld { id: format!("W{k}"), point: glam::DVec3::new(r * ang.cos(), r * ang.sin(), 0.0), line: k + 2, diameter: None }
            })
            .filter(|w| {
                let p = (w.point.x, w.point.y);
                inside(&outer, p)
                    && !inside(&hole, p)
                    && to_boundary(&outer, p) > 1.0
                    && to_boundary(&hole, p) > 1.0
            })
            .collect();
        let fo = FillOptions { size, weld_tol: 0.5 * size, skip_bad_welds: false, max_nodes: 1_000_000, why: "test".into() };
        let fill = fill_face(&face, &ws, &[], &fo).unwrap();
        let m = &fill.mesh;
        // the triangles cover the ring exactly: straight edges, a plane
        let want = area(&outer) + area(&hole);
        let mut got = 0.0;
        for t in &m.tris {
            let [a, b, c] = t.map(|i| m.nodes[i]);
            let n = (b - a).cross(c - a);
            // none degenerate, each wound about the face's outward normal
            prop_assert!(n.dot(m.normals[t[0]]) > 0.0, "a triangle faces inward or is flat");
            got += 0.5 * n.z;
        }
        prop_assert!((got.abs() - want).abs() < 1e-9 * want, "area {got} vs {want}");
        let signs: Vec<bool> = m.tris.iter().map(|t| {
            let [a, b, c] = t.map(|i| m.nodes[i]);
            (b - a).cross(c - a).z > 0.0
        }).collect();
        prop_assert!(signs.iter().all(|s| *s == signs[0]), "triangles face both ways");
        // edges in one triangle lie on the boundary; every polygon vertex is a node
        let mut uses: HashMap<(usize, usize), usize> = HashMap::new();
        for t in &m.tris {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *uses.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &uses {
            prop_assert!(n == 1 || n == 2);
            if n == 1 {
                for i in [a, b] {
                    let p = (m.nodes[i].x, m.nodes[i].y);
                    prop_assert!(to_boundary(&outer, p).min(to_boundary(&hole, p)) < 1e-9);
                }
            }
        }
        for v in outer.iter().chain(&hole) {
            prop_assert!(m.nodes.iter().any(|n| (n.x - v.0).abs() < 1e-9 && (n.y - v.1).abs() < 1e-9));
        }
        // every weld a vertex at its own point, or the boundary node within a quarter size
        prop_assert_eq!(fill.report.welds.len(), ws.len());
        for w in &fill.report.welds {
            let beside = w.placement == weldmap::report::Placement::OnBoundary
                && w.node_distance <= 0.25 * size + 1e-9;
            prop_assert!(w.node_distance < 1e-9 || beside, "weld {} {} off", w.id, w.node_distance);
        }
    }
}
