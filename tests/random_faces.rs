//! Property tests over random 4-sided faces built with truck-modeling (planar and curved) and
//! random weld sets: every weld is a node, no element is inverted, boundary nodes stay on the
//! boundary, node count (m+1)(n+1).

use proptest::prelude::*;
use truck_modeling::{builder, Point3};
use weldmap::coons::Coons;
use weldmap::model::Face;
use weldmap::report::Placement;
use weldmap::sides::{analyse, Sides};
use weldmap::welds::Weld;
use weldmap::{mesh_face, MeshOptions, Method};

fn p3(x: f64, y: f64, z: f64) -> Point3 {
    Point3::new(x, y, z)
}

/// A planar quad with jittered corners, or a curved ruled B-spline face between two Béziers.
fn make_face(curved: bool, jit: [f64; 8], bump: f64) -> Face {
    let (w, h) = (100.0, 70.0);
    let c = [
        p3(jit[0], jit[1], 0.0),
        p3(w + jit[2], jit[3], 0.0),
        p3(w + jit[4], h + jit[5], 0.0),
        p3(jit[6], h + jit[7], 0.0),
    ];
    let v: Vec<_> = c.iter().map(|&p| builder::vertex(p)).collect();
    let f = if curved {
        let mid = |a: Point3, b: Point3, z: f64| p3(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), z);
        let e0 = builder::bezier(&v[0], &v[1], vec![mid(c[0], c[1], bump)]);
        let e1 = builder::bezier(&v[3], &v[2], vec![mid(c[3], c[2], -bump)]);
        builder::homotopy(&e0, &e1)
    } else {
        let wire: truck_modeling::Wire = vec![
            builder::line(&v[0], &v[1]),
            builder::line(&v[1], &v[2]),
            builder::line(&v[2], &v[3]),
            builder::line(&v[3], &v[0]),
        ]
        .into();
        builder::try_attach_plane(&[wire]).unwrap()
    };
    Face::from_truck(&f, 0)
}

/// Welds at Coons (s, t) of the face, named R0, R1, ...
fn welds_at(face: &Face, st: &[(f64, f64)]) -> Vec<Weld> {
    let coons = coons_of(face);
    st.iter()
        .enumerate()
        .map(|(k, &(s, t))| Weld {
            id: format!("R{k}"),
            point: face.surface.eval(coons.eval(s, t)),
            line: k + 2,
            diameter: None,
        })
        .collect()
}

/// Distance from `p` to the closed polyline `poly`.
fn polyline_distance(poly: &[glam::DVec3], p: glam::DVec3) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            (a + ab * t).distance(p)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The rule weld placement is held to (issue #15): no weld is farther from its node than
/// max(node tolerance, 1.1 × its distance to the face boundary, 0.55 × its distance to the
/// nearest other weld). Two refinements (docs/method.md, "Placement"): welds at a side that
/// share its node are off it by both at once, across the side and along it, so their bound is
/// the hypotenuse of the two; a weld within the sliver distance of a face corner is on the
/// corner's node. Distances are measured here, from the face's sampled outer loop.
fn placement_rule(
    face: &Face,
    welds: &[Weld],
    r: &weldmap::FaceReport,
    size: f64,
) -> Result<(), String> {
    let outline: Vec<glam::DVec3> = analyse(face, None).outer.pts.iter().map(|b| b.p).collect();
    let c = coons_of(face);
    let corners = [
        c.p.point_at(0.0).p,
        c.p.point_at(1.0).p,
        c.q.point_at(0.0).p,
        c.q.point_at(1.0).p,
    ];
    // the sliver distance: SLIVER × the merge tolerance (0.5 × size by default)
    let sliver = weldmap::seeding::SLIVER * 0.5 * size;
    for w in &r.welds {
        let p = welds
            .iter()
            .find(|x| x.id == w.id)
            .ok_or("unknown weld")?
            .point;
        let edge = polyline_distance(&outline, p);
        let other = welds
            .iter()
            .filter(|x| x.id != w.id)
            .map(|x| x.point.distance(p))
            .fold(f64::INFINITY, f64::min);
        let mut allowed = (1e-6 * size).max(1.1 * edge).max(0.55 * other.min(1e300));
        if w.placement == Placement::OnBoundary && w.shared {
            allowed = allowed.max((1.1 * edge).hypot(0.55 * other));
        }
        let corner = corners
            .iter()
            .map(|k| k.distance(p))
            .fold(f64::INFINITY, f64::min);
        if corner <= sliver {
            allowed = allowed.max(corner);
        }
        if w.node_distance > allowed + 1e-9 * size {
            return Err(format!(
                "weld {} is {:.4} from its node ({:?}): more than {allowed:.4} (edge {edge:.4}, nearest weld {other:.4})",
                w.id, w.node_distance, w.placement
            ));
        }
    }
    Ok(())
}

fn coons_of(face: &Face) -> Coons {
    match analyse(face, None).sides.unwrap() {
        Sides::Four { p, q, r, s, .. } => Coons::new(p, q, r, s),
        Sides::Three { .. } => panic!("expected four sides"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(48)))]
    #[test]
    fn random_faces_honour_random_welds(
        curved in any::<bool>(),
        jit in proptest::array::uniform8(-12.0f64..12.0),
        bump in -20.0f64..20.0,
        st in proptest::collection::vec((0.03f64..0.97, 0.03f64..0.97), 1..20),
        size in 4.0f64..9.0,
    ) {
        let face = make_face(curved, jit, bump);
        let coons = coons_of(&face);
        // welds at least one element size apart, on the surface
        let mut welds: Vec<Weld> = Vec::new();
        for (k, &(s, t)) in st.iter().enumerate() {
            let p = face.surface.eval(coons.eval(s, t));
            if welds.iter().all(|w| w.point.distance(p) >= size) {
                welds.push(Weld { id: format!("R{k}"), point: p, line: k + 2, diameter: None });
            }
        }
        let opts = MeshOptions { size: Some(size), method: Method::Constrained, ..Default::default() };
        let (m, r) = mesh_face(&face, &welds, &opts).unwrap();
        let scale = analyse(&face, None).size;
        prop_assert_eq!(r.welds.len(), welds.len());
        let mut nodes: Vec<usize> = r.welds.iter().map(|w| w.node).collect();
        nodes.sort_unstable();
        nodes.dedup();
        prop_assert_eq!(nodes.len(), welds.len(), "a node took two welds");
        // a weld within the edge tolerance of a side is at its foot on the side; the others on
        // their nodes exactly
        for w in &r.welds {
            let on_node = w.node_distance <= 1e-9 * scale;
            let at_foot = w.placement == Placement::OnBoundary && w.node_distance <= 1.1 * w.edge_distance;
            prop_assert!(on_node || at_foot, "weld {} is {:.3e} from its node ({:?})", w.id, w.node_distance, w.placement);
        }
        placement_rule(&face, &welds, &r, size).map_err(TestCaseError::fail)?;
        let (mm, nn) = (r.counts[0], r.counts[1]);
        prop_assert_eq!(m.nodes.len(), (mm + 1) * (nn + 1));
        let worst = m.quad_quality().iter().map(|q| q.scaled_jacobian).fold(f64::INFINITY, f64::min);
        prop_assert!(worst > 0.0, "inverted element: scaled Jacobian {}", worst);
        let interior: std::collections::HashSet<usize> = m.free_interior_nodes().into_iter().collect();
        for (k, p) in m.nodes.iter().enumerate().filter(|(k, _)| !interior.contains(k)) {
            let d = face.edges.iter().map(|e| {
                let t = e.curve.nearest_param(*p, None).unwrap();
                e.curve.eval(t).distance(*p)
            }).fold(f64::INFINITY, f64::min);
            prop_assert!(d <= 1e-6 * scale, "boundary node {} is {:.3e} off the boundary", k, d);
        }
    }
}

/// Found by the property test: on a flat 100 × 70 rectangle at size 5.87, two merged soft-point
/// groups pulled one weld node diagonally past its neighbours' diagonal. That weld now keeps
/// its own grid lines.
#[test]
fn merged_welds_never_invert_an_element() {
    let face = make_face(false, [0.0; 8], 0.0);
    let st = [
        (0.03, 0.1726375790359633),
        (0.4548751107881022, 0.03),
        (0.44865196716995803, 0.21959134067994943),
        (0.07881087191671798, 0.2553300548220052),
        (0.4247676376184825, 0.11653293721717824),
        (0.26715848121748453, 0.20417454511337024),
    ];
    let size = 5.870776964654714;
    let welds = welds_at(&face, &st);
    let opts = MeshOptions {
        size: Some(size),
        method: Method::Constrained,
        ..Default::default()
    };
    let (m, r) = mesh_face(&face, &welds, &opts).unwrap();
    let worst = m
        .quad_quality()
        .iter()
        .map(|q| q.scaled_jacobian)
        .fold(f64::INFINITY, f64::min);
    assert!(worst > 0.0, "inverted: {worst}");
    assert_eq!(r.welds.len(), 6);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("kept their own grid lines")),
        "{:?}",
        r.warnings
    );
    assert!(r.welds.iter().all(|w| w.node_distance < 1e-9));
}

/// The same welds through a shell plan (as `weldmap mesh` plans several faces): the planned
/// face reports the welds whose merge inverts an element, and a plan that keeps them solo
/// meshes without inversion, every weld on its node.
#[test]
fn a_shell_plan_splits_off_welds_whose_merge_would_invert() {
    // found by a property search over planned single faces (the 100 x 70 plate)
    let face = make_face(false, [0.0; 8], 0.0);
    let st = [
        (0.03, 0.8400884407669591),
        (0.03, 0.6902982818945868),
        (0.4622793776424366, 0.7757538851906011),
        (0.42275919599308426, 0.7626447705835736),
    ];
    let welds = welds_at(&face, &st);
    let opts = MeshOptions {
        size: Some(11.19872067361028),
        method: Method::Constrained,
        ..Default::default()
    };
    let faces = [&face];
    let per_face = vec![welds.clone()];
    let plan = weldmap::shell::plan_shell(&faces, &per_face, &opts);
    let (_, r) = weldmap::face::mesh_face_planned(&face, &welds, &opts, plan[0].as_ref()).unwrap();
    assert!(!r.needs_solo.is_empty(), "the merged plan should invert");
    let solo: std::collections::BTreeSet<String> = r.needs_solo.iter().cloned().collect();
    let plan = weldmap::shell::plan_shell_solo(&faces, &per_face, &opts, &solo);
    let (m, r) = weldmap::face::mesh_face_planned(&face, &welds, &opts, plan[0].as_ref()).unwrap();
    assert!(r.needs_solo.is_empty(), "{:?}", r.needs_solo);
    let worst = m
        .quad_quality()
        .iter()
        .map(|q| q.scaled_jacobian)
        .fold(f64::INFINITY, f64::min);
    assert!(worst > 0.0, "inverted: {worst}");
    assert_eq!(r.welds.len(), 4);
    assert!(r.welds.iter().all(|w| w.node_distance < 1e-9));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(48)))]
    /// Planned meshing (as every face of a shell is meshed) with the solo re-plan that
    /// `weldmap mesh` does: no inverted element, every weld on a node.
    #[test]
    fn planned_faces_with_solo_replanning_never_invert(
        curved in any::<bool>(),
        jit in proptest::array::uniform8(-12.0f64..12.0),
        st in proptest::collection::vec((0.03f64..0.97, 0.03f64..0.97), 1..14),
        size in 3.0f64..12.0,
    ) {
        let face = make_face(curved, jit, 10.0);
        let welds = welds_at(&face, &st);
        let opts = MeshOptions { size: Some(size), method: Method::Constrained, ..Default::default() };
        let (mut results, _) = weldmap::shell::mesh_planned(&[&face], std::slice::from_ref(&welds), &opts);
        let (m, r) = results.remove(0).unwrap();
        let worst = m.quad_quality().iter().map(|q| q.scaled_jacobian).fold(f64::INFINITY, f64::min);
        prop_assert!(worst > 0.0, "inverted: {}", worst);
        // welds closer than the merge tolerance in both directions share a node, by design;
        // welds near a side are at their foot on it
        placement_rule(&face, &welds, &r, size).map_err(TestCaseError::fail)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(48)))]
    /// Welds anywhere on the face, however close to a side or to each other, alone or through
    /// a shell plan: every placed weld keeps the placement rule, and no element is inverted.
    #[test]
    fn welds_anywhere_keep_the_placement_rule(
        curved in any::<bool>(),
        jit in proptest::array::uniform8(-12.0f64..12.0),
        st in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 1..12),
        pairs in proptest::collection::vec((0usize..12, 0.05f64..3.0, 0.0f64..6.3), 0..4),
        size in 3.0f64..10.0,
        planned in any::<bool>(),
    ) {
        let face = make_face(curved, jit, 10.0);
        let mut welds = welds_at(&face, &st);
        // some welds get a close partner
        for (k, (i, d, a)) in pairs.iter().enumerate() {
            let base = welds[i % st.len()].point;
            let p = base + glam::DVec3::new(d * a.cos(), d * a.sin(), 0.0);
            let pr = weldmap::geom::project(face.surface.as_ref(), p, glam::DVec2::ZERO);
            welds.push(Weld { id: format!("C{k}"), point: pr.point, line: 100 + k, diameter: None });
        }
        let opts = MeshOptions { size: Some(size), method: Method::Constrained, skip_bad_welds: true, ..Default::default() };
        let (m, r) = if planned {
            let (mut res, _) = weldmap::shell::mesh_planned(&[&face], std::slice::from_ref(&welds), &opts);
            res.remove(0).unwrap()
        } else {
            mesh_face(&face, &welds, &opts).unwrap()
        };
        placement_rule(&face, &welds, &r, size).map_err(TestCaseError::fail)?;
        let worst = m.quad_quality().iter().map(|q| q.scaled_jacobian).fold(f64::INFINITY, f64::min);
        prop_assert!(worst > 0.0, "inverted: {}", worst);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(48)))]
    /// Constrained smoothing round dragged weld nodes: the face's min D is never lower than
    /// without it, every weld stays on its node, every node stays on the surface.
    #[test]
    fn smoothing_never_lowers_min_d_and_keeps_every_weld_on_its_node(
        curved in any::<bool>(),
        jit in proptest::array::uniform8(-12.0f64..12.0),
        st in proptest::collection::vec((0.05f64..0.95, 0.05f64..0.95), 2..14),
        size in 3.0f64..10.0,
    ) {
        let face = make_face(curved, jit, 10.0);
        let welds = welds_at(&face, &st);
        let opts = |smooth| MeshOptions { size: Some(size), method: Method::Constrained, smooth, ..Default::default() };
        let (m0, r0) = mesh_face(&face, &welds, &opts(0)).unwrap();
        let (m1, r1) = mesh_face(&face, &welds, &opts(20)).unwrap();
        let min_d = |m: &weldmap::QuadMesh| m.quad_quality().iter().map(|q| q.distortion).fold(f64::INFINITY, f64::min);
        prop_assert!(min_d(&m1) >= min_d(&m0) - 1e-12, "min D {} < {} unsmoothed", min_d(&m1), min_d(&m0));
        prop_assert!(min_d(&m1) > 0.0);
        for (a, b) in r0.welds.iter().zip(&r1.welds) {
            prop_assert_eq!(&a.id, &b.id);
            prop_assert!((a.node_distance - b.node_distance).abs() < 1e-9 * size, "weld {} moved off its node", a.id);
        }
        if let Some(s) = r1.smoothing {
            prop_assert!(s.min_distortion_after >= s.min_distortion_before - 1e-12);
        }
        for (p, uv) in m1.nodes.iter().zip(&m1.uv) {
            prop_assert!(face.surface.eval(*uv).distance(*p) < 1e-9 * size, "a node left the surface");
        }
    }
}

/// Welds on the face's corners (one, or several at one corner, as a weld list projected onto a
/// corner gives): the corner's node, no row of width zero beside it.
#[test]
fn welds_on_corners_take_the_corner_nodes() {
    for curved in [false, true] {
        let face = make_face(curved, [0.0; 8], 10.0);
        for st in [
            vec![(0.0, 0.0); 6],
            vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)],
        ] {
            let welds = welds_at(&face, &st);
            let opts = MeshOptions {
                size: Some(3.0),
                method: Method::Constrained,
                ..Default::default()
            };
            for planned in [false, true] {
                let (m, r) = if planned {
                    let (mut res, _) =
                        weldmap::shell::mesh_planned(&[&face], std::slice::from_ref(&welds), &opts);
                    res.remove(0).unwrap()
                } else {
                    mesh_face(&face, &welds, &opts).unwrap()
                };
                let worst = m
                    .quad_quality()
                    .iter()
                    .map(|q| q.scaled_jacobian)
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    worst > 0.9,
                    "curved {curved} planned {planned} {st:?}: scaled Jacobian {worst}"
                );
                assert!(
                    r.welds.iter().all(|w| w.node_distance <= 1e-6 * 3.0),
                    "{:?}",
                    r.welds
                );
            }
        }
    }
}
