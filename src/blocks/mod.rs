//! Faces one map would mesh badly, split into mapped blocks on the same surface: a face whose
//! outer loop turns smoothly (a rounded rectangle: no four real corners) becomes an O-grid of an
//! inner block and four ring blocks; a face with one hole whose loops run side by side (a flange
//! round an opening) becomes four blocks between the loops. Each block is a [`Face`] whose loop
//! is whole edges of the face plus straight cuts in (u,v), so the shell plan treats blocks like
//! real faces: chains, counts and weld soft points run through them and they conform with their
//! neighbours. docs/method.md, "Blocks".

mod build;
mod cap;
mod chords;
mod concave;
mod curves;
mod disc;
pub mod pole;
mod polygon;
pub mod seam;
mod strip;
mod turning;

use crate::geometry::model::Face;
use crate::geometry::model::LoopEdge;
use crate::geometry::param::SampledLoop;
use crate::tfi::sides::vertex_angles;
use crate::tfi::sides::{analyse, Analysis};
use build::{back, between, fwd, reversed_run, run, Builder, Mark};
use glam::{DVec2, DVec3};
use std::collections::HashSet;
use turning::*;

/// Corner sets of a ring's loops this close (squared radians) to the best are paired too.
const RING_SLACK: f64 = 0.05;

/// A hole goes to an O-grid's inner block when it is at least this many element sizes from the
/// block's sides (room for its washer's box).
const HOLE_CLEAR: f64 = 1.0;

/// An O-grid's cut inside an edge keeps at least this many element sizes from the loop's
/// vertices (the stamped pan's R5 bottom corners are cut 0.49 sizes from theirs at size 8).
const CUT_CLEAR: f64 = 0.3;

/// How a face is to be meshed, as `inspect` reports it.
#[derive(Clone, Debug, PartialEq)]
pub enum Layout {
    /// One map (or the triangle fallback): the face's own corners decide.
    Single,
    /// Inner block and four ring blocks: the four loop vertices that split the turning
    /// evenly, the ring's depth, and how many free edges are cut at the middle of their turn.
    OGrid {
        corners: [usize; 4],
        depth: f64,
        cut_edges: usize,
    },
    /// The O-grid of a round loop of fewer than four vertices (a disc, a sphere cap): its
    /// ring meets the loop at the quarter points of its turning.
    Disc { depth: f64, cut_edges: usize },
    /// A long narrow face whose long sides bend, cut across at their vertices, and any face's
    /// round ends capped: the blocks, and how many of the ends are capped.
    Strip { blocks: usize, caps: usize },
    /// A ring of blocks, one per side, round an inner polygon of three or five to seven
    /// corners split at its sides' middles and its centre: the loop vertices whose turn middles
    /// are the corners, the ring's depth, the free edges cut at a turn middle.
    Polygon {
        corners: Vec<usize>,
        depth: f64,
        cut_edges: usize,
    },
    /// Pieces of four corners each, cut from the loop's sharp concave corners straight on to
    /// the loop (an L, a T): each cut's corner (a loop vertex) and end.
    Concave { cuts: Vec<(usize, concave::CutEnd)> },
    /// Blocks between the outer loop and the hole, one per cut: the cuts' vertices on each
    /// loop (every vertex when the loops' vertices pair up, else four by turning).
    Ring {
        outer: Vec<usize>,
        inner: Vec<usize>,
    },
}

/// How `face` is to be meshed at element size `size`.
/// `shared(e)` says whether the face's edge `e` is shared with another face (it cannot be cut).
/// A face with sharp concave corners is cut there first; a narrow face is a strip next: an
/// O-grid of it would squeeze its inner block.
pub fn layout(face: &Face, size: f64, may_cut: &dyn Fn(usize) -> bool) -> Layout {
    if let Some((cuts, _)) = concave::cut(face, may_cut) {
        return Layout::Concave { cuts };
    }
    match strip::blocks(face, size, &|e| !may_cut(e)) {
        None => layout_of(face, size, may_cut).map_or(Layout::Single, |(l, _)| l),
        Some((blocks, caps)) => Layout::Strip { blocks, caps },
    }
}

struct Split {
    outer: SampledLoop,
    hole: Option<SampledLoop>,
    /// O-grid: the holes inside its inner block (they get washers there).
    inner_holes: Vec<SampledLoop>,
    /// O-grid: the inner block's corners in (u,v), and the outer loop's samples they face.
    inner_uv: Vec<DVec2>,
    at: Vec<(usize, f64)>,
}

fn layout_of(face: &Face, size: f64, may_cut: &dyn Fn(usize) -> bool) -> Option<(Layout, Split)> {
    if !(size.is_finite() && size > 0.0) {
        return None;
    }
    let (outer, holes) = oriented_loops(face)?;
    if holes.is_empty() {
        // as many ring blocks as the loop has corners by turning: four an O-grid; none for a
        // loop that turns inward somewhere (a concave corner)
        if let Some(d) = disc::disc(face, outer.clone(), size, may_cut) {
            return Some(d);
        }
        let n = polygon::corners(face, &outer)?.len();
        return if n == 4 {
            o_grid(face, outer.clone(), size, may_cut)
                .or_else(|| polygon::plan(face, outer, size, may_cut))
        } else if n == 3 {
            // a rounded triangle (a corner blend) is the tri-primitive's: a ring of three
            // blocks would cut every neighbour across (352 blocks on the flanged pan at size 4)
            o_grid(face, outer, size, may_cut)
        } else {
            // five corners or more: an O-grid would put one inside a ring block
            polygon::plan(face, outer, size, may_cut)
        };
    }
    // a flange round an opening: blocks between its loops, which run side by side
    if holes.len() == 1 {
        let r = ring(face, outer.clone(), holes[0].clone());
        if r.is_some() {
            return r;
        }
    }
    if washers_fit(face, size) {
        // one map with a washer round each hole
        return None;
    }
    // an O-grid needs four corners: with five or more, one would lie inside a ring block
    if polygon::corners(face, &outer).map(|c| c.len()) != Some(4) {
        return None;
    }
    o_grid(face, outer, size, may_cut).and_then(|found| with_inner_holes(face, found, holes, size))
}

/// Whether the face's outer loop is 4-sided and every hole fits a washer in it.
pub fn washers_fit(face: &Face, size: f64) -> bool {
    let an = analyse(face, None);
    let Ok(crate::tfi::sides::Sides::Four { p, q, r, s, .. }) = an.host else {
        return false;
    };
    let coons = crate::tfi::coons::Coons::new(p, q, r, s);
    crate::face::washer::boxes(&an.inner, &coons, face.surface.as_ref(), size).is_ok()
}

/// An O-grid of a face with holes: when every hole lies inside its inner block, at least
/// `HOLE_CLEAR` element sizes from the block's sides, the holes go to that block (each gets a
/// washer there).
fn with_inner_holes(
    face: &Face,
    (layout, mut sp): (Layout, Split),
    holes: Vec<SampledLoop>,
    size: f64,
) -> Option<(Layout, Split)> {
    let quad = &sp.inner_uv;
    let surf = face.surface.as_ref();
    // the inner block's sides, sampled on the surface
    let n = 32;
    let sides: Vec<DVec3> = (0..4)
        .flat_map(|k| {
            let (a, b) = (quad[k], quad[(k + 1) % 4]);
            (0..n).map(move |j| a.lerp(b, j as f64 / n as f64))
        })
        .map(|uv| surf.eval(uv))
        .collect();
    let clear = HOLE_CLEAR * size;
    let fits = |h: &SampledLoop| {
        h.pts.iter().all(|b| {
            crate::geometry::param::inside_polygon(quad, b.uv)
                && sides.iter().all(|p| p.distance(b.p) >= clear)
        })
    };
    if !holes.iter().all(fits) {
        return None;
    }
    sp.inner_holes = holes;
    Some((layout, sp))
}

/// The O-grid of a face without holes whose corners by turning include a smooth vertex.
fn o_grid(
    face: &Face,
    outer: SampledLoop,
    size: f64,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<(Layout, Split)> {
    let (sets, at_v) = smooth_corner_sets(face, &outer)?;
    // of the equally good corner sets, the first whose four cuts are apart: two corners whose
    // turn middles fall on the same fillet would cut it twice, a sliver block between
    let (cs, at) = sets.iter().find_map(|&cs| {
        let at: Vec<(usize, f64)> = cs
            .iter()
            .map(|&v| turn_middle(face, &outer, &at_v, v))
            .collect();
        let n = outer.pts.len();
        let p = |k: usize| {
            let (m, f) = at[k];
            outer.pts[m].p.lerp(outer.pts[(m + 1) % n].p, f)
        };
        let apart = (0..4).all(|k| p(k).distance(p((k + 1) % 4)) >= 0.5 * size);
        // a cut inside a fillet much shorter than a size leaves pieces whose nodes run on as
        // thin rows through every block of the chain (a bottom with two holes and R1.5
        // corners: 6 % failing): such a face is better filled
        let vertices = || outer.vertex_at.iter().map(|&i| outer.pts[i].p);
        let clear = (0..4).all(|k| {
            let d = vertices()
                .map(|v| v.distance(p(k)))
                .fold(f64::INFINITY, f64::min);
            d < 1e-9 * size || d >= CUT_CLEAR * size
        });
        (apart && clear).then_some((cs, at))
    })?;
    let side = |k: usize| outer.chain(cs[k], cs[(k + 1) % 4]).length();
    let w = 0.5 * (side(0) + side(2)).min(side(1) + side(3));
    if 0.25 * w < size {
        return None;
    }
    let depth = size.max(0.5 * min_radius(face, &outer)).min(0.25 * w);
    // a fillet's middle is cut inside its edge, when no other face shares it
    let cut_edges = edges_cut(&outer, &at, may_cut)?;
    let inner_uv = inner_corners(face, &outer, &at, depth);
    let layout = Layout::OGrid {
        corners: cs,
        depth,
        cut_edges,
    };
    four_round(layout, outer, at, inner_uv)
}

/// An O-grid's split, when its inner block runs counter-clockwise and every cut (and the
/// inner block's sides) keeps inside the face.
fn four_round(
    layout: Layout,
    outer: SampledLoop,
    at: Vec<(usize, f64)>,
    inner_uv: Vec<DVec2>,
) -> Option<(Layout, Split)> {
    let quad_area: f64 = (0..4)
        .map(|k| inner_uv[k].perp_dot(inner_uv[(k + 1) % 4]))
        .sum();
    let ok = quad_area > 0.0 && cuts_inside(&outer, &at, &inner_uv);
    ok.then_some((
        layout,
        Split {
            outer,
            hole: None,
            inner_holes: vec![],
            inner_uv,
            at,
        },
    ))
}

/// The blocks between a face's outer loop and its one hole.
fn ring(face: &Face, outer: SampledLoop, hole: SampledLoop) -> Option<(Layout, Split)> {
    let poly: Vec<DVec2> = outer.pts.iter().map(|b| b.uv).collect();
    let hole_ccw = hole.reversed();
    // near-best corner sets of both loops, paired for the shortest cuts inside the ring
    let near_best = |lp: &SampledLoop| {
        let angles = vertex_angles(face, lp);
        let (at, along) = turning(face, lp, &angles);
        let sets = four_sets(&at, &along);
        let best = sets.first().map_or(0.0, |s| s.1);
        sets.into_iter()
            .take_while(|s| s.1 <= best + RING_SLACK)
            .take(64)
            .map(|s| s.0)
            .collect::<Vec<_>>()
    };
    let hole_poly: Vec<DVec2> = hole.pts.iter().map(|b| b.uv).collect();
    let uv_of = |lp: &SampledLoop, v: usize| lp.pts[lp.vertex_at[v]].uv;
    let (no, nh) = (outer.vertex_at.len(), hole_ccw.vertex_at.len());
    let mut sets: Vec<(Vec<usize>, Vec<usize>)> = vec![];
    if no == nh {
        // every vertex paired: each block one edge of each loop (offset loops)
        sets.push(((0..no).collect(), (0..nh).collect()));
    }
    for oc in near_best(&outer) {
        for ic in near_best(&hole_ccw) {
            sets.push((oc.to_vec(), ic.to_vec()));
        }
    }
    let mut best: Option<(Vec<usize>, Vec<usize>, f64)> = None;
    for (oc, ic) in sets {
        let n = oc.len();
        for r in 0..n {
            let inner: Vec<usize> = (0..n).map(|k| ic[(k + r) % n]).collect();
            let len: f64 = (0..n)
                .map(|k| uv_of(&outer, oc[k]).distance(uv_of(&hole_ccw, inner[k])))
                .sum::<f64>()
                / n as f64;
            if best.as_ref().is_some_and(|b| b.2 <= len) {
                continue;
            }
            let ok = (0..n).all(|k| {
                cut_inside(
                    &poly,
                    &[&hole_poly],
                    uv_of(&outer, oc[k]),
                    uv_of(&hole_ccw, inner[k]),
                )
            });
            if ok {
                best = Some((oc.clone(), inner, len));
            }
        }
        if best.is_some() && n == no && no == nh {
            break;
        }
    }
    let (oc, inner, _) = best?;
    // the loops must run side by side (a flange round an opening): cuts no longer than a
    // quarter of the hole's perimeter (a side of a square hole), else the blocks would fan out
    // from a small hole (its washer instead)
    let n = oc.len().max(1);
    let p_of = |lp: &SampledLoop, v: usize| lp.pts[lp.vertex_at[v]].p;
    let cut = (0..oc.len())
        .map(|k| p_of(&outer, oc[k]).distance(p_of(&hole_ccw, inner[k])))
        .sum::<f64>()
        / n as f64;
    let m = hole_ccw.pts.len();
    let perimeter: f64 = (0..m)
        .map(|k| hole_ccw.pts[k].p.distance(hole_ccw.pts[(k + 1) % m].p))
        .sum();
    if cut > perimeter / 4.0 {
        return None;
    }
    Some((
        Layout::Ring { outer: oc, inner },
        Split {
            outer,
            hole: Some(hole_ccw),
            inner_holes: vec![],
            inner_uv: vec![],
            at: vec![],
        },
    ))
}

/// The blocks of `face` at element size `size`, or None when one map (or the fallback) is
/// the face's layout. Blocks are numbered from 1: an O-grid's inner block is 1, then the ring
/// blocks in loop order; a ring's blocks in loop order.
pub fn split(face: &Face, size: f64, may_cut: &dyn Fn(usize) -> bool) -> Option<Vec<Face>> {
    split_marked(face, size, may_cut, &|_| false, false).map(|(blocks, _)| blocks)
}

/// Where a face's edge was cut: the face's edge index and the point.
pub(super) type EdgeCut = (usize, DVec3);

/// [`split`], with the points where the face's edges were cut.
fn split_marked(
    face: &Face,
    size: f64,
    may_cut: &dyn Fn(usize) -> bool,
    shared: &dyn Fn(usize) -> bool,
    concave_chords: bool,
) -> Option<(Vec<Face>, Vec<EdgeCut>)> {
    // a concave cut ends on a free edge or at a vertex: one ending on a shared edge runs on
    // through the neighbours as a chord, and on a body of revolution round to the face again
    // a little off, and again (13519 blocks of a 412-face CAx-IF solid); unless the caller
    // says the chords end (a sweep's walls: the target is not among them)
    let own = |e: usize| may_cut(e) && (concave_chords || !shared(e));
    if let Some((_, blocks)) = concave::cut(face, &own) {
        return Some(blocks);
    }
    if let Some(s) = strip::split(face, size, shared, may_cut) {
        return Some(s);
    }
    let (layout, sp) = layout_of(face, size, may_cut)?;
    let mut b = Builder::new(face);
    let lp = &sp.outer;
    let vid = |lp: &SampledLoop, v: usize| face.loop_edge_ends(lp.edges[v]).0;
    let vuv = |lp: &SampledLoop, v: usize| lp.pts[lp.vertex_at[v]].uv;
    match layout {
        Layout::Single | Layout::Strip { .. } => None,
        // split above, or not at all
        Layout::Concave { .. } => None,
        Layout::OGrid { .. } | Layout::Polygon { .. } | Layout::Disc { .. } => {
            // each corner: a loop vertex, or a mark cutting its edge
            let n = sp.at.len();
            let mut marks: Vec<Mark> = vec![];
            let mut corner_is: Vec<Result<usize, usize>> = vec![];
            for &(m, f) in &sp.at {
                match lp.vertex_at.iter().position(|&v| v == m && f == 0.0) {
                    Some(v) => corner_is.push(Err(v)),
                    None => {
                        corner_is.push(Ok(marks.len()));
                        marks.push(Mark::at_sample(lp, m, f)?);
                    }
                }
            }
            let (pieces, starts) = b.cut_loop(lp, &marks);
            let corner = |k: usize| {
                starts.iter().position(|st| match corner_is[k] {
                    Ok(j) => st.mark == Some(j),
                    Err(v) => st.loop_vertex == Some(v),
                })
            };
            let cs: Vec<usize> = (0..n).map(corner).collect::<Option<_>>()?;
            let inner: Vec<(DVec2, usize)> =
                sp.inner_uv.iter().map(|&uv| (uv, b.vertex(uv))).collect();
            let outer: Vec<(DVec2, usize)> = cs
                .iter()
                .map(|&c| (starts[c].uv, starts[c].vertex))
                .collect();
            let radial: Vec<usize> = (0..n).map(|k| b.cut(outer[k], inner[k])).collect();
            // the inner polygon's sides (each one edge, or two halves for a polygon) and blocks
            let (sides, mut blocks) = inner_blocks(&mut b, &inner, n);
            if let Some(first) = blocks.first_mut() {
                first
                    .loops
                    .extend(sp.inner_holes.iter().map(|h| h.edges.clone()));
            }
            let total = if n == 4 { 5 } else { 2 * n };
            for k in 0..n {
                let outer = between(&pieces, cs[k], cs[(k + 1) % n]);
                let ring_sides = [
                    outer,
                    vec![fwd(radial[(k + 1) % n])],
                    reversed_run(sides[k].clone()),
                    vec![back(radial[k])],
                ];
                blocks.push(b.block(ring_sides, blocks.len() + 1, total));
            }
            let cut = marks.iter().map(|m| m.edge_cut(face, lp)).collect();
            Some((blocks, cut))
        }
        Layout::Ring {
            outer: oc,
            inner: ic,
        } => {
            let hole = sp.hole.as_ref()?;
            let n = oc.len();
            let cuts: Vec<usize> = (0..n)
                .map(|k| {
                    b.cut(
                        (vuv(lp, oc[k]), vid(lp, oc[k])),
                        (vuv(hole, ic[k]), vid(hole, ic[k])),
                    )
                })
                .collect();
            // one cut (an annulus of two circles): the block's sides go the whole way round
            let run = |l: &SampledLoop, a: usize, z: usize| match n {
                1 => (0..l.edges.len())
                    .map(|j| l.edges[(a + j) % l.edges.len()])
                    .collect(),
                _ => run(l, a, z),
            };
            let blocks = (0..n)
                .map(|k| {
                    let sides = [
                        run(lp, oc[k], oc[(k + 1) % n]),
                        vec![fwd(cuts[(k + 1) % n])],
                        reversed_run(run(hole, ic[k], ic[(k + 1) % n])),
                        vec![back(cuts[k])],
                    ];
                    b.block(sides, k + 1, n)
                })
                .collect();
            Some((blocks, vec![]))
        }
    }
}

/// The inner polygon of an O-grid (`inner`: its corners' (u,v) and vertices, counter-
/// clockwise): its sides as runs of edges from corner k to k + 1, and its blocks. Four corners
/// are one block; any other number is split at its sides' middles and its centre into n quads,
/// quad k with corners k, the middle of side k, the centre and the middle of side k - 1.
fn inner_blocks(
    b: &mut Builder,
    inner: &[(DVec2, usize)],
    n: usize,
) -> (Vec<Vec<LoopEdge>>, Vec<Face>) {
    if n == 4 {
        let ring: Vec<usize> = (0..4)
            .map(|k| b.cut(inner[k], inner[(k + 1) % 4]))
            .collect();
        let block = b.block(std::array::from_fn(|k| vec![fwd(ring[k])]), 1, 5);
        return (ring.iter().map(|&e| vec![fwd(e)]).collect(), vec![block]);
    }
    let centre_uv = inner.iter().map(|c| c.0).sum::<DVec2>() / n as f64;
    let centre = (centre_uv, b.vertex(centre_uv));
    let mids: Vec<(DVec2, usize)> = (0..n)
        .map(|k| {
            let uv = inner[k].0.lerp(inner[(k + 1) % n].0, 0.5);
            (uv, b.vertex(uv))
        })
        .collect();
    let first: Vec<usize> = (0..n).map(|k| b.cut(inner[k], mids[k])).collect();
    let second: Vec<usize> = (0..n).map(|k| b.cut(mids[k], inner[(k + 1) % n])).collect();
    let spokes: Vec<usize> = (0..n).map(|k| b.cut(mids[k], centre)).collect();
    let sides = (0..n)
        .map(|k| vec![fwd(first[k]), fwd(second[k])])
        .collect();
    let blocks = (0..n)
        .map(|k| {
            let prev = (k + n - 1) % n;
            let quad = [
                vec![fwd(first[k])],
                vec![fwd(spokes[k])],
                vec![back(spokes[prev])],
                vec![fwd(second[prev])],
            ];
            b.block(quad, k + 1, 2 * n)
        })
        .collect();
    (sides, blocks)
}

/// Every face of `faces`, the ones a single map would mesh badly replaced by their blocks,
/// and the faces their cuts run into split along the chords ([`chords`]). A face whose cut
/// cannot be carried into its neighbour (not a 4-sided face) does not cut its shared edges.
pub fn split_faces(faces: &[&Face], size: Option<f64>) -> Vec<Face> {
    split_faces_with(faces, size, false)
}

/// [`split_faces`]; `concave_chords` lets a concave cut end on a shared edge and run on
/// through the neighbours as a chord (`MeshOptions::concave_chords`).
pub fn split_faces_with(faces: &[&Face], size: Option<f64>, concave_chords: bool) -> Vec<Face> {
    use rayon::prelude::*;
    let Some(size) = size else {
        return faces.iter().map(|&f| f.clone()).collect();
    };
    let shared = shared_edges(faces);
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in faces.iter().flat_map(|f| f.vertices.iter()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let tol = crate::options::JOIN_TOL * (hi - lo).length().max(1e-300);
    // a face's blocks depend only on whether it may cut its shared edges (`strict` when its
    // cuts could not be carried across its neighbours) or is kept whole (when they could not
    // be carried even so): each face is split once for each state it reaches, not once a round
    let mut strict: HashSet<usize> = HashSet::new();
    let mut whole: HashSet<usize> = HashSet::new();
    let mut split: Vec<Option<FaceBlocks>> = vec![None; faces.len()];
    for _ in 0..=faces.len() {
        let todo: Vec<usize> = (0..faces.len()).filter(|&k| split[k].is_none()).collect();
        let made: Vec<(usize, FaceBlocks)> = todo
            .into_par_iter()
            .map(|k| {
                let f = faces[k];
                let may_cut = |e: usize| !(strict.contains(&k) && shared[k].contains(&e));
                let found = (!whole.contains(&k))
                    .then(|| {
                        split_marked(
                            f,
                            size,
                            &may_cut,
                            &|e| shared[k].contains(&e),
                            concave_chords,
                        )
                    })
                    .flatten();
                let (blocks, on_shared) = match found {
                    Some((blocks, cut)) => {
                        let on_shared = cut
                            .into_iter()
                            .filter(|(e, _)| shared[k].contains(e))
                            .map(|(_, p)| p)
                            .collect();
                        (blocks, on_shared)
                    }
                    None => (vec![f.clone()], vec![]),
                };
                let analyses = blocks.iter().map(|b| analyse(b, None)).collect();
                let blocks = FaceBlocks {
                    blocks,
                    on_shared,
                    analyses,
                };
                (k, blocks)
            })
            .collect();
        for (k, s) in made {
            split[k] = Some(s);
        }
        let (mut out, mut origin, mut starts, mut analyses) = (vec![], vec![], vec![], vec![]);
        for (k, s) in split.iter().enumerate() {
            let s = s.as_ref().expect("every face split above");
            let first = out.len();
            starts.extend(s.on_shared.iter().map(|&p| (first, p, k)));
            origin.extend(std::iter::repeat_n(k, s.blocks.len()));
            out.extend(s.blocks.iter().cloned());
            analyses.extend(s.analyses.iter().cloned());
        }
        if starts.is_empty() {
            return out;
        }
        let from: Vec<(usize, DVec3)> = starts.iter().map(|&(f, p, _)| (f, p)).collect();
        match chords::propagate(&out, &analyses, &from, tol) {
            Ok(cuts) => return cut_along_chords(out, &origin, &analyses, &cuts),
            Err(failed) => {
                for k in failed.into_iter().map(|n| starts[n].2) {
                    if !strict.insert(k) {
                        whole.insert(k);
                    }
                    split[k] = None;
                }
            }
        }
    }
    faces.iter().map(|&f| f.clone()).collect()
}

/// One face's blocks, the points where its cuts meet its shared edges, and the blocks'
/// analyses.
#[derive(Clone)]
struct FaceBlocks {
    blocks: Vec<Face>,
    on_shared: Vec<DVec3>,
    analyses: Vec<Analysis>,
}

/// Split each face with cuts along them and number every face's blocks afresh.
fn cut_along_chords(
    out: Vec<Face>,
    origin: &[usize],
    analyses: &[Analysis],
    cuts: &[chords::Cuts],
) -> Vec<Face> {
    let mut split: Vec<(usize, Face)> = vec![];
    for (k, f) in out.into_iter().enumerate() {
        let pieces = if cuts[k].is_empty() {
            None
        } else {
            chords::split_grid(&f, &analyses[k], &cuts[k])
        };
        match pieces {
            Some(p) => split.extend(p.into_iter().map(|b| (origin[k], b))),
            None => split.push((origin[k], f)),
        }
    }
    let mut count: std::collections::HashMap<usize, usize> = Default::default();
    for (o, _) in &split {
        *count.entry(*o).or_default() += 1;
    }
    let mut seen: std::collections::HashMap<usize, usize> = Default::default();
    split
        .into_iter()
        .map(|(o, mut f)| {
            let n = count[&o];
            let k = seen.entry(o).or_default();
            *k += 1;
            f.block = (n > 1).then_some((*k, n));
            f
        })
        .collect()
}

/// Per face, its edges whose middle point is also the middle of another face's edge.
pub fn shared_edges(faces: &[&Face]) -> Vec<std::collections::HashSet<usize>> {
    let mut out = vec![std::collections::HashSet::new(); faces.len()];
    for ((fa, ea), (fb, eb)) in shared_edge_pairs(faces) {
        out[fa].insert(ea);
        out[fb].insert(eb);
    }
    out
}

/// Every pair of (face, edge) of different faces whose edges' middle points coincide.
pub fn shared_edge_pairs(faces: &[&Face]) -> Vec<((usize, usize), (usize, usize))> {
    let mids: Vec<Vec<(usize, DVec3)>> = faces
        .iter()
        .map(|f| {
            f.edges
                .iter()
                .enumerate()
                .map(|(e, edge)| {
                    let (a, b) = edge.curve.range();
                    let (p0, p1) = (f.vertices[edge.vertices.0], f.vertices[edge.vertices.1]);
                    let ta = edge.curve.nearest_param(p0, Some(a)).unwrap_or(a);
                    let tb = edge.curve.nearest_param(p1, Some(b)).unwrap_or(b);
                    let tb = if edge.vertices.0 == edge.vertices.1 {
                        b
                    } else {
                        tb
                    };
                    (e, edge.curve.eval(0.5 * (ta + tb)))
                })
                .collect()
        })
        .collect();
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in mids.iter().flatten().map(|m| m.1) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let tol = crate::options::JOIN_TOL * (hi - lo).length().max(1e-300);
    let mut all: Vec<(f64, usize, usize, DVec3)> = mids
        .iter()
        .enumerate()
        .flat_map(|(f, m)| m.iter().map(move |&(e, p)| (p.x, f, e, p)))
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![];
    for i in 0..all.len() {
        for j in i + 1..all.len() {
            if all[j].0 - all[i].0 > tol {
                break;
            }
            if all[i].1 != all[j].1 && all[i].3.distance(all[j].3) <= tol {
                out.push(((all[i].1, all[i].2), (all[j].1, all[j].2)));
            }
        }
    }
    out
}
