//! The stamped-panel fixtures (issue #19) meshed as a shell at sizes 5 and 8: quads only,
//! conforming (no edge in more than two quads; an edge of one quad lies on a free CAD edge),
//! every weld on a node, element centres within 0.1 × size of their face's surface, and the
//! share of elements failing the default limits. `scripts/panels.py` measures the same with
//! OpenCASCADE and puts gmsh's quad-dominant meshes beside them.

mod common;

use std::collections::HashMap;
use weldmap::geom::project;
use weldmap::model::Face;
use weldmap::ShellMesh;

fn run(name: &str, size: f64) -> (Vec<Face>, usize, ShellMesh) {
    let (faces, w, shell) = common::mesh_fixture(name, size);
    (faces, w.len(), shell)
}

fn check(name: &str, size: f64, max_failing: f64) {
    check_with(name, size, max_failing, 0.9);
}

/// [`check`], with at least `on_node` of the welds on nodes of their own (the others on a
/// block side's node within the edge tolerance, or merged).
fn check_with(name: &str, size: f64, max_failing: f64, on_node: f64) {
    let (faces, n_welds, shell) = run(name, size);
    let m = &shell.mesh;
    assert!(shell.failed.is_empty(), "{name}: {:?}", shell.failed);
    assert!(m.tris.is_empty(), "{name}: {} triangles", m.tris.len());
    // conforming: no edge in three quads, and an edge of one quad only on a free CAD edge
    let edges = common::edge_uses(&m.quads);
    assert!(
        edges.values().all(|&n| n <= 2),
        "{name}: an edge in 3 quads"
    );
    for v in common::one_quad_edge_nodes(&edges) {
        let d = common::free_edge_distance(&faces, m.nodes[v]);
        assert!(d <= 1e-3 * size, "{name} size {size}: node {v} of a one-quad edge is {d:.2e} off the free edges (a crack)");
    }
    // every weld on a node: its own, or the node on a block side within the edge tolerance
    // (0.25 × size; reported on-boundary), or a merged one within the merge tolerance
    let placements = shell.placements();
    assert_eq!(placements.skipped, 0, "{name}: skipped welds");
    assert_eq!(
        shell.reports.iter().map(|r| r.welds.len()).sum::<usize>(),
        n_welds
    );
    for w in shell.reports.iter().flat_map(|r| &r.welds) {
        let reach = match w.placement {
            weldmap::report::Placement::OnNode => 1e-9 * size,
            weldmap::report::Placement::OnBoundary => 0.25 * size,
            _ => 0.5 * size,
        };
        assert!(
            w.node_distance <= reach,
            "{name}: weld {} {:.3} from its node ({:?})",
            w.id,
            w.node_distance,
            w.placement
        );
    }
    assert!(
        placements.on_node as f64 >= on_node * n_welds as f64,
        "{name}: {placements:?}"
    );
    // element centres on the surface of their face, within 0.1 × size
    let by_index: HashMap<usize, &Face> = faces.iter().map(|f| (f.index, f)).collect();
    let mut worst: f64 = 0.0;
    for b in &m.blocks {
        let surf = by_index[&b.face].surface.as_ref();
        for q in &m.quads[b.quads.clone()] {
            let c = q.iter().map(|&k| m.nodes[k]).sum::<glam::DVec3>() * 0.25;
            let hint = surf.global_nearest(c).unwrap_or(m.uv[q[0]]);
            let pr = project(surf, c, hint);
            worst = worst.max(pr.distance);
        }
    }
    assert!(
        worst <= 0.1 * size,
        "{name} size {size}: an element centre {worst:.3} off its surface"
    );
    // no corner below 30° (gmsh's quad-dominant meshes of the same panels reach 17°)
    let angle = m
        .quads
        .iter()
        .flat_map(|q| {
            (0..4).map(move |k| {
                let [a, b, c] = [q[(k + 3) % 4], q[k], q[(k + 1) % 4]].map(|i| m.nodes[i]);
                (a - b).angle_between(c - b).to_degrees()
            })
        })
        .fold(180.0, f64::min);
    assert!(angle >= 30.0, "{name} size {size}: a corner of {angle:.1}°");
    let share = shell.summary.failing_any as f64 / shell.summary.elements as f64;
    assert!(
        share <= max_failing,
        "{name} size {size}: {} of {} elements ({:.2} %) fail the default limits",
        shell.summary.failing_any,
        shell.summary.elements,
        100.0 * share
    );
}

#[test]
fn the_stamped_pan_meshes_well_at_both_sizes() {
    check("stamped_pan", 5.0, 0.01);
    check("stamped_pan", 8.0, 0.01);
}

#[test]
fn the_rounded_plate_is_an_o_grid_that_meshes_well() {
    check("rounded_plate", 5.0, 0.01);
    check("rounded_plate", 8.0, 0.01);
}

/// The end flanges are strips cut into blocks; their ends are quarter arcs tangent to the outer
/// side, each capped with three blocks (without the caps a block corner sat at 180°: 1.4 % of
/// elements failed at size 8 and the smallest angle was 14°).
#[test]
fn the_hat_with_end_flanges_meshes_well_at_both_sizes() {
    check("hat_end_flanges", 5.0, 0.01);
    check("hat_end_flanges", 8.0, 0.01);
}

#[test]
fn the_pan_with_a_rim_flange_meshes_well_at_both_sizes() {
    check("pan_flange", 5.0, 0.01);
    check("pan_flange", 8.0, 0.01);
}

/// Regression: below size 4.3 the pan's rounded-triangle corner blends took a ring of three
/// blocks whose cuts ran on through every neighbour (1133 blocks, 31 % of the quads failing,
/// inverted ones among them, 12 faces not meshed at size 4). A rounded triangle is the
/// tri-primitive's now. (At 3.5 an element centre of the pan is 0.12 × size off its surface,
/// over the 0.1 the chord rule aims at: left open in issue #29.)
#[test]
fn the_pan_with_a_rim_flange_meshes_well_below_its_blend_depth() {
    for size in [4.2, 4.0] {
        check("pan_flange", size, 0.01);
    }
}

/// Regression (random pan 18 of `scripts/random_pans.py`, a near-square pan): the bottom's
/// rounded rectangle of lines and arcs has several equally good corner sets for its O-grid,
/// and the one taken, [2, 4, 6, 7], cut one arc twice, 6e-5 apart. The sliver block between
/// the two cuts carried its rows round the pan: 17 % of the elements failed, 20 nodes were
/// doubled and 8 edges were in three quads. The O-grid now takes the first equal set whose
/// cuts are apart.
#[test]
fn a_near_square_pan_cuts_each_corner_once() {
    // its welds were drawn at random: 2 of 17 lie within the edge tolerance of a block side
    check_with("random_pan_18", 8.0, 0.01, 0.8);
}

/// Regression (random pan 21 of `scripts/random_pans.py`): the bottom with its hole is
/// filled, and every edge of its outer loop is a neighbour's (mapped walls and fillets, filled
/// corner blends), 253 nodes in all; no all-quad fill closes an odd loop, so the face was not
/// meshed. The plan now gives one mapped neighbour's chain one more element.
#[test]
fn a_filled_face_inside_meshed_neighbours_gets_an_even_loop() {
    let size = 5.0;
    let (faces, _, shell) = run("random_pan_21", size);
    let m = &shell.mesh;
    assert!(shell.failed.is_empty(), "{:?}", shell.failed);
    assert!(m.tris.is_empty(), "{} triangles", m.tris.len());
    let edges = common::edge_uses(&m.quads);
    assert!(edges.values().all(|&n| n <= 2), "an edge in 3 quads");
    // (one corner of this pan is not conforming yet, and is not this test's: the bottom's arc
    // there runs 0.04 mm past the blend's, to a second vertex, so the two fills divide it
    // apart; issue #29)
    let bottom = faces
        .iter()
        .find(|f| f.loops.len() == 2)
        .expect("the holed bottom");
    let rep = shell
        .reports
        .iter()
        .find(|r| r.face == bottom.index)
        .expect("its report");
    assert_eq!(rep.layout, Some(weldmap::report::FaceLayout::QuadFill));
}

/// Regression (random pan 35 of `scripts/random_pans.py`): the bottom's corner arcs are 3.9
/// long at size 8, too short for an O-grid's cut (its pieces would run as thin rows through
/// the inner block), and the map took four of its eight smooth vertices as corners: 8 % of the
/// elements failed, 13° corners. A map no longer takes a corner over 150° where the loop has
/// other vertices; the bottom is filled.
#[test]
fn a_pan_with_short_corner_arcs_fills_its_bottom() {
    check_with("random_pan_35", 8.0, 0.01, 0.8);
}
