//! Faces split into blocks (docs/method.md, "Blocks"): property tests on random rounded
//! rectangles (an O-grid) and rings (a strip of blocks between two loops) built with
//! truck-modeling: all quads, none inverted, conforming (every edge inside the face shared by
//! two quads, none doubled), boundary nodes on the boundary, every weld on a node.

mod common;

use glam::DVec3;
use proptest::prelude::*;
use truck_modeling::{builder, Point3, Wire};
use weldmap::model::Face;
use weldmap::welds::Weld;
use weldmap::{mesh_shell, MeshOptions, Method, ShellMesh};

/// A rounded rectangle centred at the origin, half sizes (a, b), corner radius r: 4 lines and
/// 4 quarter arcs, counter-clockwise.
fn rounded(a: f64, b: f64, r: f64) -> Wire {
    let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
    let c = std::f64::consts::FRAC_1_SQRT_2;
    // corners of the arcs, counter-clockwise from the bottom edge's start
    let pts = [
        p(-a + r, -b),
        p(a - r, -b),
        p(a, -b + r),
        p(a, b - r),
        p(a - r, b),
        p(-a + r, b),
        p(-a, b - r),
        p(-a, -b + r),
    ];
    let mids = [
        p(a - r + r * c, -b + r - r * c),
        p(a - r + r * c, b - r + r * c),
        p(-a + r - r * c, b - r + r * c),
        p(-a + r - r * c, -b + r - r * c),
    ];
    let v: Vec<_> = pts.iter().map(|&q| builder::vertex(q)).collect();
    (0..4)
        .flat_map(|k| {
            let line = builder::line(&v[2 * k], &v[2 * k + 1]);
            let arc = builder::circle_arc(&v[2 * k + 1], &v[(2 * k + 2) % 8], mids[k]);
            [line, arc]
        })
        .collect()
}

fn rounded_face(a: f64, b: f64, r: f64) -> Face {
    Face::from_truck(&builder::try_attach_plane(&[rounded(a, b, r)]).unwrap(), 0)
}

/// A flange: the rounded rectangle less a rounded rectangle `width` inside it.
fn ring_face(a: f64, b: f64, r: f64, width: f64) -> Face {
    let hole = rounded(a - width, b - width, (r - width).max(2.0)).inverse();
    Face::from_truck(
        &builder::try_attach_plane(&[rounded(a, b, r), hole]).unwrap(),
        0,
    )
}

/// A flange tab: a straight strip `len` long and `w` wide along y = 0, its long sides split at
/// `mid` × len, whose far end is a quarter arc of radius `w` tangent to the outer side
/// (centred on the inner side), as the end flanges of a hat section end.
fn tab_face(len: f64, w: f64, mid: f64) -> Face {
    let p = |x: f64, y: f64| builder::vertex(Point3::new(x, y, 0.0));
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let v = [
        p(0.0, 0.0),
        p(mid * len, 0.0),
        p(len, 0.0),
        p(len + w, 0.0),
        p(len, w),
        p(mid * len, w),
        p(0.0, w),
    ];
    let wire: Wire = vec![
        builder::line(&v[0], &v[1]),
        builder::line(&v[1], &v[2]),
        builder::line(&v[2], &v[3]),
        builder::circle_arc(&v[3], &v[4], Point3::new(len + w * c, w * c, 0.0)),
        builder::line(&v[4], &v[5]),
        builder::line(&v[5], &v[6]),
        builder::line(&v[6], &v[0]),
    ]
    .into();
    Face::from_truck(&builder::try_attach_plane(&[wire]).unwrap(), 0)
}

/// The smallest corner angle of any quad, in degrees.
fn min_angle(shell: &ShellMesh) -> f64 {
    let m = &shell.mesh;
    m.quads
        .iter()
        .flat_map(|q| {
            (0..4).map(move |k| {
                let (a, b, c) = (
                    m.nodes[q[(k + 3) % 4]],
                    m.nodes[q[k]],
                    m.nodes[q[(k + 1) % 4]],
                );
                (a - b).angle_between(c - b).to_degrees()
            })
        })
        .fold(180.0, f64::min)
}

/// Welds at points of the face (x, y fractions of the half sizes), numbered.
fn welds(pts: &[(f64, f64)]) -> Vec<Weld> {
    pts.iter()
        .enumerate()
        .map(|(k, &(x, y))| Weld {
            id: format!("B{k}"),
            point: DVec3::new(x, y, 0.0),
            line: k + 2,
            diameter: None,
        })
        .collect()
}

fn mesh(face: &Face, w: &[Weld], size: f64) -> ShellMesh {
    let opts = MeshOptions {
        size: Some(size),
        method: Method::Constrained,
        skip_bad_welds: true,
        ..Default::default()
    };
    mesh_shell(&[face], w, &opts).unwrap()
}

/// Distance from `p` to the face's boundary: its nearest point on any edge curve.
fn boundary_distance(face: &Face, p: DVec3) -> f64 {
    face.edges
        .iter()
        .filter_map(|e| {
            e.curve
                .nearest_param(p, None)
                .map(|t| e.curve.eval(t).distance(p))
        })
        .fold(f64::INFINITY, f64::min)
}

/// All quads, none inverted, conforming, boundary nodes on the boundary, welds on nodes.
fn check(face: &Face, w: &[Weld], shell: &ShellMesh, size: f64) -> Result<(), String> {
    let m = &shell.mesh;
    if !m.tris.is_empty() || m.quads.is_empty() {
        return Err(format!(
            "{} triangles, {} quads",
            m.tris.len(),
            m.quads.len()
        ));
    }
    let worst = m
        .quad_quality()
        .iter()
        .map(|q| q.scaled_jacobian)
        .fold(f64::INFINITY, f64::min);
    if worst <= 0.0 {
        return Err(format!("inverted element: scaled Jacobian {worst}"));
    }
    let edges = common::edge_uses(&m.quads);
    if let Some((e, n)) = edges.iter().find(|(_, &n)| n > 2) {
        return Err(format!("edge {e:?} in {n} quads"));
    }
    for v in common::one_quad_edge_nodes(&edges) {
        let d = boundary_distance(face, m.nodes[v]);
        if d > 1e-4 * size {
            return Err(format!(
                "node {v} of a one-quad edge is {d:.2e} inside the face: a crack"
            ));
        }
    }
    let placed: usize = shell.reports.iter().map(|r| r.welds.len()).sum();
    let skipped: usize = shell.reports.iter().map(|r| r.skipped_welds.len()).sum();
    if placed + skipped != w.len() || skipped > 0 {
        return Err(format!(
            "{placed} welds placed, {skipped} skipped of {}",
            w.len()
        ));
    }
    // a weld may share a line with a neighbour within the merge tolerance (0.5 × size)
    let far = shell.farthest_weld();
    if far > 0.5 * size {
        return Err(format!("a weld is {far:.3} from its node"));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(24)))]

    #[test]
    fn rounded_rectangles_mesh_as_o_grids(
        a in 40.0..150.0f64,
        aspect in 0.4..1.0f64,
        radius in 0.08..0.3f64,
        size in 4.0..10.0f64,
        spots in proptest::collection::vec((-0.85..0.85f64, -0.85..0.85f64), 0..6),
    ) {
        let b = a * aspect;
        let r = radius * b.min(a) * 2.0;
        // a ring of blocks needs room for an element across it: smaller faces keep one map
        let size = size.min(0.25 * b);
        let face = rounded_face(a, b, r);
        let w = welds(&spots.iter().map(|&(x, y)| (x * (a - r), y * (b - r))).collect::<Vec<_>>());
        let shell = mesh(&face, &w, size);
        prop_assert!(shell.reports.len() > 1, "not split: {} report(s)", shell.reports.len());
        if let Err(e) = check(&face, &w, &shell, size) {
            return Err(TestCaseError::fail(e));
        }
    }

    #[test]
    fn rings_mesh_as_strips_of_blocks(
        a in 60.0..150.0f64,
        aspect in 0.5..1.0f64,
        radius in 0.1..0.3f64,
        width in 12.0..30.0f64,
        size in 4.0..10.0f64,
        spots in proptest::collection::vec((0.0..1.0f64, 0.2..0.8f64), 0..6),
    ) {
        let b = a * aspect;
        let r = (radius * b * 2.0).max(width + 3.0);
        let face = ring_face(a, b, r, width);
        // welds across the flange's straight bottom and top runs, `across` of its width in
        let w = welds(&spots.iter().enumerate().map(|(k, &(x, across))| {
            let x = (x - 0.5) * 2.0 * (a - r);
            let y = b - across * width;
            (x, if k % 2 == 0 { y } else { -y })
        }).collect::<Vec<_>>());
        let shell = mesh(&face, &w, size);
        prop_assert!(shell.reports.len() >= 4, "not split: {} report(s)", shell.reports.len());
        if let Err(e) = check(&face, &w, &shell, size) {
            return Err(TestCaseError::fail(e));
        }
    }

    #[test]
    fn round_strip_ends_are_capped_with_three_blocks(
        len in 80.0..240.0f64,
        w in 12.0..30.0f64,
        mid in 0.3..0.7f64,
        size in 3.0..8.0f64,
        spots in proptest::collection::vec((0.05..0.95f64, 0.2..0.8f64), 0..4),
    ) {
        let face = tab_face(len, w, mid);
        let w_ = welds(&spots.iter().map(|&(x, y)| (x * len, y * w)).collect::<Vec<_>>());
        let shell = mesh(&face, &w_, size);
        // the cap's three blocks, and the rest: one block, or two when the strip is narrow
        // enough to be cut at its long sides' vertices
        prop_assert!(shell.reports.len() >= 4, "not capped: {} report(s)", shell.reports.len());
        if let Err(e) = check(&face, &w_, &shell, size) {
            return Err(TestCaseError::fail(e));
        }
        let worst = min_angle(&shell);
        prop_assert!(worst >= 30.0, "a corner of {worst:.1}°");
    }
}

/// The tab `tab_face(len, w, mid)` with welds at the fractions `spots` (along, across) meshed
/// at `size`: every check passes and no corner is sharper than 30°.
fn tab_meshed_well(len: f64, w: f64, mid: f64, size: f64, spots: &[(f64, f64)]) -> ShellMesh {
    let face = tab_face(len, w, mid);
    let w_ = welds(
        &spots
            .iter()
            .map(|&(x, y)| (x * len, y * w))
            .collect::<Vec<_>>(),
    );
    let shell = mesh(&face, &w_, size);
    if let Err(e) = check(&face, &w_, &shell, size) {
        panic!("{e}");
    }
    let worst = min_angle(&shell);
    assert!(worst >= 30.0, "a corner of {worst:.1}°");
    shell
}

/// Two welds 2.6 apart on a round-ended tab, which the shell plan merges onto one line across
/// the strip (a piece's end): they share one node, and no corner is sharper than 30°. The
/// faces had put each on its nearest line, 1 mm apart, and the line between them bent to 23°.
#[test]
fn welds_the_plan_merges_share_their_node() {
    let spots = [(0.8143, 0.4852), (0.7987, 0.5686)];
    let shell = tab_meshed_well(157.734, 12.0, 0.3, 6.756, &spots);
    let placed: Vec<_> = shell.reports.iter().flat_map(|r| &r.welds).collect();
    assert_eq!(placed.len(), 2);
    assert_eq!(placed[0].node, placed[1].node, "{placed:?}");
}

/// Three welds round the line where the strip meets its cap's blocks (a piece's end, 8.7 mm
/// across): two below it, one 2.3 mm above. Each had moved onto the end on its own, and the
/// line through the two nodes bent to 24°; an end now takes only welds within the merge
/// tolerance of one another, so the one above keeps a line of its own.
#[test]
fn welds_either_side_of_a_piece_end_do_not_all_move_onto_it() {
    let spots = [(0.18589, 0.55712), (0.14905, 0.38541), (0.17889, 0.32383)];
    tab_meshed_well(80.0, 19.76641723485542, 0.3, 5.087265732279079, &spots);
}

/// Two welds 1.25 mm apart by a piece's end (the strip's cut): one 0.6 mm from the cut takes
/// the side's exact fraction across the strip, the other's line was 0.12 mm from it, a row of
/// its own that thin, and a 23° corner. A merged soft point within half the merge tolerance
/// of such a fixed one now moves onto it.
#[test]
fn a_weld_line_beside_a_weld_on_a_side_joins_it() {
    let spots = [(0.352764, 0.640941), (0.363640, 0.634115), (0.377657, 0.2)];
    tab_meshed_well(114.563, 17.0353, 0.347406, 4.19731, &spots);
}

/// Regression (bug33398.step of OpenCASCADE's data, 422 faces: 95 s at size 4.1). A strip
/// bent round a corner cuts from its reflex corner into the middle of the fillet opposite, to
/// run on through the neighbour there. When no neighbour can carry it on (here a 3-sided
/// corner piece) the strip becomes strict: it may not cut its shared edges. The strip split
/// did not ask, cut the fillet again, and the split went round once per face of the shell and
/// then left every face unsplit. Now a strict strip keeps the fillet whole, and the other
/// faces keep their blocks.
#[test]
fn a_strip_cut_no_neighbour_carries_leaves_the_other_faces_their_blocks() {
    let v = |x: f64, y: f64| builder::vertex(Point3::new(x, y, 0.0));
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let arc_mid = Point3::new(62.0 + 2.0 * c, 2.0 - 2.0 * c, 0.0);
    // the bent strip, 4 wide: outer side along y = 0, a fillet of radius 2, up x = 64; inner
    // side with its reflex corner at (60, 4) facing the fillet
    let s = [
        v(0.0, 0.0),
        v(62.0, 0.0),
        v(64.0, 2.0),
        v(64.0, 60.0),
        v(60.0, 60.0),
        v(60.0, 4.0),
        v(0.0, 4.0),
    ];
    let fillet = builder::circle_arc(&s[1], &s[2], arc_mid);
    let wire: Wire = vec![
        builder::line(&s[0], &s[1]),
        fillet.clone(),
        builder::line(&s[2], &s[3]),
        builder::line(&s[3], &s[4]),
        builder::line(&s[4], &s[5]),
        builder::line(&s[5], &s[6]),
        builder::line(&s[6], &s[0]),
    ]
    .into();
    let strip = Face::from_truck(&builder::try_attach_plane(&[wire]).unwrap(), 0);
    // outside the fillet, a 3-sided corner piece sharing it
    let corner = v(64.0, 0.0);
    let piece: Wire = vec![
        fillet.inverse(),
        builder::line(&s[1], &corner),
        builder::line(&corner, &s[2]),
    ]
    .into();
    let piece = Face::from_truck(&builder::try_attach_plane(&[piece]).unwrap(), 1);
    // and, apart, a rounded plate that an O-grid splits
    let plate = builder::try_attach_plane(&[rounded(150.0, 100.0, 40.0)]).unwrap();
    let plate = builder::translated(&plate, truck_modeling::Vector3::new(0.0, 500.0, 0.0));
    let plate = Face::from_truck(&plate, 2);
    let size = Some(10.0);
    let lone = weldmap::blocks::split_faces(&[&plate], size).len();
    assert!(lone >= 5, "the plate alone: {lone} blocks");
    let split = weldmap::blocks::split_faces(&[&strip, &piece, &plate], size);
    let of = |i: usize| split.iter().filter(|f| f.index == i).count();
    assert_eq!(split.len() - of(0) - of(1), lone, "the plate's blocks");
    assert_eq!(of(1), 1, "the corner piece is not cut");
    // and the strip puts no vertex inside the fillet it shares
    for f in split.iter().filter(|f| f.index == 0) {
        for p in &f.vertices {
            let new = !strip.vertices.iter().any(|q| q.distance(*p) < 1e-9);
            let on_fillet = (p.distance(DVec3::new(62.0, 2.0, 0.0)) - 2.0).abs() < 1e-6;
            assert!(
                !(new && on_fillet),
                "a vertex cut into the shared fillet: {p:?}"
            );
        }
    }
}
