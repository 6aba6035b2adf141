//! Property tests over random flat panels (`weldmap::panels`: quadrilateral, rounded, door-like,
//! L and T outlines, 0–4 round, slot and rounded-rectangle holes, welds anywhere) meshed with
//! the defaults: quads only, no two nodes at one place, no edge in three elements, no edge under
//! 0.05 × size, every weld reported, element counts that follow the size; a face that cannot
//! be meshed is a named error, never a panic.
//!
//! What does not yet hold everywhere (issue #29) is measured per outline kind by `cargo run
//! --release --example panel_stats`: faces left unmeshed, the share failing the quality
//! limits, the smallest angle, panels with an inverted quad, welds beyond the placement rule.

mod common;

use proptest::prelude::*;
use weldmap::mesh::invariants::{check, short_cad_edges};
use weldmap::panels::{panel, Outline, Panel};
use weldmap::{mesh_shell, MeshOptions, Method};

/// The defaults at the panel's size, constrained.
fn options(p: &Panel) -> MeshOptions {
    MeshOptions {
        size: Some(p.size),
        method: Method::Constrained,
        ..Default::default()
    }
}

/// The panel meshed with its welds and the defaults.
fn meshed(p: &Panel) -> weldmap::ShellMesh {
    mesh_shell(&[&p.face], &p.welds, &options(p)).expect("the panel meshes")
}

fn assert_panel(p: &Panel) {
    // a face the fill cannot take, or a weld it cannot place, is a named error, never a panic
    let s = match mesh_shell(&[&p.face], &p.welds, &options(p)) {
        Ok(s) => s,
        Err(e @ (weldmap::Error::Unmappable { .. } | weldmap::Error::Weld { .. })) => {
            assert!(e.to_string().starts_with("face 0"), "{p:?}: {e}");
            return;
        }
        Err(e) => panic!("{p:?}: {e}"),
    };
    let m = &s.mesh;
    for e in &s.failed {
        assert!(matches!(e, weldmap::Error::Unmappable { .. }), "{p:?}: {e}");
    }
    assert!(m.tris.is_empty(), "{p:?}: {} triangles", m.tris.len());
    let rule = short_cad_edges([&p.face], p.size);
    let d = check(m, p.size, &rule);
    assert_eq!(
        (d.duplicate_nodes, d.overused_edges, d.short_edges),
        (0, 0, 0),
        "{p:?}: {d}"
    );
    // every weld of a meshed face placed and reported
    if s.failed.is_empty() {
        let placed: usize = s.reports.iter().map(|r| r.welds.len()).sum();
        assert_eq!(placed, p.welds.len(), "{p:?}: welds reported");
    }
    // as many quads as the size asks for: finer round holes and welds, never a runaway
    let area = common::quad_area(m);
    let expect = area / (p.size * p.size);
    let n = m.quads.len() as f64;
    assert!(
        (0.5 * expect..=4.0 * expect).contains(&n),
        "{p:?}: {n} quads for {expect:.0} of size² in {area:.0}"
    );
}

/// The outline kinds the invariants hold on today. Door-like, L and T outlines still break
/// them (issue #29: a collapsed washer block, counts coarser than the size on a single map,
/// rows turned over in their O-grids); `panel_stats` measures them until they join. L and T
/// now pass 300 cases at CI's seed and their first forty, but not every seed: at seed 7 the
/// map's washer round the round hole of L panel 5380860167729986270 (size 8, eight rings)
/// has two edges of 0.35–0.40 by its box corner.
const HOLDING: [Outline; 2] = [Outline::Quad, Outline::Rounded];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(100)))]

    #[test]
    fn random_panels_mesh_soundly(seed in any::<u64>(), kind in 0..HOLDING.len()) {
        assert_panel(&panel(seed, Some(HOLDING[kind])));
    }
}

#[test]
fn the_first_forty_of_each_holding_kind_mesh_soundly() {
    for outline in HOLDING {
        for seed in 0..40 {
            assert_panel(&panel(seed, Some(outline)));
        }
    }
}

/// Named regression (issue #29): a hole's washer ring turns round a sharp corner (a node of
/// its loop over 225° on the face's side) in three ring nodes, and the middle one must be a
/// coarse node of the fill's triangulation. On a middle it bulged into its coarse cell and
/// turned the cell's quads over: these rounded panels had two inverted quads each. Now their
/// washers are kept (a fill that still turned a quad over would be made again without rings,
/// and report none) and nothing is turned over.
#[test]
fn washers_turn_round_sharp_corners_on_coarse_nodes() {
    for seed in [6, 16, 26, 38] {
        let p = panel(seed, Some(Outline::Rounded));
        let s = meshed(&p);
        let rule = short_cad_edges([&p.face], p.size);
        let d = check(&s.mesh, p.size, &rule);
        assert_eq!(d.inverted, 0, "{p:?}: {d}");
        let washers = s.reports.iter().flat_map(|r| &r.washers).count();
        assert!(washers >= 2, "{p:?}: {washers} washers");
    }
}

/// Named regression (issue #29): the door-like outlines whose blocks failed one element in
/// twenty. Door panel 4 (five corners, three holes) took an O-grid, whose four ring blocks
/// left one corner inside a ring block (its elements stretched across the corner): 4.8 %
/// failing. Door panel 17 (seven corners) took the polygon O-grid, whose inner quads meet at
/// the centre at under 45° where the heptagon is uneven: 4.7 %. An O-grid now needs four
/// corners and the polygon's inner quads every corner within 50–130°, else the face is filled.
#[test]
fn door_outlines_keep_their_corners_out_of_ring_blocks() {
    for seed in [4, 17] {
        let p = panel(seed, Some(Outline::Door));
        let s = meshed(&p);
        let elems = s.mesh.quads.len() + s.mesh.tris.len();
        let failing = s.summary.failing_any as f64 / elems as f64;
        assert!(failing <= 0.01, "{p:?}: {:.2} % failing", 100.0 * failing);
        assert!(s.mesh.tris.is_empty(), "{p:?}: triangles");
    }
}

/// Named regression (issue #29): a weld 1.3 mm (0.22 × size) from a sharp corner of a
/// rounded-rectangle hole, inside its washer (quadrilateral panel 4). It took the ring node
/// nearest it, which moved onto it and squeezed the quads between it and the hole: two were
/// turned over. A weld within a quarter of the size of a hole node now takes that node where
/// it lies, reported on-boundary, as the fills and the 3-sided faces place such welds.
#[test]
fn a_weld_beside_a_hole_takes_the_holes_node() {
    let p = panel(4, Some(Outline::Quad));
    let s = meshed(&p);
    let rule = short_cad_edges([&p.face], p.size);
    let d = check(&s.mesh, p.size, &rule);
    assert_eq!(d.inverted, 0, "{p:?}: {d}");
    let on_edge: Vec<_> = s
        .reports
        .iter()
        .flat_map(|r| &r.welds)
        .filter(|w| w.placement == weldmap::report::Placement::OnBoundary)
        .collect();
    assert!(!on_edge.is_empty(), "{p:?}: no weld on the hole's edge");
    for w in on_edge {
        assert!(
            w.node_distance <= 0.25 * p.size,
            "{p:?}: {} at {}",
            w.id,
            w.node_distance
        );
    }
}

/// Named regression (issue #29): a weld 0.86 mm (0.14 × size) from the straight edge of a
/// filled face (rounded panel 29), halfway between two of the edge's nodes (3 mm from
/// either). Nearer than a quarter of the size to no node, it got a node of its own beside the
/// boundary, and the quads between were slivers with corners of 16°. The nearer node of the
/// edge under it now slides onto its foot (the edge is the face's own), and the weld takes it.
#[test]
fn a_weld_beside_a_filled_faces_edge_takes_a_node_at_its_foot() {
    let p = panel(29, Some(Outline::Rounded));
    let s = meshed(&p);
    let min_angle = s
        .summary
        .metrics
        .iter()
        .find(|(k, _)| *k == "min_angle_deg")
        .map(|(_, m)| m.min)
        .unwrap();
    assert!(min_angle >= 30.0, "{p:?}: a corner of {min_angle:.1}°");
    let w = s
        .reports
        .iter()
        .flat_map(|r| &r.welds)
        .find(|w| w.id == "W1")
        .expect("W1 placed");
    assert_eq!(w.placement, weldmap::report::Placement::OnBoundary, "{p:?}");
    assert!(
        w.node_distance <= 0.25 * p.size,
        "{p:?}: {}",
        w.node_distance
    );
}
