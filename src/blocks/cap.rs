//! Round strip ends: a strip whose end side is an arc tangent to one long side (a flange's
//! rounded tip) has a corner there at 180°, and its end block's grid folds flat. The end is
//! cut off from the tangent corner T straight across to its foot F on the other long side,
//! and the piece between the cut, the arc and the other long side (three corners near 90°,
//! a quarter disc) becomes three blocks meeting at an inner point G, as a triangle is split
//! into three quads. docs/method.md, "Blocks".

use super::build::{back, between, fwd, inside, Builder, Cut, End, Mark, Start};
use super::turning::cut_inside;
use crate::geometry::model::LoopEdge;
use crate::geometry::param::{Chain, SampledLoop};
use crate::tfi::sides::{Analysis, Sides};
use glam::DVec2;

/// A long side's end corner this smooth (degrees) or smoother is tangent to the end side.
pub(super) const SMOOTH: f64 = 150.0;
/// The end's other corner is within this many degrees of 90°.
const SQUARE: f64 = 30.0;
/// The end side is round when it is this much longer than its chord.
pub(super) const ROUND: f64 = 1.05;
/// G sits at F + INNER (T − F) + INNER (X − F), and the marks on F's two sides at MID of
/// their length from F: in a quarter disc the three blocks then meet at 120° ± 2° at G.
const INNER: f64 = 0.35;
const MID: f64 = 0.44;

/// A round end of a strip (see the module notes).
#[derive(Clone, Copy, Debug)]
pub(super) struct Cap {
    /// 0: the end at corners A and D (side R); 1: at B and C (side S).
    pub end: usize,
    /// The tangent corner T is on P (else on Q).
    pub tangent_on_p: bool,
    /// F, on the other long side.
    pub foot: End,
    /// A point of the other long side between the end's other corner X and F.
    pub long_mid: End,
    /// The middle of the end side.
    pub end_mid: End,
    /// G and the middle of the cut T → F, in (u,v).
    pub g: DVec2,
    pub cut_mid: DVec2,
}

/// A point at fraction `f` of `side`: one of `verts` (loop vertices inside it) within `tol`
/// of it, else a mark inside an edge no other face shares.
fn point_at(
    lp: &SampledLoop,
    side: &Chain,
    verts: &[usize],
    f: f64,
    tol: f64,
    shared: &dyn Fn(usize) -> bool,
) -> Option<(End, DVec2)> {
    let len = side.length();
    let near = verts
        .iter()
        .map(|&v| (v, side.nearest_fraction(lp.pts[lp.vertex_at[v]].p)))
        .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()));
    if let Some((v, _)) = near.filter(|&(_, fv)| (fv - f).abs() * len < tol) {
        return Some((End::Vertex(v), lp.pts[lp.vertex_at[v]].uv));
    }
    let m = Mark::on_side(lp, side, f).filter(|m| !shared(lp.edges[m.k].edge))?;
    Some((End::Mark(m), m.uv))
}

/// The round ends of a strip cut by `cuts` at element size `size` (index 0: the end at A, D).
pub(super) fn find(
    an: &Analysis,
    cuts: &[Cut],
    size: f64,
    shared: &dyn Fn(usize) -> bool,
) -> [Option<Cap>; 2] {
    [0, 1].map(|end| find_end(an, cuts, size, shared, end))
}

fn find_end(
    an: &Analysis,
    cuts: &[Cut],
    size: f64,
    shared: &dyn Fn(usize) -> bool,
    end: usize,
) -> Option<Cap> {
    let Ok(Sides::Four {
        corners,
        p,
        q,
        r,
        s,
    }) = &an.sides
    else {
        return None;
    };
    let lp = &an.outer;
    let nv = lp.vertex_at.len();
    let inside = |a: usize, b: usize| inside(nv, a, b);
    // the end's corner on P and on Q, the end side and the loop vertices inside it
    let (pc, qc, end_side, end_verts) = match end {
        0 => (corners[0], corners[3], r, inside(corners[3], corners[0])),
        _ => (corners[1], corners[2], s, inside(corners[1], corners[2])),
    };
    let square = |v: usize| (an.angles[v] - 90.0).abs() <= SQUARE;
    let tangent_on_p = if an.angles[pc] >= SMOOTH && square(qc) {
        true
    } else if an.angles[qc] >= SMOOTH && square(pc) {
        false
    } else {
        return None;
    };
    let chord = end_side.pts.first()?.p.distance(end_side.pts.last()?.p);
    if end_side.length() < ROUND * chord {
        return None;
    }
    let (t, other, other_verts) = if tangent_on_p {
        (pc, q, inside(corners[2], corners[3]))
    } else {
        (qc, p, inside(corners[0], corners[1]))
    };
    let (t_uv, t_p) = (lp.pts[lp.vertex_at[t]].uv, lp.pts[lp.vertex_at[t]].p);
    let gap = 0.5 * size;
    let len = other.length();
    let f = other.nearest_fraction(t_p);
    // clear of the end's other corner X and of the strip's first (last) cut on that side
    let next_cut = |c: &Cut| if tangent_on_p { c.q } else { c.p };
    let (x_f, room) = match end {
        0 => (0.0, cuts.first().map_or(1.0, next_cut) - f),
        _ => (1.0, f - cuts.last().map_or(0.0, next_cut)),
    };
    if (f - x_f).abs() * len < gap || room * len < gap {
        return None;
    }
    let (foot, f_uv) = point_at(lp, other, &other_verts, f, gap, shared)?;
    let f = match foot {
        End::Vertex(v) => other.nearest_fraction(lp.pts[lp.vertex_at[v]].p),
        End::Mark(_) => f,
    };
    let (long_mid, lm_uv) = point_at(
        lp,
        other,
        &other_verts,
        f + MID * (x_f - f),
        0.25 * size,
        shared,
    )?;
    let (end_mid, em_uv) = point_at(lp, end_side, &end_verts, 0.5, 0.25 * size, shared)?;
    let x_uv = other.point_at(x_f).uv;
    let g = f_uv + INNER * (t_uv - f_uv) + INNER * (x_uv - f_uv);
    let cut_mid = f_uv.lerp(t_uv, MID);
    let poly: Vec<DVec2> = lp.pts.iter().map(|b| b.uv).collect();
    let ok = cut_inside(&poly, &[], t_uv, f_uv)
        && [cut_mid, lm_uv, em_uv]
            .iter()
            .all(|&m| cut_inside(&poly, &[], g, m));
    ok.then_some(Cap {
        end,
        tangent_on_p,
        foot,
        long_mid,
        end_mid,
        g,
        cut_mid,
    })
}

/// The cut across a strip at a cap, as the end block's side runs: (P end, Q end) of the end
/// block moved to F, and the cut's two edges in the block's loop order, with the middle's
/// vertex.
pub(super) struct CapCut {
    pub ends: (usize, usize),
    pub halves: [usize; 2],
    pub mid: usize,
}

/// Where the end block of a strip ends on P and Q with `cap` (start indices): `corner_p`,
/// `corner_q` are its corners there without the cap; and the cut's two edges, made in `b`.
pub(super) fn cut(
    b: &mut Builder,
    starts: &[Start],
    cap: &Cap,
    foot: usize,
    (corner_p, corner_q): (usize, usize),
) -> CapCut {
    let ends = if cap.tangent_on_p {
        (corner_p, foot)
    } else {
        (foot, corner_q)
    };
    let mid = (cap.cut_mid, b.vertex(cap.cut_mid));
    let at = |s: usize| (starts[s].uv, starts[s].vertex);
    // end 0: the block's left side runs Q → P; end 1: its right side runs P → Q
    let (from, to) = match cap.end {
        0 => (ends.1, ends.0),
        _ => (ends.0, ends.1),
    };
    let halves = [b.cut(at(from), mid), b.cut(mid, at(to))];
    CapCut {
        ends,
        halves,
        mid: mid.1,
    }
}

/// The three blocks' sides of `cap`, whose cut `cc` the end block runs along; `at` are the
/// starts of F, the long middle and the end middle; `x` the start of the end's other corner.
pub(super) fn blocks(
    b: &mut Builder,
    pieces: &[LoopEdge],
    starts: &[Start],
    cap: &Cap,
    cc: &CapCut,
    [foot, long_mid, end_mid]: [usize; 3],
    x: usize,
) -> [[Vec<LoopEdge>; 4]; 3] {
    // the cap's corners u → w → X in loop order, u → w along the cut (reversed)
    let (u, w) = match cap.end {
        0 => (cc.ends.0, cc.ends.1),
        _ => (cc.ends.1, cc.ends.0),
    };
    let foot_is_u = u == foot;
    let (m1, m2) = if foot_is_u {
        (end_mid, long_mid)
    } else {
        (long_mid, end_mid)
    };
    let [h0, h1] = cc.halves;
    let halves: [[Vec<LoopEdge>; 2]; 3] = [
        [vec![back(h1)], vec![back(h0)]],
        [between(pieces, w, m1), between(pieces, m1, x)],
        [between(pieces, x, m2), between(pieces, m2, u)],
    ];
    let gv = b.vertex(cap.g);
    let mid_of = |s: usize| (starts[s].uv, starts[s].vertex);
    let mids = [(cap.cut_mid, cc.mid), mid_of(m1), mid_of(m2)];
    let spokes: [usize; 3] = std::array::from_fn(|k| b.cut((cap.g, gv), mids[k]));
    std::array::from_fn(|i| {
        let prev = (i + 2) % 3;
        [
            halves[i][0].clone(),
            vec![back(spokes[i])],
            vec![fwd(spokes[prev])],
            halves[prev][1].clone(),
        ]
    })
}
