//! A 3-sided face by the tri-primitive split: the centroid joined to a point on each side
//! gives three 4-sided patches, each meshed by TFI, so every element is a true quad
//! (docs/method.md, "3-sided faces"). Welds take their nearest free interior nodes.

use super::welds::{off_surface, Placed};
use super::{face_name, finish, Assigned, FaceContext, Outcome};
use crate::error::Result;
use crate::geometry::geom::{project, FaceSurface};
use crate::geometry::param::Chain;
use crate::mesh::{from_grids, QuadMesh};
use crate::options::{Method, Tolerances, ON_BOUNDARY};
use crate::report::{FaceReport, WeldSkips};
use crate::tfi::coons::Coons;
use crate::tfi::counts::{spoke_counts, three_sided_counts};
use crate::tfi::grid::{tfi, Grid, SideParams};
use crate::tfi::snap::snap_nearest;
use glam::{DVec2, DVec3};

/// Mesh a 3-sided face at element size `size`.
pub(crate) fn mesh_three(
    ctx: &FaceContext,
    sides: [Chain; 3],
    size: f64,
) -> Result<(QuadMesh, FaceReport)> {
    let face = ctx.face;
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let lens = [sides[0].length(), sides[1].length(), sides[2].length()];
    let nc = three_sided_counts(ctx.opts, lens, size);
    let spoke = spoke_counts(nc);
    let total: usize = (0..3)
        .map(|k| (spoke[(k + 2) % 3] + 1) * (spoke[k] + 1))
        .sum();
    ctx.check_nodes(total)?;
    let grids = patches(ctx, surf, &sides, nc, spoke);
    let (mut mesh, _) = from_grids(
        face.index,
        &face_name(face),
        grids,
        ctx.outward,
        ctx.dedup_tol.max(1e-9),
    );
    let mut skips = WeldSkips::new(face, ctx.opts.skip_bad_welds);
    let mut warnings = vec![];
    let (placed, assigned) = if ctx.opts.method != Method::Plain && !ctx.welds.is_empty() {
        if ctx.opts.method == Method::Constrained {
            warnings.push(
                "3-sided face: welds snapped to their nearest interior nodes (tri-primitive split)"
                    .into(),
            );
        }
        let tol = Tolerances::for_size(size, ctx.opts);
        let mut placed = project_welds(ctx, surf, &mesh, tol.weld, &mut skips)?;
        let assigned = snap_to_nearest(ctx, surf, &mut mesh, &mut placed, size);
        (placed, assigned)
    } else {
        (vec![], vec![])
    };
    warnings.splice(0..0, std::mem::take(&mut skips.warnings));
    let outcome = Outcome {
        merged: vec![false; placed.len()],
        placed,
        assigned,
        merged_groups: vec![],
        skipped: skips.skipped,
        warnings,
        counts: nc.to_vec(),
        sides: 3,
        node_tol: Tolerances::for_size(size, ctx.opts).node,
    };
    let report = finish(ctx, outcome, &[], &mut mesh);
    Ok((mesh, report))
}

/// The three patches of the split: side k splits at `spoke[k-1] / nc[k]`; patch k runs along
/// side k from its start to the split, the spokes to the centroid, and side k−1's end back.
fn patches(
    ctx: &FaceContext,
    surf: &dyn FaceSurface,
    sides: &[Chain; 3],
    nc: [usize; 3],
    spoke: [usize; 3],
) -> Vec<Grid> {
    let face = Some(ctx.face);
    let frac: [f64; 3] = std::array::from_fn(|k| spoke[(k + 2) % 3] as f64 / nc[k] as f64);
    let split: [(DVec2, DVec3); 3] =
        std::array::from_fn(|k| sides[k].exact_at(frac[k], surf, face));
    let center = (split[0].0 + split[1].0 + split[2].0) / 3.0;
    // a spoke starts at its split's point on the edge, not at the surface's point at its
    // (u,v): an edge 3e-4 off its B-spline blend left the split's node twice, a crack
    let spokes: [Chain; 3] = std::array::from_fn(|k| {
        let mut c = Chain::uv_line(surf, split[k].0, center, 64);
        c.pts[0].p = split[k].1;
        Chain::new(c.pts)
    });
    let even = |c: usize| (0..=c).map(|i| i as f64 / c as f64).collect::<Vec<_>>();
    (0..3)
        .map(|k| {
            let km1 = (k + 2) % 3;
            let p = sides[k].sub(0.0, frac[k], surf, face);
            let r = sides[km1].sub(frac[km1], 1.0, surf, face).reversed();
            let (mk, nk) = (spoke[km1], spoke[k]);
            let sp = SideParams {
                p: even(mk),
                q: even(mk),
                r: even(nk),
                s: even(nk),
            };
            let coons = Coons::new(p, spokes[km1].clone(), r, spokes[k].clone());
            tfi(&coons, &sp, surf, face)
        })
        .collect()
}

/// Project each weld onto the face, seeded from its nearest mesh node.
fn project_welds(
    ctx: &FaceContext,
    surf: &dyn FaceSurface,
    mesh: &QuadMesh,
    weld_tol: f64,
    skips: &mut WeldSkips,
) -> Result<Vec<Placed>> {
    let mut placed = vec![];
    for (w, weld) in ctx.welds.iter().enumerate() {
        let nearest = (0..mesh.nodes.len()).min_by(|&a, &b| {
            mesh.nodes[a]
                .distance_squared(weld.point)
                .total_cmp(&mesh.nodes[b].distance_squared(weld.point))
        });
        let Some(i) = nearest else { continue };
        let pr = project(surf, weld.point, mesh.uv[i]);
        if pr.distance > weld_tol {
            skips.bad(weld, off_surface(pr.distance, weld_tol))?;
            continue;
        }
        placed.push(Placed {
            weld: w,
            uv: pr.uv,
            point: pr.point,
            offset: pr.distance,
            st: DVec2::ZERO,
            iterations: 0,
            on_side: [false; 2],
            edge_distance: f64::INFINITY,
        });
    }
    Ok(placed)
}

/// Each weld takes the boundary node it lies on (within [`ON_BOUNDARY`] × size), or else moves
/// its nearest free interior node of the merged mesh onto itself (the soft-point method needs
/// one Coons patch).
fn snap_to_nearest(
    ctx: &FaceContext,
    surf: &dyn FaceSurface,
    mesh: &mut QuadMesh,
    placed: &mut [Placed],
    size: f64,
) -> Vec<Assigned> {
    let interior = mesh.free_interior_nodes();
    let inside: std::collections::HashSet<usize> = interior.iter().copied().collect();
    let rim: Vec<usize> = (0..mesh.nodes.len())
        .filter(|i| !inside.contains(i))
        .collect();
    let nearest = |p: DVec3, among: &[usize]| {
        among
            .iter()
            .map(|&i| (mesh.nodes[i].distance(p), i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    };
    let mut out = vec![];
    let mut inner = vec![];
    for (k, pl) in placed.iter_mut().enumerate() {
        let mid = nearest(pl.point, &interior);
        match nearest(pl.point, &rim) {
            Some((d, node)) if d <= ON_BOUNDARY * size && mid.is_none_or(|m| d <= m.0) => {
                pl.on_side = [true, true];
                out.push(Assigned {
                    placed: k,
                    node,
                    moved: 0.0,
                });
            }
            _ => inner.push(k),
        }
    }
    let targets: Vec<DVec3> = inner.iter().map(|&k| placed[k].point).collect();
    for t in snap_nearest(&mesh.nodes, &interior, &targets) {
        let k = inner[t.target];
        let pl = &placed[k];
        mesh.nodes[t.node] = pl.point;
        mesh.uv[t.node] = pl.uv;
        mesh.normals[t.node] = surf.normal(pl.uv) * ctx.outward;
        out.push(Assigned {
            placed: k,
            node: t.node,
            moved: t.distance,
        });
    }
    out
}
