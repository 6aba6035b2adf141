//! Sweeps over random solids nobody tuned to (docs/method.md, "Sweeps"): a star-shaped
//! polygon of four to seven vertices (concave ones among them), often with a round hole,
//! extruded along a slanted vector or revolved about an axis beside it, built in code with
//! truck-modeling and read back as its JSON. Every one meshes with all hexes the right way
//! round, the volume of the exact solid (prism: area × height; revolved: Pappus), and each
//! load on a linking wall on a node (or on an edge's node where it is nearer the edge than
//! the edge tolerance: the weld placement rule).

mod common;

use glam::DVec3;
use proptest::prelude::*;
use std::f64::consts::PI;
use truck_modeling::{builder, Point3, Rad, Vector3, Wire};
use weldmap::model::Face;
use weldmap::solid::mesh_solid;
use weldmap::welds::Weld;
use weldmap::{step, MeshOptions, Method};

/// How a section is swept.
#[derive(Clone, Debug)]
enum Sweep {
    /// Along (dx, dy, h).
    Straight(f64, f64, f64),
    /// About the line along y at d beyond the section's leftmost point (x = −d − its
    /// leftmost |x|), through `angle` radians.
    Revolved(f64, f64),
}

#[derive(Clone, Debug)]
struct Case {
    /// The section's vertices (z = 0), counter-clockwise round the origin.
    poly: Vec<[f64; 2]>,
    /// A hole of this radius round the origin (0: none).
    hole: f64,
    sweep: Sweep,
    /// Loads on the walls: (side, fraction along it, fraction along the sweep).
    loads: Vec<(usize, f64, f64)>,
    size: f64,
}

fn area_centroid(p: &[[f64; 2]]) -> (f64, f64) {
    let n = p.len();
    let (mut a, mut cx) = (0.0, 0.0);
    for k in 0..n {
        let (x0, y0, x1, y1) = (p[k][0], p[k][1], p[(k + 1) % n][0], p[(k + 1) % n][1]);
        let c = x0 * y1 - x1 * y0;
        a += c;
        cx += (x0 + x1) * c;
    }
    (a / 2.0, cx / (3.0 * a))
}

/// Distance from the origin to the nearest side of the polygon.
fn inradius(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % n]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            (a[0] * ey - a[1] * ex).abs() / (ex * ex + ey * ey).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

fn case() -> impl Strategy<Value = Case> {
    let poly = (4usize..=7).prop_flat_map(|n| {
        (
            proptest::collection::vec(0.15f64..0.85, n),
            proptest::collection::vec(40.0f64..70.0, n),
        )
            .prop_map(move |(gaps, radii)| {
                // angles spread round the circle, each step between 0.15 and 0.85 of an even one
                let total: f64 = gaps.iter().map(|g| g + 0.6).sum();
                let mut at: f64 = 0.0;
                gaps.iter()
                    .zip(&radii)
                    .map(|(g, r)| {
                        let p = [r * at.cos(), r * at.sin()];
                        at += 2.0 * PI * (g + 0.6) / total;
                        p
                    })
                    .collect::<Vec<[f64; 2]>>()
            })
    });
    let sweep = prop_oneof![
        (-10.0f64..10.0, -10.0f64..10.0, 25.0f64..60.0)
            .prop_map(|(x, y, h)| Sweep::Straight(x, y, h)),
        (20.0f64..60.0, 0.5f64..2.0).prop_map(|(d, a)| Sweep::Revolved(d, a)),
    ];
    (
        poly,
        any::<bool>(),
        sweep,
        proptest::collection::vec((0usize..7, 0.2f64..0.8, 0.2f64..0.8), 1..=2),
        5.0f64..7.0,
    )
        .prop_map(|(poly, holed, sweep, loads, size)| {
            let r = inradius(&poly);
            let hole = if holed && r > 30.0 { 0.4 * r } else { 0.0 };
            let n = poly.len();
            let loads = loads.into_iter().map(|(s, f, t)| (s % n, f, t)).collect();
            Case {
                poly,
                hole,
                sweep,
                loads,
                size,
            }
        })
}

/// The solid of `c` as truck JSON in `dir`, its exact volume, and the loads' points.
fn build(c: &Case, dir: &std::path::Path) -> (std::path::PathBuf, f64, Vec<Weld>) {
    let vs: Vec<_> = c
        .poly
        .iter()
        .map(|p| builder::vertex(Point3::new(p[0], p[1], 0.0)))
        .collect();
    let n = vs.len();
    let outer: Wire = (0..n)
        .map(|k| builder::line(&vs[k], &vs[(k + 1) % n]))
        .collect();
    let mut wires = vec![outer];
    if c.hole > 0.0 {
        let v = builder::vertex(Point3::new(c.hole, 0.0, 0.0));
        let circle: Wire = builder::rsweep(
            &v,
            Point3::new(0.0, 0.0, 0.0),
            Vector3::unit_z(),
            Rad(2.0 * PI),
        );
        wires.push(circle.inverse());
    }
    let face = builder::try_attach_plane(&wires).expect("a plane section");
    let (a, cx) = area_centroid(&c.poly);
    let beyond = c.poly.iter().map(|p| -p[0]).fold(0.0, f64::max);
    let hole_area = PI * c.hole * c.hole;
    let point = |side: usize, f: f64, t: f64| {
        let (p, q) = (c.poly[side], c.poly[(side + 1) % n]);
        let (x, y) = (p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]));
        match c.sweep {
            Sweep::Straight(dx, dy, h) => DVec3::new(x + t * dx, y + t * dy, t * h),
            Sweep::Revolved(d, ang) => {
                // about x = -d along y: (x + d) turns in the x-z plane
                let d = d + beyond;
                let r = x + d;
                let phi = t * ang;
                DVec3::new(r * phi.cos() - d, y, -r * phi.sin())
            }
        }
    };
    let (solid, volume) = match c.sweep {
        Sweep::Straight(dx, dy, h) => (
            builder::tsweep(&face, Vector3::new(dx, dy, h)),
            (a - hole_area) * h,
        ),
        Sweep::Revolved(d, ang) => {
            let d = d + beyond;
            (
                builder::rsweep(
                    &face,
                    Point3::new(-d, 0.0, 0.0),
                    Vector3::unit_y(),
                    Rad(ang),
                ),
                ang * (a * (cx + d) - hole_area * d),
            )
        }
    };
    let path = dir.join("solid.json");
    std::fs::write(&path, serde_json::to_string(&solid).unwrap()).unwrap();
    let loads = c
        .loads
        .iter()
        .enumerate()
        .map(|(k, &(s, f, t))| Weld {
            id: format!("L{k}"),
            point: point(s, f, t),
            line: k + 2,
            diameter: None,
        })
        .collect();
    (path, volume, loads)
}

fn check(c: &Case) -> Result<(), TestCaseError> {
    let d = tempfile::tempdir().unwrap();
    let (path, exact, loads) = build(c, d.path());
    // WELDMAP_KEEP=DIR keeps each solid tried there, to mesh it again by hand
    if let Ok(keep) = std::env::var("WELDMAP_KEEP") {
        let _ = std::fs::copy(&path, std::path::Path::new(&keep).join("solid.json"));
    }
    let model = step::read(&path).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let faces: Vec<&Face> = model.faces.iter().collect();
    let opts = MeshOptions {
        size: Some(c.size),
        method: Method::Constrained,
        ..Default::default()
    };
    let s = mesh_solid("solid 0", &faces, &loads, &opts, None)
        .map_err(|e| TestCaseError::fail(format!("{e}")))?;
    let h = &s.hex;
    let worst = s.summary.get("scaled_jacobian").min;
    prop_assert!(worst > 0.0, "an inverted hex: min SJ {}", worst);
    let vol: f64 = h
        .hexes
        .iter()
        .map(|x| common::hex_volume(&x.map(|v| h.nodes[v])))
        .sum();
    // the hexes' flat faces cut the bore's and a revolved wall's arcs: chords at the size
    prop_assert!(
        (vol - exact).abs() <= 0.02 * exact,
        "volume {:.1} against {:.1}",
        vol,
        exact
    );
    prop_assert_eq!(h.loads.len(), loads.len());
    // on its node; or, nearer a wall's edge than the edge tolerance (a row of walls ends
    // there), on the edge's node at its foot; or, nearer another load than the merge
    // tolerance, on their shared node: the shell's placement rule
    let tol = weldmap::Tolerances::for_size(c.size, &opts);
    for w in &h.loads {
        let dist = h.nodes[w.node].distance(w.position);
        let rule = s
            .shell
            .reports
            .iter()
            .flat_map(|r| r.welds.iter())
            .find(|r| r.id == w.id)
            .map(|r| r.placement);
        use weldmap::report::Placement;
        let by_rule = match rule {
            Some(Placement::OnBoundary) => dist <= tol.edge,
            Some(Placement::Merged) => dist <= tol.merge,
            _ => false,
        };
        prop_assert!(
            dist <= 1e-6 * c.size || by_rule,
            "load {} {:.2e} off its node ({:?})",
            w.id,
            dist,
            rule
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_sections_sweep_with_loads_on_nodes(c in case()) {
        check(&c)?;
    }
}

/// A four-sided section with a hole, straight up (found by the property test): the source's
/// washer had left a quad of two boundary segments in line, a hex of zero volume.
#[test]
fn a_holed_quad_section_sweeps_straight() {
    let c = Case {
        poly: vec![
            [58.97437429743017, 0.0],
            [10.47730488494703, 38.603446508671546],
            [-58.19852807916125, 7.585957335975641],
            [-19.61116697125029, -47.08688989807197],
        ],
        hole: 12.124624162931942,
        sweep: Sweep::Straight(0.0, 0.0, 25.0),
        loads: vec![(0, 0.2, 0.2)],
        size: 6.701198775109976,
    };
    check(&c).unwrap();
}
