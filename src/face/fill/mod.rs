//! The fills of a face that cannot be mapped: what the triangle fallback ([`tri`]) and the
//! all-quad fill ([`quad`]) share. The triangle fallback: a face that cannot be mapped (a hole, no four corners) is filled with
//! triangles, a constrained Delaunay triangulation refined to the element size (spade, the
//! triangulator truck-meshalgo uses). Its boundary conforms to the meshed neighbours: on an
//! edge they meshed, the nodes are theirs; elsewhere the edge is divided evenly by arc length,
//! the same from either side, so two filled neighbours agree too. Welds become vertices.

use crate::cad::welds::Weld;
use crate::error::{Error, Result};
use crate::geometry::geom::{project, FaceSurface};
use crate::geometry::model::Face;
use crate::geometry::param::{sample_loops, unwrap_near, Chain};
use crate::mesh::{Block, QuadMesh, WeldNode};
use crate::options::{MeshOptions, Tolerances, ON_BOUNDARY};
use crate::report::{FaceReport, FaceStatus, Placement, WasherReport, WeldReport, WeldSkips};
use glam::{DMat2, DVec2, DVec3};
use spade::Point2;

mod quad;
mod rings;
mod tri;
mod welds;

pub use quad::fill_quads;
pub use tri::fill_face;
use welds::{place_welds, FillWeld};

/// A neighbour's node nearer an edge's end than this × the size is at the end's vertex: the
/// sliver distance of the default merge tolerance (0.05 × half the size), within which the
/// shell plan keeps one node of two pieces' ends.
const AT_VERTEX: f64 = 0.025;

/// The fewest nodes a loop of the all-quad fill has (a coarse loop of four).
const MIN_QUAD_LOOP: usize = 8;
/// The fewest nodes a hole's loop has in the all-quad fill (a coarse hexagon).
const MIN_HOLE_LOOP: usize = 12;

/// One boundary node of the filled face.
#[derive(Clone, Copy)]
pub(super) struct Node {
    pub(super) uv: DVec2,
    pub(super) p: DVec3,
}

/// The box of a chain's samples, padded by `tol` and by how far a curved edge bulges past
/// them (samples are 1/192 of an edge apart: far less than 1 % of the box).
fn chain_box(chain: &Chain, tol: f64) -> (DVec3, DVec3) {
    let (lo, hi) = chain.pts.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.p), hi.max(b.p)),
    );
    let pad = tol + 0.01 * (hi - lo).length();
    (lo - pad, hi + pad)
}

/// Where `p` lies on `chain` (within its padded box `bx`), as an arc fraction, when it is
/// within `tol` of it.
fn on_chain(
    chain: &Chain,
    bx: (DVec3, DVec3),
    surf: &dyn FaceSurface,
    face: &Face,
    p: DVec3,
    tol: f64,
) -> Option<f64> {
    if p.cmplt(bx.0).any() || p.cmpgt(bx.1).any() {
        return None;
    }
    let f = chain.nearest_fraction(p);
    let (_, q) = chain.exact_at(f, surf, Some(face));
    (q.distance(p) <= tol).then_some(f)
}

/// The nodes along one CAD edge (a loop chain), start included, end excluded, and whether
/// they are its own (no neighbour meshed it: `extra` more segments than the size gives).
#[allow(clippy::too_many_arguments)]
pub(super) fn edge_nodes(
    chain: &Chain,
    surf: &dyn FaceSurface,
    face: &Face,
    fixed: &[[DVec3; 2]],
    size: f64,
    closed: bool,
    tol: f64,
    extra: usize,
) -> (Vec<Node>, bool) {
    // nodes of neighbours' boundary segments lying along this edge
    let mut taken: Vec<(f64, DVec3)> = Vec::new();
    let bx = chain_box(chain, tol);
    for seg in fixed {
        let (Some(a), Some(b)) = (
            on_chain(chain, bx, surf, face, seg[0], tol),
            on_chain(chain, bx, surf, face, seg[1], tol),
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
        let n = ((chain.length() / size).round() as usize).max(min) + extra;
        return ((0..n).map(|k| at(k as f64 / n as f64)).collect(), true);
    }
    taken.sort_by(|a, b| a.0.total_cmp(&b.0));
    taken.dedup_by(|a, b| a.1.distance(b.1) <= tol);
    let mut out = vec![at(0.0)];
    let last = at(1.0).p;
    // a neighbour's node this near an end is the end's vertex: the shell moves it there
    // (`snap_to_vertices`, the nearest one a face); kept, it made a quad of the fill with one
    // node twice. Only the nearest to each end: a hole far smaller than the size had all its
    // nodes within the distance and kept none but the vertex
    let start = out[0].p;
    let end = tol.max(AT_VERTEX * size);
    let nearest = |q: DVec3| {
        (0..taken.len())
            .min_by(|&a, &b| taken[a].1.distance(q).total_cmp(&taken[b].1.distance(q)))
            .filter(|&k| taken[k].1.distance(q) <= end)
    };
    let beside = [nearest(start), nearest(last)];
    for (k, (f, p)) in taken.into_iter().enumerate() {
        let at_end = p.distance(start) <= tol || p.distance(last) <= tol;
        if at_end || beside.contains(&Some(k)) {
            continue;
        }
        let hint = chain.uv_at(f);
        let pr = project(surf, p, hint);
        out.push(Node {
            uv: unwrap_near(surf, pr.uv, hint),
            p,
        });
    }
    (out, false)
}

/// Keep the items whose flag is set, in order.
pub(super) fn keep<T>(v: &mut Vec<T>, flags: &[bool]) {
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

/// How to fill a face.
#[derive(Clone, Debug)]
pub struct FillOptions {
    /// Target triangle edge length.
    pub size: f64,
    /// Welds farther than this from the surface are refused (or skipped).
    pub weld_tol: f64,
    pub skip_bad_welds: bool,
    pub max_nodes: usize,
    /// Why the face could not be mapped, for the report and errors.
    pub why: String,
}

impl FillOptions {
    /// Fill at `size` with the weld options of `opts`.
    pub fn new(size: f64, opts: &MeshOptions, why: &str) -> FillOptions {
        FillOptions {
            size,
            weld_tol: Tolerances::for_size(size, opts).weld,
            skip_bad_welds: opts.skip_bad_welds,
            max_nodes: opts.max_nodes,
            why: why.to_string(),
        }
    }
}

/// The boundary segments the all-quad fill of `face` will have (its loops' nodes, each loop
/// even where its own edges allow), or None when it has no such boundary.
pub fn boundary_segments(face: &Face, fixed: &[[DVec3; 2]], size: f64) -> Option<Vec<[DVec3; 2]>> {
    let b = Boundary::of(face, fixed, size, true).ok()?;
    Some(
        b.constraints
            .iter()
            .map(|&[i, j]| [b.nodes[i].p, b.nodes[j].p])
            .collect(),
    )
}

/// Whether `mesh` (of `face` alone) has its mapped neighbours' nodes (`fixed`) on every edge
/// they meshed, and no others there: a face meshed on its own counts (the tri-primitive
/// split) conforms only where they agree.
pub fn fits_neighbours(face: &Face, mesh: &QuadMesh, fixed: &[[DVec3; 2]], size: f64) -> bool {
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let loops = sample_loops(face);
    if loops.iter().any(|l| l.pts.len() < 2 || !l.closes) {
        // no boundary a fill could take either
        return true;
    }
    let tol = points_tol(&loops);
    // the merge of shared nodes joins nodes this near
    let join = tol.max(1.25 * crate::options::END_MERGE * size);
    let on_boundary = mesh.on_boundary();
    let own: Vec<DVec3> = (0..mesh.nodes.len())
        .filter(|&i| on_boundary[i])
        .map(|i| mesh.nodes[i])
        .collect();
    loops.iter().all(|lp| {
        let ne = lp.vertex_at.len();
        (0..ne).all(|k| {
            let chain = lp.chain(k, (k + 1) % ne);
            if chain.pts.len() < 2 {
                return true;
            }
            let (theirs, mine) = edge_nodes(&chain, surf, face, fixed, size, ne == 1, tol, 0);
            if mine {
                return true;
            }
            let bx = chain_box(&chain, join);
            let end = chain.point_at(1.0).p;
            let on: Vec<DVec3> = own
                .iter()
                .copied()
                .filter(|&p| {
                    p.distance(end) > join && on_chain(&chain, bx, surf, face, p, join).is_some()
                })
                .collect();
            on.len() == theirs.len()
                && theirs
                    .iter()
                    .all(|t| on.iter().any(|p| p.distance(t.p) <= join))
        })
    })
}

/// The loops of `face` whose every edge its meshed neighbours took (`fixed`) with an odd
/// count of segments in all, or fewer than a quad fill needs ([`MIN_QUAD_LOOP`] round the
/// outside, [`MIN_HOLE_LOOP`] round a hole): no all-quad fill closes such a loop, and only a
/// neighbour's chain can give it more. Each loop as the middle points of its edges, and how
/// many more segments it needs.
pub fn short_loops(face: &Face, fixed: &[[DVec3; 2]], size: f64) -> Vec<(Vec<DVec3>, usize)> {
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let loops = sample_loops(face);
    let tol = points_tol(&loops);
    let outer =
        (0..loops.len()).max_by(|&a, &b| loops[a].area.abs().total_cmp(&loops[b].area.abs()));
    let mut out = vec![];
    for (li, lp) in loops.iter().enumerate() {
        if !(lp.closes && lp.pts.len() >= 2) {
            continue;
        }
        let ne = lp.vertex_at.len();
        let chains: Vec<Chain> = (0..ne).map(|k| lp.chain(k, (k + 1) % ne)).collect();
        if chains.iter().any(|c| c.pts.len() < 2) {
            continue;
        }
        let edges: Vec<(Vec<Node>, bool)> = chains
            .iter()
            .map(|c| edge_nodes(c, surf, face, fixed, size, ne == 1, tol, 0))
            .collect();
        if edges.iter().any(|e| e.1) {
            continue;
        }
        let total: usize = edges.iter().map(|e| e.0.len()).sum();
        let least = if Some(li) == outer {
            MIN_QUAD_LOOP
        } else {
            MIN_HOLE_LOOP
        };
        let more = if total < least {
            least - total
        } else {
            total % 2
        };
        if more > 0 {
            out.push((chains.iter().map(|c| c.point_at(0.5).p).collect(), more));
        }
    }
    out
}

/// Points of a face's loops closer than this are one: 1e-6 of their box's diagonal.
fn points_tol(loops: &[crate::geometry::param::SampledLoop]) -> f64 {
    let (lo, hi) = loops.iter().flat_map(|l| l.pts.iter()).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.p), hi.max(b.p)),
    );
    1e-6 * (hi - lo).length().max(f64::MIN_POSITIVE)
}

/// The boundary of a face to fill: its sampled loops and the nodes along them.
pub(super) struct Boundary {
    pub(super) loops: Vec<crate::geometry::param::SampledLoop>,
    pub(super) nodes: Vec<Node>,
    /// Boundary segments, as node index pairs.
    pub(super) constraints: Vec<[usize; 2]>,
    /// Each loop's nodes.
    pub(super) ranges: Vec<std::ops::Range<usize>>,
    /// The nodes that are the loops' vertices (each edge's first).
    pub(super) vertices: Vec<usize>,
    /// Per node: its loop and edge there, and whether the edge is the face's own (no
    /// neighbour meshed it).
    pub(super) edge_of: Vec<(usize, usize, bool)>,
    /// Points closer than this are one (1e-6 of the face's size).
    pub(super) tol: f64,
}

impl Boundary {
    /// The boundary at element size `size`, each loop's count even when `even` is set (one
    /// more segment on an edge no neighbour meshed, where a count is odd).
    pub(super) fn of(
        face: &Face,
        fixed: &[[DVec3; 2]],
        size: f64,
        even: bool,
    ) -> std::result::Result<Boundary, String> {
        let surf: &dyn FaceSurface = face.surface.as_ref();
        let loops = sample_loops(face);
        if loops.is_empty() || loops.iter().any(|l| l.pts.len() < 2) {
            return Err("no boundary to triangulate".into());
        }
        if loops.iter().any(|l| !l.closes) {
            return Err("a boundary loop does not close in (u,v) (it winds round a periodic surface): cannot triangulate".into());
        }
        let tol = points_tol(&loops);
        let mut nodes: Vec<Node> = Vec::new();
        let mut constraints: Vec<[usize; 2]> = Vec::new();
        let mut ranges = Vec::with_capacity(loops.len());
        let mut vertices = Vec::new();
        let mut edge_of = Vec::new();
        for (li, lp) in loops.iter().enumerate() {
            let start = nodes.len();
            let ne = lp.vertex_at.len();
            let chain = |k: usize| lp.chain(k, (k + 1) % ne);
            let edge = |k: usize, extra: usize| {
                edge_nodes(&chain(k), surf, face, fixed, size, ne == 1, tol, extra)
            };
            let mut edges: Vec<(Vec<Node>, bool)> = (0..ne).map(|k| edge(k, 0)).collect();
            // a quad fill's loop needs an even count, and eight at least (a coarse loop of
            // four): more segments on the loop's own edges whose segments are longest
            let mut extra = vec![0; ne];
            // and its own edges even counts, so that vertices between them fall on one parity,
            // the coarse one: a vertex on a middle gives the quad at the coarse node beside it
            // a straight corner (two boundary segments in line)
            if even {
                for k in 0..ne {
                    if edges[k].1 && edges[k].0.len() % 2 == 1 {
                        extra[k] += 1;
                        edges[k] = edge(k, extra[k]);
                    }
                }
            }
            loop {
                let total: usize = edges.iter().map(|e| e.0.len()).sum();
                // a hole's loop a coarse hexagon at least: the arcs between coarse nodes,
                // which bulge into the cells, then bulge little
                let least = if li > 0 { MIN_HOLE_LOOP } else { MIN_QUAD_LOOP };
                // a triangle fill's loop a triangle at least
                if (!even && total >= 3) || (even && total.is_multiple_of(2) && total >= least) {
                    break;
                }
                let spacing = |k: usize| chain(k).length() / edges[k].0.len().max(1) as f64;
                let own = (0..ne)
                    .filter(|&k| edges[k].1)
                    .max_by(|&a, &b| spacing(a).total_cmp(&spacing(b)));
                let Some(k) = own else {
                    if !even {
                        break;
                    }
                    return Err(format!(
                        "a boundary loop has {total} nodes, all its neighbours': {} leaves no all-quad fill",
                        if total % 2 == 1 { "an odd count" } else { "so few" }
                    ));
                };
                extra[k] += 1;
                edges[k] = edge(k, extra[k]);
            }
            for (k, (e, own)) in edges.into_iter().enumerate() {
                vertices.push(nodes.len());
                edge_of.extend(std::iter::repeat_n((li, k, own), e.len()));
                nodes.extend(e);
            }
            let n = nodes.len() - start;
            if n < 3 {
                return Err(format!("a boundary loop has {n} nodes: cannot triangulate"));
            }
            constraints.extend((0..n).map(|k| [start + k, start + (k + 1) % n]));
            ranges.push(start..nodes.len());
        }
        Ok(Boundary {
            loops,
            nodes,
            constraints,
            ranges,
            vertices,
            edge_of,
            tol,
        })
    }
}

/// A flat map of (u,v) that is isometric at the face's middle: Delaunay angles and areas
/// then mean what they mean in 3D (exactly so on planes and cylinders).
pub(super) struct FlatMap {
    pub(super) centre: DVec2,
    pub(super) jac: DMat2,
    pub(super) inv: DMat2,
}

impl FlatMap {
    pub(super) fn at_middle(
        surf: &dyn FaceSurface,
        nodes: &[Node],
    ) -> std::result::Result<FlatMap, String> {
        let c = nodes.iter().map(|n| n.uv).sum::<DVec2>() / nodes.len() as f64;
        let d = surf.derivs(c);
        let (su, sv) = (d.su, d.sv);
        let e1 = su.normalize_or_zero();
        let e2 = su.cross(sv).cross(su).normalize_or_zero();
        let jac = DMat2::from_cols(
            DVec2::new(su.dot(e1), su.dot(e2)),
            DVec2::new(sv.dot(e1), sv.dot(e2)),
        );
        if jac.determinant().abs() <= 1e-300 || !jac.determinant().is_finite() {
            return Err("the surface is degenerate at the face's middle".into());
        }
        Ok(FlatMap {
            centre: c,
            jac,
            inv: jac.inverse(),
        })
    }

    pub(super) fn to_2d(&self, uv: DVec2) -> Point2<f64> {
        let x = self.jac * (uv - self.centre);
        Point2::new(x.x, x.y)
    }

    pub(super) fn to_uv(&self, q: Point2<f64>) -> DVec2 {
        self.centre + self.inv * DVec2::new(q.x, q.y)
    }
}

/// What both fills start from (their steps 1–3): the boundary nodes (each loop an even count
/// when `even`), the flat map of (u,v) isometric at the face's middle, the welds projected onto
/// the surface (the nodes then the boundary's and the welds'), and the welds skipped.
pub(super) struct Start<'a> {
    pub(super) b: Boundary,
    pub(super) flat: FlatMap,
    pub(super) nodes: Vec<Node>,
    pub(super) placed: Vec<FillWeld>,
    pub(super) skips: WeldSkips<'a>,
}

impl<'a> Start<'a> {
    pub(super) fn of(
        face: &'a Face,
        welds: &[Weld],
        fixed: &[[DVec3; 2]],
        fo: &FillOptions,
        even: bool,
    ) -> Result<Start<'a>> {
        let surf: &dyn FaceSurface = face.surface.as_ref();
        let mut b = Boundary::of(face, fixed, fo.size, even).map_err(unmappable(face, fo))?;
        let snap = ON_BOUNDARY * fo.size;
        b.slide_to_welds(face, welds, snap);
        let flat = FlatMap::at_middle(surf, &b.nodes).map_err(unmappable(face, fo))?;
        let mut skips = WeldSkips::new(face, fo.skip_bad_welds);
        let mut nodes = b.nodes.clone();
        let placed = place_welds(
            surf,
            welds,
            &mut nodes,
            [b.tol, snap],
            fo.weld_tol,
            &mut skips,
        )?;
        Ok(Start {
            b,
            flat,
            nodes,
            placed,
            skips,
        })
    }
}

/// The face's error for a fill that failed for `what`, after the reason it was filled.
pub(super) fn unmappable<'a>(face: &'a Face, fo: &'a FillOptions) -> impl Fn(String) -> Error + 'a {
    move |what| Error::Unmappable {
        face: face.label(),
        what: format!("{}; {what}", fo.why),
    }
}

/// The constrained Delaunay triangulation of `pts` with the boundary `constraints`, refused
/// when a constraint crosses another or a point repeats (the loops cross in (u,v)); `cannot`
/// ends that message.
pub(super) fn boundary_cdt(
    pts: Vec<Point2<f64>>,
    constraints: Vec<[usize; 2]>,
    cannot: &str,
) -> std::result::Result<spade::ConstrainedDelaunayTriangulation<Point2<f64>>, String> {
    use spade::Triangulation;
    let n = pts.len();
    // all on one line (a face whose (u,v) boundary has no area): spade cannot locate a point
    // in such a triangulation (it panics), and there is nothing to fill
    if collinear(&pts) {
        return Err(format!(
            "its boundary has no area in (u,v) (all on one line): {cannot}"
        ));
    }
    let mut conflicts = 0usize;
    let cdt = spade::ConstrainedDelaunayTriangulation::try_bulk_load_cdt(pts, constraints, |_| {
        conflicts += 1
    })
    .map_err(|e| format!("cannot triangulate its boundary: {e:?}"))?;
    if conflicts > 0 || cdt.num_vertices() != n {
        return Err(format!(
            "its boundary crosses itself or repeats a point in (u,v) ({conflicts} crossing edges): {cannot}"
        ));
    }
    Ok(cdt)
}

/// Every point within rounding of the line through the two farthest apart (or fewer than 3).
fn collinear(pts: &[Point2<f64>]) -> bool {
    let v = |p: &Point2<f64>| DVec2::new(p.x, p.y);
    let Some(a) = pts.first().map(v) else {
        return true;
    };
    // the point farthest from the first, then the one farthest from the line through both
    let Some(b) = pts
        .iter()
        .map(v)
        .max_by(|p, q| p.distance_squared(a).total_cmp(&q.distance_squared(a)))
    else {
        return true;
    };
    let d = b - a;
    let len = d.length();
    if len == 0.0 {
        return true;
    }
    let off = pts
        .iter()
        .map(|p| d.perp_dot(v(p) - a).abs() / len)
        .fold(0.0, f64::max);
    off <= 1e-12 * len
}

/// Every weld vertex must be used by an element (else it lay in a hole); vertices no element
/// uses are dropped; the block and the report.
pub(super) fn finish_fill(
    face: &Face,
    welds: &[Weld],
    mut mesh: QuadMesh,
    placed: Vec<FillWeld>,
    mut skips: WeldSkips,
    mut warnings: Vec<String>,
) -> Result<Fill> {
    let mut used = vec![false; mesh.nodes.len()];
    for &i in mesh
        .tris
        .iter()
        .flatten()
        .chain(mesh.quads.iter().flatten())
    {
        used[i] = true;
    }
    let mut reports = Vec::new();
    for FillWeld {
        weld,
        vertex: vi,
        point,
        offset,
        on_boundary,
    } in placed
    {
        let w = &welds[weld];
        if !used[vi] {
            skips.bad(w, "lies outside the face's boundary (in a hole)".into())?;
            continue;
        }
        mesh.welds.push(WeldNode {
            id: w.id.clone(),
            node: vi,
            position: point,
        });
        reports.push(WeldReport {
            id: w.id.clone(),
            node: vi,
            offset,
            st: [f64::NAN, f64::NAN],
            iterations: 0,
            merged: false,
            snap_distance: 0.0,
            node_distance: mesh.nodes[vi].distance(point),
            shared: false,
            placement: if on_boundary {
                Placement::OnBoundary
            } else {
                Placement::OnNode
            },
            diameter: w.diameter,
            edge_distance: f64::INFINITY,
        });
    }
    if used.iter().any(|u| !u) {
        let map = drop_unused(&mut mesh, &used);
        for r in &mut reports {
            r.node = map[r.node];
        }
    }
    mesh.blocks.push(Block {
        part: 0,
        face: face.index,
        name: crate::face::face_name(face),
        nodes: 0..mesh.nodes.len(),
        quads: 0..mesh.quads.len(),
        tris: 0..mesh.tris.len(),
    });
    warnings.extend(skips.warnings);
    let layout = if mesh.tris.is_empty() {
        crate::report::FaceLayout::QuadFill
    } else {
        crate::report::FaceLayout::TriangleFill
    };
    let mut report = FaceReport {
        layout: Some(layout),
        nodes: mesh.nodes.len(),
        quads: mesh.quads.len(),
        triangles: mesh.tris.len(),
        welds: reports,
        skipped_welds: skips.skipped,
        warnings,
        triangle_quality: (!mesh.tris.is_empty())
            .then(|| crate::mesh::quality::tri_summary(&mesh.tri_quality())),
        ..FaceReport::new(face, FaceStatus::Ok)
    };
    report.count_placements();
    Ok(Fill { mesh, report })
}

/// Drop the vertices whose `used` flag is false, keeping the order: old → new index.
pub(super) fn drop_unused(mesh: &mut QuadMesh, used: &[bool]) -> Vec<usize> {
    let mut map = vec![usize::MAX; used.len()];
    let mut next = 0;
    for (i, &u) in used.iter().enumerate() {
        if u {
            map[i] = next;
            next += 1;
        }
    }
    keep(&mut mesh.nodes, used);
    keep(&mut mesh.normals, used);
    keep(&mut mesh.uv, used);
    for t in &mut mesh.tris {
        *t = t.map(|i| map[i]);
    }
    for w in &mut mesh.welds {
        w.node = map[w.node];
    }
    map
}
