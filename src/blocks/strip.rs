//! Strips: a long narrow 4-sided face whose long sides bend (a flange following a hat's
//! profile) is cut across at every vertex of either long side, to its nearest point on the
//! other, so each block's long sides are matched pieces that bend together; one map of the
//! whole strip pairs them by arc length instead and slants its lines where one side has a
//! fillet and the other a sharp corner. docs/method.md, "Blocks".

use super::build::{back, between, fwd, Builder, Mark};
use super::EdgeCut;
use crate::model::Face;
use crate::param::Chain;
use crate::sides::{analyse, Sides};

/// A face is a strip when its short sides are at most this fraction of its long ones.
const NARROW: f64 = 0.25;

/// One end of a cut on a long side: a loop vertex of the face, or a point inside an edge.
#[derive(Clone, Copy, Debug)]
enum End {
    Vertex(usize),
    Mark(Mark),
}

/// A cut across the strip: where it meets P and Q (their arc fractions) and how.
#[derive(Clone, Copy, Debug)]
struct Cut {
    p: f64,
    q: f64,
    on_p: End,
    on_q: End,
}

/// The cuts of a strip at element size `size`, P to Q, in order along it; empty when the face
/// is no strip or its long sides have no vertex inside them. A foot inside an edge another face
/// shares (`shared`) makes no cut: strips end their cuts at vertices there, so they never cut
/// a neighbour.
fn cuts(
    face: &Face,
    size: f64,
    shared: &dyn Fn(usize) -> bool,
) -> Option<(crate::sides::Analysis, Vec<Cut>)> {
    let an = analyse(face, None);
    let Ok(Sides::Four {
        corners,
        p,
        q,
        r,
        s,
        ..
    }) = &an.sides
    else {
        return None;
    };
    if 0.5 * (r.length() + s.length()) > NARROW * 0.5 * (p.length() + q.length()) {
        return None;
    }
    let lp = &an.outer;
    let nv = lp.vertex_at.len();
    // loop vertices strictly inside P (corner 0 → 1) and inside Q (corner 3 → 2, loop order 2 → 3)
    let inside = |a: usize, b: usize| -> Vec<usize> {
        let len = (b + nv - a) % nv;
        (1..len).map(|k| (a + k) % nv).collect()
    };
    let vertex_p = |v: usize| lp.pts[lp.vertex_at[v]].p;
    let mark_at = |c: &Chain, f: f64| Mark::on_side(lp, c, f);
    let (on_p, on_q) = (
        inside(corners[0], corners[1]),
        inside(corners[2], corners[3]),
    );
    let gap = 0.5 * size;
    // the foot of a vertex on the other side: that side's vertex when one is within half an
    // element of it (the cut then runs vertex to vertex), else a point inside an edge; none
    // at the other side's ends
    let foot = |side: &Chain, verts: &[usize], x: glam::DVec3| -> Option<(f64, End)> {
        let f = side.nearest_fraction(x);
        let near = verts
            .iter()
            .map(|&v| (v, side.nearest_fraction(vertex_p(v))))
            .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()));
        match near {
            Some((v, fv)) if (fv - f).abs() * side.length() < gap => Some((fv, End::Vertex(v))),
            _ if f * side.length() < gap || (1.0 - f) * side.length() < gap => None,
            _ => mark_at(side, f)
                .filter(|m| !shared(lp.edges[m.k].edge))
                .map(|m| (f, End::Mark(m))),
        }
    };
    let mut all: Vec<Cut> = vec![];
    for &v in &on_p {
        if let Some((fq, end)) = foot(q, &on_q, vertex_p(v)) {
            all.push(Cut {
                p: p.nearest_fraction(vertex_p(v)),
                q: fq,
                on_p: End::Vertex(v),
                on_q: end,
            });
        }
    }
    for &v in &on_q {
        if let Some((fp, end)) = foot(p, &on_p, vertex_p(v)) {
            all.push(Cut {
                p: fp,
                q: q.nearest_fraction(vertex_p(v)),
                on_p: end,
                on_q: End::Vertex(v),
            });
        }
    }
    let (lp_len, lq_len) = (p.length(), q.length());
    let mark = |on_p: bool, f: f64| mark_at(if on_p { p } else { q }, f);
    let kept = choose(all, [lp_len, lq_len], gap, &mark);
    (!kept.is_empty()).then_some((an, kept))
}

/// How many blocks the strip layout makes of `face` (0 when it is no strip).
pub(super) fn blocks(face: &Face, size: f64, shared: &dyn Fn(usize) -> bool) -> usize {
    cuts(face, size, shared).map_or(0, |(_, c)| c.len() + 1)
}

/// The blocks of a strip, and the points where its edges were cut.
pub(super) fn split(
    face: &Face,
    size: f64,
    shared: &dyn Fn(usize) -> bool,
) -> Option<(Vec<Face>, Vec<EdgeCut>)> {
    let (an, cuts) = cuts(face, size, shared)?;
    let Ok(Sides::Four { corners, .. }) = &an.sides else {
        return None;
    };
    let lp = &an.outer;
    let mut marks = vec![];
    for c in &cuts {
        for end in [c.on_p, c.on_q] {
            if let End::Mark(m) = end {
                marks.push(m);
            }
        }
    }
    let mut b = Builder::new(face);
    let (pieces, starts) = b.cut_loop(lp, &marks);
    // the piece each cut end starts, in mark order
    let mut next_mark = 0;
    let mut start_of = |end: End| -> Option<usize> {
        match end {
            End::Vertex(v) => starts.iter().position(|st| st.loop_vertex == Some(v)),
            End::Mark(_) => {
                let j = next_mark;
                next_mark += 1;
                starts.iter().position(|st| st.mark == Some(j))
            }
        }
    };
    let mut ends = vec![];
    for c in &cuts {
        let a = start_of(c.on_p)?;
        let z = start_of(c.on_q)?;
        ends.push((a, z));
    }
    let corner = |v: usize| starts.iter().position(|st| st.loop_vertex == Some(v));
    let (ca, cb, cc, cd) = (
        corner(corners[0])?,
        corner(corners[1])?,
        corner(corners[2])?,
        corner(corners[3])?,
    );
    // cut edges P → Q
    let edges: Vec<usize> = ends
        .iter()
        .map(|&(a, z)| {
            b.cut(
                (starts[a].uv, starts[a].vertex),
                (starts[z].uv, starts[z].vertex),
            )
        })
        .collect();
    let run = |a: usize, z: usize| between(&pieces, a, z);
    let n = cuts.len() + 1;
    let mut blocks = Vec::with_capacity(n);
    for k in 0..n {
        let (p0, q0) = if k == 0 { (ca, cd) } else { ends[k - 1] };
        let (p1, q1) = if k + 1 == n { (cb, cc) } else { ends[k] };
        let right = if k + 1 == n {
            run(cb, cc)
        } else {
            vec![fwd(edges[k])]
        };
        let left = if k == 0 {
            run(cd, ca)
        } else {
            vec![back(edges[k - 1])]
        };
        blocks.push(b.block([run(p0, p1), right, run(q1, q0), left], k + 1, n));
    }
    let cut = marks.iter().map(|m| m.edge_cut(face, lp)).collect();
    Some((blocks, cut))
}

/// One cut per place along the strip, in order along both sides and clear of its ends (see
/// [`cuts`]); `mark(on_p, f)` is the point at fraction `f` of P (or Q).
fn choose(
    mut all: Vec<Cut>,
    [lp_len, lq_len]: [f64; 2],
    gap: f64,
    mark: &dyn Fn(bool, f64) -> Option<Mark>,
) -> Vec<Cut> {
    all.sort_by(|a, b| a.p.total_cmp(&b.p));
    // keep cuts in order along both sides, at least half an element apart on both (a foot
    // next to the other side's vertex is that vertex: the cut runs vertex to vertex)
    // cuts closer than half an element on either side are one cut when they join the same
    // two points (a vertex of each side, found from both), and none when they differ: which of
    // two would be kept depends on the side picked as P, and mirror-image faces (a hat's two
    // end flanges) must be cut alike for their neighbours to conform
    let same = |a: &Cut, b: &Cut| (a.p - b.p).abs() < 1e-9 && (a.q - b.q).abs() < 1e-9;
    let mut groups: Vec<Vec<Cut>> = vec![];
    for c in all {
        match groups.last_mut() {
            Some(g)
                if g.iter().any(|l| {
                    (c.p - l.p).abs() * lp_len < gap || (c.q - l.q).abs() * lq_len < gap
                }) =>
            {
                g.push(c)
            }
            _ => groups.push(vec![c]),
        }
    }
    // a group whose cuts differ but which has one vertex on one side and two or more on the
    // other (a reflex corner facing a fillet) is one cut, from that vertex to the middle of the
    // other side's vertices (the fillet's middle: a point inside an edge, shared or not, so the
    // cut runs on through the neighbour there)
    let distinct = |g: &[Cut], on_p: bool| {
        let mut v: Vec<(usize, f64)> = g
            .iter()
            .filter_map(|c| match (on_p, c.on_p, c.on_q) {
                (true, End::Vertex(v), _) => Some((v, c.p)),
                (false, _, End::Vertex(v)) => Some((v, c.q)),
                _ => None,
            })
            .collect();
        v.sort_by_key(|x| x.0);
        v.dedup_by_key(|x| x.0);
        v
    };
    let mut kept: Vec<Cut> = groups
        .into_iter()
        .filter_map(|g| {
            if g.iter().all(|c| same(c, &g[0])) {
                return Some(g[0]);
            }
            let (vp, vq) = (distinct(&g, true), distinct(&g, false));
            let mid = |v: &[(usize, f64)]| {
                let (lo, hi) = v
                    .iter()
                    .fold((1.0f64, 0.0f64), |(lo, hi), x| (lo.min(x.1), hi.max(x.1)));
                0.5 * (lo + hi)
            };
            match (vp.len(), vq.len()) {
                (1, n) if n >= 2 => {
                    let f = mid(&vq);
                    mark(false, f).map(|m| Cut {
                        p: vp[0].1,
                        q: f,
                        on_p: End::Vertex(vp[0].0),
                        on_q: End::Mark(m),
                    })
                }
                (n, 1) if n >= 2 => {
                    let f = mid(&vp);
                    mark(true, f).map(|m| Cut {
                        p: f,
                        q: vq[0].1,
                        on_p: End::Mark(m),
                        on_q: End::Vertex(vq[0].0),
                    })
                }
                _ => None,
            }
        })
        .collect();
    // and in order along both sides
    let mut order_ok = vec![];
    for c in kept.drain(..) {
        if order_ok.last().is_none_or(|l: &Cut| c.p > l.p && c.q > l.q) {
            order_ok.push(c);
        }
    }
    let mut kept = order_ok;
    kept.retain(|c| (1.0 - c.p) * lp_len >= gap && (1.0 - c.q) * lq_len >= gap);
    kept
}
