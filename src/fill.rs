//! `--fallback tri`: a face that cannot be mapped (a hole, no four corners) is filled with
//! triangles, a constrained Delaunay triangulation refined to the element size (spade, the
//! triangulator truck-meshalgo uses). Its boundary conforms to the meshed neighbours: on an
//! edge they meshed, the nodes are theirs; elsewhere the edge is divided evenly by arc length,
//! the same from either side, so two filled neighbours agree too. Welds become vertices.

use crate::error::{Error, Result};
use crate::geom::{project, FaceSurface};
use crate::mesh::{Block, QuadMesh, WeldNode};
use crate::model::Face;
use crate::param::{sample_loops, unwrap_near, Chain};
use crate::pipeline::{FaceReport, SkippedWeld, WeldReport};
use crate::welds::Weld;
use glam::{DMat2, DVec2, DVec3};
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

/// One boundary node of the filled face.
#[derive(Clone, Copy)]
struct Node {
    uv: DVec2,
    p: DVec3,
}

/// Where `p` lies on `chain`, as an arc fraction, when it is within `tol` of it.
fn on_chain(chain: &Chain, surf: &dyn FaceSurface, face: &Face, p: DVec3, tol: f64) -> Option<f64> {
    let (lo, hi) = chain.pts.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.p), hi.max(b.p)),
    );
    // samples are 1/192 of an edge apart: a curved edge bulges past their box by far less
    let pad = tol + 0.01 * (hi - lo).length();
    if p.cmplt(lo - pad).any() || p.cmpgt(hi + pad).any() {
        return None;
    }
    let f = chain.nearest_fraction(p);
    let (_, q) = chain.exact_at(f, surf, Some(face));
    (q.distance(p) <= tol).then_some(f)
}

/// The nodes along one CAD edge (a loop chain), start included, end excluded.
fn edge_nodes(
    chain: &Chain,
    surf: &dyn FaceSurface,
    face: &Face,
    fixed: &[[DVec3; 2]],
    size: f64,
    closed: bool,
    tol: f64,
) -> Vec<Node> {
    // nodes of neighbours' boundary segments lying along this edge
    let mut taken: Vec<(f64, DVec3)> = Vec::new();
    for seg in fixed {
        let (Some(a), Some(b)) = (
            on_chain(chain, surf, face, seg[0], tol),
            on_chain(chain, surf, face, seg[1], tol),
        ) else {
            continue;
        };
        taken.push((a, seg[0]));
        taken.push((b, seg[1]));
    }
    let at = |f: f64| {
        let (uv, p) = chain.exact_at(f, surf, Some(face));
        Node { uv, p }
    };
    if taken.is_empty() {
        // nobody meshed this edge: divide it evenly, the same from either side
        let min = if closed { 3 } else { 1 };
        let n = ((chain.length() / size).round() as usize).max(min);
        return (0..n).map(|k| at(k as f64 / n as f64)).collect();
    }
    taken.sort_by(|a, b| a.0.total_cmp(&b.0));
    taken.dedup_by(|a, b| a.1.distance(b.1) <= tol);
    let mut out = vec![at(0.0)];
    for (f, p) in taken {
        if p.distance(out[0].p) <= tol || p.distance(at(1.0).p) <= tol {
            continue;
        }
        let hint = chain.uv_at(f);
        let pr = project(surf, p, hint);
        out.push(Node {
            uv: unwrap_near(surf, pr.uv, hint),
            p,
        });
    }
    out
}

/// Keep the items whose flag is set, in order.
fn keep<T>(v: &mut Vec<T>, flags: &[bool]) {
    let mut i = 0;
    v.retain(|_| {
        i += 1;
        flags[i - 1]
    });
}

/// The result of filling one face.
pub struct Fill {
    pub mesh: QuadMesh,
    pub report: FaceReport,
}

/// Fill `face` with triangles of about `size`. `fixed`: boundary segments of the faces already
/// meshed, whose nodes the fill must reuse where it meets them. Welds given to this face become
/// vertices (or are skipped with a reason when `skip_bad` is set).
#[allow(clippy::too_many_arguments)]
pub fn fill_face(
    face: &Face,
    welds: &[Weld],
    size: f64,
    fixed: &[[DVec3; 2]],
    weld_tol: f64,
    skip_bad: bool,
    max_nodes: usize,
    why: &str,
) -> Result<Fill> {
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let err = |what: String| Error::Unmappable {
        face: face.label(),
        what: format!("{why}; {what}"),
    };
    let loops = sample_loops(face);
    if loops.is_empty() || loops.iter().any(|l| l.pts.len() < 2) {
        return Err(err("no boundary to triangulate".into()));
    }
    if loops.iter().any(|l| !l.closes) {
        return Err(err(
            "a boundary loop does not close in (u,v) (it winds round a periodic surface): cannot triangulate".into(),
        ));
    }
    let (lo, hi) = loops.iter().flat_map(|l| l.pts.iter()).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.p), hi.max(b.p)),
    );
    let face_size = (hi - lo).length();
    let tol = 1e-6 * face_size.max(f64::MIN_POSITIVE);

    // boundary nodes, loop by loop, each edge divided as its neighbour did
    let mut nodes: Vec<Node> = Vec::new();
    let mut constraints: Vec<[usize; 2]> = Vec::new();
    for lp in &loops {
        let start = nodes.len();
        let ne = lp.vertex_at.len();
        for k in 0..ne {
            let chain = lp.chain(k, (k + 1) % ne);
            nodes.extend(edge_nodes(&chain, surf, face, fixed, size, ne == 1, tol));
        }
        let n = nodes.len() - start;
        if n < 3 {
            return Err(err(format!(
                "a boundary loop has {n} nodes: cannot triangulate"
            )));
        }
        constraints.extend((0..n).map(|k| [start + k, start + (k + 1) % n]));
    }
    let boundary = nodes.len();

    // a flat map of (u,v) that is isometric at the face's middle: Delaunay angles and areas
    // then mean what they mean in 3D (exactly so on planes and cylinders)
    let c = nodes.iter().map(|n| n.uv).sum::<DVec2>() / boundary as f64;
    let d = surf.derivs(c);
    let (su, sv) = (d.su, d.sv);
    let e1 = su.normalize_or_zero();
    let e2 = su.cross(sv).cross(su).normalize_or_zero();
    let jac = DMat2::from_cols(
        DVec2::new(su.dot(e1), su.dot(e2)),
        DVec2::new(sv.dot(e1), sv.dot(e2)),
    );
    if jac.determinant().abs() <= 1e-300 || !jac.determinant().is_finite() {
        return Err(err("the surface is degenerate at the face's middle".into()));
    }
    let inv = jac.inverse();
    let to_2d = |uv: DVec2| {
        let x = jac * (uv - c);
        Point2::new(x.x, x.y)
    };

    // welds: projected onto the surface, inserted as vertices
    let mut placed: Vec<(usize, Node, f64)> = Vec::new();
    let mut skipped: Vec<SkippedWeld> = Vec::new();
    let bad_weld = |w: &Weld, what: String, skipped: &mut Vec<SkippedWeld>| {
        if skip_bad {
            skipped.push(SkippedWeld {
                id: w.id.clone(),
                reason: what,
            });
            Ok(())
        } else {
            Err(Error::Weld {
                face: face.label(),
                weld: w.id.clone(),
                what,
            })
        }
    };
    for (k, w) in welds.iter().enumerate() {
        let hint = nodes
            .iter()
            .min_by(|a, b| a.p.distance(w.point).total_cmp(&b.p.distance(w.point)))
            .map(|n| n.uv)
            .unwrap_or(c);
        let pr = project(surf, w.point, hint);
        if pr.distance > weld_tol {
            bad_weld(
                w,
                format!(
                    "{:.4} from the surface (more than the weld tolerance {weld_tol:.4})",
                    pr.distance
                ),
                &mut skipped,
            )?;
            continue;
        }
        if let Some(b) = nodes.iter().find(|n| n.p.distance(pr.point) <= tol) {
            // on a boundary node already: it is the weld's node
            placed.push((k, *b, pr.distance));
            continue;
        }
        placed.push((
            k,
            Node {
                uv: unwrap_near(surf, pr.uv, hint),
                p: pr.point,
            },
            pr.distance,
        ));
    }
    let weld_vertex: Vec<usize> = placed
        .iter()
        .map(|(_, n, _)| {
            nodes
                .iter()
                .position(|b| b.p.distance(n.p) <= tol)
                .unwrap_or_else(|| {
                    nodes.push(*n);
                    nodes.len() - 1
                })
        })
        .collect();

    let pts: Vec<Point2<f64>> = nodes.iter().map(|n| to_2d(n.uv)).collect();
    let mut conflicts = 0usize;
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::try_bulk_load_cdt(pts, constraints, |_| conflicts += 1)
            .map_err(|e| err(format!("cannot triangulate its boundary: {e:?}")))?;
    if conflicts > 0 || cdt.num_vertices() != nodes.len() {
        return Err(err(format!(
            "its boundary crosses itself or repeats a point in (u,v) ({conflicts} crossing edges): cannot triangulate"
        )));
    }
    // the area of an equilateral triangle of side `size`; room for 4 × the expected vertices
    let area_2d: f64 = loops
        .iter()
        .map(|l| {
            let p: Vec<Point2<f64>> = l.pts.iter().map(|b| to_2d(b.uv)).collect();
            0.5 * (0..p.len())
                .map(|i| {
                    let (a, b) = (p[i], p[(i + 1) % p.len()]);
                    a.x * b.y - b.x * a.y
                })
                .sum::<f64>()
        })
        .sum::<f64>()
        .abs();
    let target = 3f64.sqrt() / 4.0 * size * size;
    let expected = (2.0 * area_2d / target) as usize + boundary;
    let budget = (4 * expected + 1000).min(max_nodes.saturating_sub(nodes.len()));
    let result = cdt.refine(
        RefinementParameters::new()
            .with_max_allowed_area(target)
            .with_angle_limit(AngleLimit::from_deg(25.0))
            .keep_constraint_edges()
            .exclude_outer_faces(true)
            .with_max_additional_vertices(budget),
    );
    let mut warnings = vec![format!("{why}: filled with triangles (--fallback tri)")];
    if !result.refinement_complete {
        warnings.push(format!(
            "triangle refinement stopped at its budget of {budget} added vertices"
        ));
    }
    let excluded: std::collections::HashSet<_> = result.excluded_faces.iter().copied().collect();

    // vertices past the boundary and welds are the refinement's: back to (u,v), onto the surface
    let outward = if face.orientation { 1.0 } else { -1.0 };
    let mut mesh = QuadMesh::default();
    for v in cdt.vertices() {
        let i = v.fix().index();
        let (uv, p) = if i < nodes.len() {
            (nodes[i].uv, nodes[i].p)
        } else {
            let q = v.position();
            let uv = c + inv * DVec2::new(q.x, q.y);
            (uv, surf.eval(uv))
        };
        mesh.nodes.push(p);
        mesh.uv.push(uv);
        mesh.normals.push(surf.normal(uv) * outward);
    }
    for f in cdt.inner_faces() {
        if excluded.contains(&f.fix()) {
            continue;
        }
        let [a, b, c] = f.vertices().map(|v| v.fix().index());
        let n = (mesh.nodes[b] - mesh.nodes[a]).cross(mesh.nodes[c] - mesh.nodes[a]);
        let up = mesh.normals[a] + mesh.normals[b] + mesh.normals[c];
        mesh.tris.push(if n.dot(up) >= 0.0 {
            [a, b, c]
        } else {
            [a, c, b]
        });
    }
    if mesh.tris.is_empty() {
        return Err(err(
            "the triangulation has no triangle inside the boundary".into()
        ));
    }
    // every weld vertex must be used by a triangle: else it lay outside the face (in a hole)
    let mut used = vec![false; mesh.nodes.len()];
    for t in &mesh.tris {
        for &i in t {
            used[i] = true;
        }
    }
    let mut reports = Vec::new();
    for (&(k, n, offset), &vi) in placed.iter().zip(&weld_vertex) {
        let w = &welds[k];
        if !used[vi] {
            bad_weld(
                w,
                "lies outside the face's boundary (in a hole)".into(),
                &mut skipped,
            )?;
            continue;
        }
        mesh.welds.push(WeldNode {
            id: w.id.clone(),
            node: vi,
            position: n.p,
        });
        reports.push(WeldReport {
            id: w.id.clone(),
            node: vi,
            offset,
            st: [f64::NAN, f64::NAN],
            iterations: 0,
            merged: false,
            snap_distance: 0.0,
            node_distance: mesh.nodes[vi].distance(n.p),
            shared: false,
        });
    }
    // drop vertices no triangle uses (outside the boundary), keeping the order
    if used.iter().any(|u| !u) {
        let mut map = vec![usize::MAX; used.len()];
        let mut next = 0;
        for (i, &u) in used.iter().enumerate() {
            if u {
                map[i] = next;
                next += 1;
            }
        }
        keep(&mut mesh.nodes, &used);
        keep(&mut mesh.normals, &used);
        keep(&mut mesh.uv, &used);
        for t in &mut mesh.tris {
            *t = t.map(|i| map[i]);
        }
        for w in &mut mesh.welds {
            w.node = map[w.node];
        }
        for r in &mut reports {
            r.node = map[r.node];
        }
    }
    mesh.blocks.push(Block {
        face: face.index,
        name: crate::pipeline::face_name(face),
        nodes: 0..mesh.nodes.len(),
        quads: 0..0,
        tris: 0..mesh.tris.len(),
    });
    let report = FaceReport {
        face: face.index,
        step_id: face.step_id,
        status: "ok".into(),
        sides: 0,
        nodes: mesh.nodes.len(),
        quads: 0,
        triangles: mesh.tris.len(),
        counts: vec![],
        welds: reports,
        skipped_welds: skipped,
        merged_groups: vec![],
        warnings,
        quality: Default::default(),
        triangle_quality: Some(crate::quality::tri_summary(
            &crate::quality::mesh_tri_quality(&mesh),
        )),
        timings_ms: Default::default(),
        needs_solo: vec![],
    };
    Ok(Fill { mesh, report })
}
