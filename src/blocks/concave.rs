//! Concave cuts (docs/method.md, "Concave cuts"): a face whose outer loop has sharp concave
//! corners (an L, a T, a U, a stepped outline) is cut from each, straight on in (u,v) along one
//! of its two edges, to the loop, as submapping does; every piece must have four corners.
//! Of a corner's two cuts the shorter is taken; a corner a cut already ends at needs none.

use super::build::{back, fwd, Builder, Mark};
use super::turning::cut_inside;
use super::EdgeCut;
use crate::geometry::model::{Face, LoopEdge};
use crate::geometry::param::SampledLoop;
use crate::tfi::sides::vertex_angles;
use glam::DVec2;

/// A loop vertex whose interior angle exceeds this (degrees) is a concave corner to cut.
const CONCAVE_DEG: f64 = 200.0;
/// Where a piece's boundary turns by more than this (degrees) it has a corner; where it
/// turns back by more, the piece is no map's.
const CORNER_TURN_DEG: f64 = 30.0;

/// Where a cut ends: a loop vertex, or a fraction of the way from a loop sample to the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CutEnd {
    Vertex(usize),
    Sample(usize, f64),
}

/// The cuts of `lp` (counter-clockwise): from each concave loop vertex to where its shorter
/// straight continuation meets the loop. None when the loop has no sharp concave corner or a
/// corner has no cut that may be made.
pub(super) fn plan(
    face: &Face,
    lp: &SampledLoop,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<Vec<(usize, CutEnd)>> {
    let angles = vertex_angles(face, lp);
    let concave: Vec<usize> = (0..angles.len())
        .filter(|&k| angles[k] > CONCAVE_DEG)
        .collect();
    if concave.is_empty() {
        return None;
    }
    let n = lp.pts.len();
    let uv: Vec<DVec2> = lp.pts.iter().map(|b| b.uv).collect();
    let (lo, hi) = uv.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let tol = 1e-6 * (hi - lo).length().max(f64::MIN_POSITIVE);
    let surf = face.surface.as_ref();
    let mut cuts: Vec<(usize, CutEnd, DVec2)> = vec![];
    for &k in &concave {
        let at = lp.vertex_at[k];
        if cuts.iter().any(|c| c.1 == CutEnd::Vertex(k) || c.0 == k) {
            continue;
        }
        let p = uv[at];
        let dirs = [p - uv[(at + n - 1) % n], p - uv[(at + 1) % n]];
        let mut best: Option<(f64, CutEnd, DVec2)> = None;
        for d in dirs {
            let Some((end, q)) = cast(lp, &uv, at, p, d, tol) else {
                continue;
            };
            if let CutEnd::Sample(m, f) = end {
                let mark = Mark::at_sample(lp, m, f)?;
                if !may_cut(lp.edges[mark.k].edge) {
                    continue;
                }
            }
            if !cut_inside(&uv, &[], p, q) {
                continue;
            }
            let len = surf.eval(p).distance(surf.eval(q));
            if best.as_ref().is_none_or(|b| len < b.0) {
                best = Some((len, end, q));
            }
        }
        let (_, end, q) = best?;
        // a cut may not cross one made before
        let a = p;
        if cuts
            .iter()
            .any(|c| crosses(a, q, uv[lp.vertex_at[c.0]], c.2, tol))
        {
            return None;
        }
        cuts.push((k, end, q));
    }
    Some(cuts.into_iter().map(|c| (c.0, c.1)).collect())
}

/// Whether segments ab and cd cross inside both (a shared end is no crossing).
fn crosses(a: DVec2, b: DVec2, c: DVec2, d: DVec2, tol: f64) -> bool {
    let cross = |u: DVec2, v: DVec2| u.x * v.y - u.y * v.x;
    let (r, s) = (b - a, d - c);
    let den = cross(r, s);
    if den.abs() <= f64::MIN_POSITIVE {
        return false;
    }
    let t = cross(c - a, s) / den;
    let u = cross(c - a, r) / den;
    let e = tol / r.length().max(s.length()).max(f64::MIN_POSITIVE);
    t > e && t < 1.0 - e && u > e && u < 1.0 - e
}

/// The first point where the ray from sample `at` (at `p`) along `d` meets the loop, not on
/// the two segments at `at`: a loop vertex when it lands within `tol` of one.
fn cast(
    lp: &SampledLoop,
    uv: &[DVec2],
    at: usize,
    p: DVec2,
    d: DVec2,
    tol: f64,
) -> Option<(CutEnd, DVec2)> {
    let n = uv.len();
    let d = d.try_normalize()?;
    let cross = |u: DVec2, v: DVec2| u.x * v.y - u.y * v.x;
    let mut best: Option<(f64, usize, f64)> = None;
    for i in 0..n {
        if i == at || (i + 1) % n == at {
            continue;
        }
        let (a, b) = (uv[i], uv[(i + 1) % n]);
        let e = b - a;
        let den = cross(d, e);
        if den.abs() <= f64::MIN_POSITIVE {
            continue;
        }
        let s = cross(a - p, e) / den;
        let u = cross(a - p, d) / den;
        if s > tol && (-1e-12..=1.0 + 1e-12).contains(&u) && best.is_none_or(|b| s < b.0) {
            best = Some((s, i, u.clamp(0.0, 1.0)));
        }
    }
    let (s, i, u) = best?;
    let q = p + d * s;
    for (k, &v) in lp.vertex_at.iter().enumerate() {
        if uv[v].distance(q) <= tol {
            return Some((CutEnd::Vertex(k), uv[v]));
        }
    }
    let (m, f) = if u >= 1.0 - 1e-9 {
        ((i + 1) % n, 0.0)
    } else {
        (i, u)
    };
    Some((CutEnd::Sample(m, f), q))
}

/// A face's blocks and where its edges were cut.
type Blocks = (Vec<Face>, Vec<EdgeCut>);

/// The cuts of a face without holes ([`plan`]) and its blocks ([`split`]), when its outer
/// loop has sharp concave corners, every one may be cut and every piece has four corners.
pub(super) fn cut(
    face: &Face,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<(Vec<(usize, CutEnd)>, Blocks)> {
    let (outer, holes) = super::turning::oriented_loops(face)?;
    if !holes.is_empty() {
        return None;
    }
    let cuts = plan(face, &outer, may_cut)?;
    let blocks = split(face, &outer, &cuts)?;
    Some((cuts, blocks))
}

/// A piece of the boundary of a region: a piece of the cut loop, or a cut (its edge, and
/// whether it is run from its first end).
#[derive(Clone, Copy)]
enum Part {
    Loop(usize),
    Cut(usize, bool),
}

/// The blocks of `face` cut along `cuts` ([`plan`]) from its outer loop `lp`, and where its
/// edges were cut; None when a piece has not four corners.
pub(super) fn split(
    face: &Face,
    lp: &SampledLoop,
    cuts: &[(usize, CutEnd)],
) -> Option<(Vec<Face>, Vec<EdgeCut>)> {
    let mut b = Builder::new(face);
    let n = lp.pts.len();
    let mut marks: Vec<Mark> = vec![];
    let mut mark_pos: Vec<f64> = vec![];
    for &(_, end) in cuts {
        if let CutEnd::Sample(m, f) = end {
            marks.push(Mark::at_sample(lp, m, f)?);
            mark_pos.push(m as f64 + f);
        }
    }
    let (pieces, starts) = b.cut_loop(lp, &marks);
    let np = pieces.len();
    // each start's place along the samples
    let pos: Vec<f64> = starts
        .iter()
        .map(|s| match (s.loop_vertex, s.mark) {
            (Some(k), _) => lp.vertex_at[k] as f64,
            (_, Some(j)) => mark_pos[j],
            _ => 0.0,
        })
        .collect();
    let start_of_vertex = |k: usize| starts.iter().position(|s| s.loop_vertex == Some(k));
    // the cuts as edges between starts
    let mut chord: Vec<Option<(usize, usize, bool)>> = vec![None; np];
    let mut mark_no = 0;
    for &(k, end) in cuts {
        let a = start_of_vertex(k)?;
        let z = match end {
            CutEnd::Vertex(v) => start_of_vertex(v)?,
            CutEnd::Sample(..) => {
                mark_no += 1;
                starts.iter().position(|s| s.mark == Some(mark_no - 1))?
            }
        };
        if chord[a].is_some() || chord[z].is_some() {
            return None;
        }
        let e = b.cut(
            (starts[a].uv, starts[a].vertex),
            (starts[z].uv, starts[z].vertex),
        );
        chord[a] = Some((z, e, true));
        chord[z] = Some((a, e, false));
    }
    // the (u,v) polyline of a loop piece, from its start to the next
    let uv_at = |x: f64| {
        let i = x.floor() as usize % n;
        lp.pts[i].uv.lerp(lp.pts[(i + 1) % n].uv, x - x.floor())
    };
    let polyline = |i: usize| -> Vec<DVec2> {
        let (a, mut z) = (pos[i], pos[(i + 1) % np]);
        if z <= a {
            z += n as f64;
        }
        let mut out = vec![uv_at(a)];
        let mut s = a.floor() + 1.0;
        while s < z - 1e-9 {
            out.push(uv_at(s));
            s += 1.0;
        }
        out.push(uv_at(z));
        out
    };
    // trace the regions: along the loop, and across at every cut met
    let mut seen = vec![false; np];
    let mut regions: Vec<Vec<(Part, Vec<DVec2>)>> = vec![];
    for first in 0..np {
        if seen[first] {
            continue;
        }
        let mut parts = vec![];
        let mut cur = first;
        for _ in 0..=2 * np {
            seen[cur] = true;
            parts.push((Part::Loop(cur), polyline(cur)));
            let s = (cur + 1) % np;
            let next = match chord[s] {
                Some((t, e, ahead)) => {
                    parts.push((Part::Cut(e, ahead), vec![starts[s].uv, starts[t].uv]));
                    t
                }
                None => s,
            };
            if next == first {
                break;
            }
            if seen[next] {
                return None;
            }
            cur = next;
        }
        regions.push(parts);
    }
    let total = regions.len();
    let mut blocks = vec![];
    for (r, parts) in regions.iter().enumerate() {
        let sides = four_sides(face, parts, &pieces)?;
        blocks.push(b.block(sides, r + 1, total));
    }
    let cut = marks.iter().map(|mk| mk.edge_cut(face, lp)).collect();
    Some((blocks, cut))
}

/// A region's boundary as the four sides of a block: its parts grouped between the four
/// junctions where it turns by more than [`CORNER_TURN_DEG`]; None when it has other than
/// four, or turns back by more than that somewhere.
fn four_sides(
    face: &Face,
    parts: &[(Part, Vec<DVec2>)],
    pieces: &[LoopEdge],
) -> Option<[Vec<LoopEdge>; 4]> {
    let surf = face.surface.as_ref();
    let turn = |at: DVec2, a: DVec2, z: DVec2| {
        let d = surf.derivs(at);
        let (t_in, t_out) = (d.su * a.x + d.sv * a.y, d.su * z.x + d.sv * z.y);
        let nrm = d.su.cross(d.sv).normalize_or_zero();
        t_in.cross(t_out)
            .dot(nrm)
            .atan2(t_in.dot(t_out))
            .to_degrees()
    };
    let m = parts.len();
    let mut corner = vec![false; m];
    for j in 0..m {
        let (pa, pz) = (&parts[j].1, &parts[(j + 1) % m].1);
        let a = pa[pa.len() - 1] - pa[pa.len() - 2];
        let z = pz[1] - pz[0];
        let t = turn(pz[0], a, z);
        if t < -CORNER_TURN_DEG {
            return None;
        }
        // the corner is at the start of part j + 1
        corner[(j + 1) % m] = t > CORNER_TURN_DEG;
    }
    let cs: Vec<usize> = (0..m).filter(|&j| corner[j]).collect();
    if cs.len() != 4 {
        return None;
    }
    let edge = |p: Part| -> LoopEdge {
        match p {
            Part::Loop(i) => pieces[i],
            Part::Cut(e, true) => fwd(e),
            Part::Cut(e, false) => back(e),
        }
    };
    let side = |c: usize| -> Vec<LoopEdge> {
        let (a, z) = (cs[c], cs[(c + 1) % 4]);
        let len = (z + m - a) % m;
        (0..len).map(|k| edge(parts[(a + k) % m].0)).collect()
    };
    Some([side(0), side(1), side(2), side(3)])
}
