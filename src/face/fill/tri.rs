//! The triangle fallback: a constrained Delaunay triangulation of the face, refined to the
//! element size (spade), conforming to its meshed neighbours, welds as vertices.

use super::*;
use spade::{AngleLimit, RefinementParameters, Triangulation};

/// Fill `face` with triangles of about `fo.size`. `fixed`: boundary segments of the faces
/// already meshed, whose nodes the fill must reuse where it meets them. Welds given to this
/// face become vertices (or are skipped with a reason when `skip_bad_welds` is set).
pub fn fill_face(
    face: &Face,
    welds: &[Weld],
    fixed: &[[DVec3; 2]],
    fo: &FillOptions,
) -> Result<Fill> {
    // Steps 1-3: boundary nodes, loop by loop, each edge divided as its neighbour did; the
    // flat map; welds projected onto the surface, to be inserted as vertices
    let Start {
        b,
        flat,
        nodes,
        placed,
        skips,
    } = Start::of(face, welds, fixed, fo, false)?;
    // Step 4: the constrained Delaunay triangulation, refined
    let (mesh, warnings) = triangulate(face, &b, &flat, nodes, fo).map_err(unmappable(face, fo))?;
    // Step 5: weld vertices checked, unused vertices dropped, the report
    finish_fill(face, welds, mesh, placed, skips, warnings)
}

/// Triangulate `nodes` within the boundary's constraints, refine to the size (25° asked for),
/// and map the triangles back onto the surface, wound outward.
fn triangulate(
    face: &Face,
    b: &Boundary,
    flat: &FlatMap,
    nodes: Vec<Node>,
    fo: &FillOptions,
) -> std::result::Result<(QuadMesh, Vec<String>), String> {
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let pts: Vec<Point2<f64>> = nodes.iter().map(|n| flat.to_2d(n.uv)).collect();
    let mut cdt = boundary_cdt(pts, b.constraints.clone(), "cannot triangulate")?;
    // the area of an equilateral triangle of side `size`; room for 4 × the expected vertices
    let area_2d: f64 = b
        .loops
        .iter()
        .map(|l| {
            let p: Vec<Point2<f64>> = l.pts.iter().map(|q| flat.to_2d(q.uv)).collect();
            0.5 * (0..p.len())
                .map(|i| {
                    let (a, b) = (p[i], p[(i + 1) % p.len()]);
                    a.x * b.y - b.x * a.y
                })
                .sum::<f64>()
        })
        .sum::<f64>()
        .abs();
    let target = 3f64.sqrt() / 4.0 * fo.size * fo.size;
    let expected = (2.0 * area_2d / target) as usize + b.nodes.len();
    let budget = (4 * expected + 1000).min(fo.max_nodes.saturating_sub(nodes.len()));
    let result = cdt.refine(
        RefinementParameters::new()
            .with_max_allowed_area(target)
            .with_angle_limit(AngleLimit::from_deg(25.0))
            .keep_constraint_edges()
            .exclude_outer_faces(true)
            .with_max_additional_vertices(budget),
    );
    let mut warnings = vec![format!(
        "{}: filled with triangles (the triangle fallback)",
        fo.why
    )];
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
        let (uv, p) = match nodes.get(i) {
            Some(n) => (n.uv, n.p),
            None => {
                let uv = flat.to_uv(v.position());
                (uv, surf.eval(uv))
            }
        };
        mesh.nodes.push(p);
        mesh.uv.push(uv);
        mesh.normals.push(surf.normal(uv) * outward);
    }
    for f in cdt.inner_faces().filter(|f| !excluded.contains(&f.fix())) {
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
        return Err("the triangulation has no triangle inside the boundary".into());
    }
    Ok((mesh, warnings))
}
