//! The walking skeleton's promises on every fixture in models/.

mod common;
use common::*;
use glam::DVec3;
use weldmap::geom::project;
use weldmap::sides::{analyse, Sides};
use weldmap::Method;

fn face_size(f: &weldmap::model::Face) -> f64 {
    analyse(f, None).size
}

#[test]
fn every_node_lies_on_the_surface() {
    for name in MAPPABLE {
        let (f, m, _) = mesh(name, 5.0, Method::Plain);
        let tol = 1e-6 * face_size(&f);
        for (k, p) in m.nodes.iter().enumerate() {
            let pr = project(f.surface.as_ref(), *p, m.uv[k]);
            assert!(
                pr.distance <= tol,
                "{name}: node {k} is {:.3e} off the surface",
                pr.distance
            );
        }
    }
}

#[test]
fn boundary_nodes_lie_on_the_boundary_curves() {
    for name in MAPPABLE {
        let (f, m, _) = mesh(name, 5.0, Method::Plain);
        let tol = 1e-6 * face_size(&f);
        let interior: std::collections::HashSet<usize> =
            m.free_interior_nodes().into_iter().collect();
        let mut checked = 0;
        for (k, p) in m.nodes.iter().enumerate() {
            if interior.contains(&k) {
                continue;
            }
            // the full cylinder's seam is not a mesh boundary; every other boundary node is
            let d = f
                .edges
                .iter()
                .map(|e| {
                    let t = e.curve.nearest_param(*p, None).unwrap();
                    e.curve.eval(t).distance(*p)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= tol,
                "{name}: boundary node {k} is {d:.3e} from every edge"
            );
            checked += 1;
        }
        assert!(checked > 0, "{name}: no boundary node");
    }
}

#[test]
fn no_quad_is_inverted_and_counts_are_structured() {
    for name in MAPPABLE {
        let (f, m, r) = mesh(name, 5.0, Method::Plain);
        let q = m.quad_quality();
        let worst = q
            .iter()
            .map(|x| x.scaled_jacobian)
            .fold(f64::INFINITY, f64::min);
        assert!(
            worst > 0.0,
            "{name}: inverted quad (scaled Jacobian {worst})"
        );
        // winding agrees with the outward normal
        for (k, quad) in m.quads.iter().enumerate() {
            let [a, b, c, d] = quad.map(|i| m.nodes[i]);
            let n = (c - a).cross(d - b);
            let out: DVec3 = quad.iter().map(|&i| m.normals[i]).sum();
            assert!(
                n.dot(out) > 0.0,
                "{name}: quad {k} is wound against the outward normal"
            );
        }
        match analyse(&f, None).sides.unwrap() {
            Sides::Four { .. } => {
                let (mm, nn) = (r.counts[0], r.counts[1]);
                assert_eq!(m.quads.len(), mm * nn, "{name}");
                let expect = if *name == "full_cylinder" {
                    mm * (nn + 1)
                } else {
                    (mm + 1) * (nn + 1)
                };
                assert_eq!(m.nodes.len(), expect, "{name}");
            }
            Sides::Three { .. } => {
                let c = &r.counts;
                assert!(c.iter().all(|x| x % 2 == 0), "{name}: odd side count {c:?}");
            }
        }
    }
}

#[test]
fn seam_nodes_are_shared_on_the_full_cylinder() {
    let (_, m, r) = mesh("full_cylinder", 5.0, Method::Plain);
    let (mm, nn) = (r.counts[0], r.counts[1]);
    // a closed tube: every node is used by quads on both sides, and no two nodes coincide
    assert_eq!(m.nodes.len(), mm * (nn + 1));
    for i in 0..m.nodes.len() {
        for j in 0..i {
            assert!(
                m.nodes[i].distance(m.nodes[j]) > 1e-6,
                "nodes {i} and {j} coincide"
            );
        }
    }
    // the boundary is only the two circles
    let interior = m.free_interior_nodes().len();
    assert_eq!(m.nodes.len() - interior, 2 * mm);
}

#[test]
fn mesh_area_matches_opencascade_at_a_fine_size() {
    for name in MAPPABLE {
        let (_, m, _) = mesh(name, 1.0, Method::Plain);
        let (a, occ) = (m.area(), occ_area(name));
        let rel = (a - occ).abs() / occ;
        assert!(
            rel < 0.01,
            "{name}: mesh area {a:.3} vs OpenCASCADE {occ:.3} ({:.3}%)",
            rel * 100.0
        );
    }
}

#[test]
fn six_edge_face_picks_the_four_real_corners() {
    let f = face("six_edges");
    let an = analyse(&f, None);
    let Sides::Four { corners, .. } = an.sides.unwrap() else {
        panic!("not four sides")
    };
    let mut c = corners.to_vec();
    c.sort_unstable();
    // loop vertices 1 and 4 are the nearly straight ones (173° and 175°)
    let pts: Vec<DVec3> = c
        .iter()
        .map(|&k| an.outer.pts[an.outer.vertex_at[k]].p)
        .collect();
    for p in &pts {
        let corner = [(0.0, 0.0), (120.0, 0.0), (120.0, 70.0), (0.0, 70.0)]
            .iter()
            .any(|&(x, y)| (p.x - x).abs() < 1e-6 && (p.y - y).abs() < 1e-6);
        assert!(corner, "picked {p:?}, not a real corner");
    }
}

#[test]
fn plate_with_hole_gets_a_washer_of_two_rings_or_more() {
    let f = face("plate_with_hole");
    for size in [2.5, 5.0, 10.0] {
        let opts = weldmap::MeshOptions {
            size: Some(size),
            ..Default::default()
        };
        let (m, r) = weldmap::mesh_face(&f, &[], &opts).unwrap();
        assert!(m.tris.is_empty() && !m.quads.is_empty());
        assert_eq!(r.quality.failing_any, 0, "size {size}");
        // nodes on the hole (radius 10 at the origin), and rings of quads round it: walking
        // out from the hole along quad edges, two steps stay within the washer's box
        let on_hole: Vec<usize> = (0..m.nodes.len())
            .filter(|&k| (m.nodes[k].truncate().length() - 10.0).abs() < 1e-6)
            .collect();
        assert!(
            on_hole.len() >= 8,
            "size {size}: {} nodes on the hole",
            on_hole.len()
        );
        let mut ring: std::collections::HashSet<usize> = on_hole.iter().copied().collect();
        for _ in 0..2 {
            let next: Vec<usize> = m
                .quads
                .iter()
                .filter(|q| q.iter().any(|v| ring.contains(v)))
                .flatten()
                .copied()
                .collect();
            let before = ring.len();
            ring.extend(next);
            assert!(
                ring.len() > before,
                "size {size}: no ring of quads round the hole"
            );
        }
        // the area is the plate's less the hole's polygon
        let want = 100.0 * 80.0 - std::f64::consts::PI * 100.0;
        assert!(
            (m.area() - want).abs() < 0.01 * want,
            "size {size}: area {}",
            m.area()
        );
    }
}

#[test]
fn twin_holes_is_refused_by_name() {
    let f = face("twin_holes");
    let e = weldmap::mesh_face(
        &f,
        &[],
        &weldmap::MeshOptions {
            size: Some(5.0),
            ..Default::default()
        },
    )
    .err()
    .unwrap();
    assert_eq!(e.to_string(), "face 0 (STEP #17): 2 hole(s), no washer layout: holes 1 and 2 are too near each other for a washer each");
    assert_eq!(e.exit_code(), 3);
}

#[test]
fn three_sided_face_has_true_quads_only() {
    let (f, m, r) = mesh("three_sided", 5.0, Method::Plain);
    assert_eq!(r.sides, 3);
    let tol = 1e-6 * face_size(&f);
    for q in &m.quads {
        for k in 0..4 {
            let l = m.nodes[q[k]].distance(m.nodes[q[(k + 1) % 4]]);
            assert!(l > tol, "edge of length {l:.3e}");
        }
    }
    let c = &r.counts;
    // three patches: sum of (c_{k-1}·c_k) quads
    let s: Vec<usize> = (0..3)
        .map(|k| (c[(k + 2) % 3] + c[(k + 1) % 3] - c[k]) / 2)
        .collect();
    let quads: usize = (0..3).map(|k| s[(k + 2) % 3] * s[k]).sum();
    assert_eq!(m.quads.len(), quads);
}

#[test]
fn obj_reads_back_with_tobj() {
    for name in MAPPABLE {
        let (_, m, _) = mesh(name, 5.0, Method::Constrained);
        let mut buf = Vec::new();
        weldmap::export::obj::write(&m, &Default::default(), &mut buf).unwrap();
        let (models, _) = tobj::load_obj_buf(
            &mut std::io::Cursor::new(&buf),
            &tobj::LoadOptions {
                triangulate: false,
                single_index: false,
                ..Default::default()
            },
            |_| Err(tobj::LoadError::OpenFileFailed),
        )
        .unwrap();
        assert_eq!(models.len(), m.blocks.len(), "{name}");
        let mesh0 = &models[0].mesh;
        assert_eq!(mesh0.positions.len(), 3 * m.nodes.len(), "{name}");
        assert_eq!(mesh0.normals.len(), 3 * m.nodes.len(), "{name}");
        assert_eq!(
            mesh0.normal_indices, mesh0.indices,
            "{name}: normal k belongs to node k"
        );
        assert!(
            mesh0.face_arities.iter().all(|&a| a == 4),
            "{name}: non-quad face"
        );
        assert_eq!(mesh0.face_arities.len(), m.quads.len(), "{name}");
        // tobj re-indexes each object's vertices in order of first use: compare through it
        let pos = |i: u32| {
            let i = i as usize;
            DVec3::new(
                mesh0.positions[3 * i] as f64,
                mesh0.positions[3 * i + 1] as f64,
                mesh0.positions[3 * i + 2] as f64,
            )
        };
        let mut back = vec![usize::MAX; m.nodes.len()];
        for (k, q) in m.quads.iter().enumerate() {
            for c in 0..4 {
                let ti = mesh0.indices[4 * k + c];
                let p = m.nodes[q[c]];
                assert!(
                    pos(ti).distance(p) <= 1e-4 * (1.0 + p.length()),
                    "{name}: quad {k} corner {c}"
                );
                assert!(
                    back[q[c]] == usize::MAX || back[q[c]] == ti as usize,
                    "{name}: node {} read as two vertices",
                    q[c]
                );
                back[q[c]] = ti as usize;
            }
        }
    }
}
