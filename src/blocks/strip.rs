//! Strips: a long narrow 4-sided face whose long sides bend (a flange following a hat's
//! profile) is cut across at every vertex of either long side, to its nearest point on the
//! other, so each block's long sides are matched pieces that bend together; one map of the
//! whole strip pairs them by arc length instead and slants its lines where one side has a
//! fillet and the other a sharp corner. docs/method.md, "Blocks".

use super::build::{back, between, fwd, inside, start_of, At, Builder, Cut, End, Mark};
use super::{cap, EdgeCut};
use crate::geometry::model::{Face, LoopEdge};
use crate::geometry::param::Chain;
use crate::tfi::sides::{analyse, Analysis, Sides};

/// A face is a strip when its short sides are at most this fraction of its long ones.
const NARROW: f64 = 0.25;

/// A strip's analysis (4-sided), its cuts and its round ends: None when the face has neither.
type Plan = (Analysis, Vec<Cut>, [Option<cap::Cap>; 2]);

/// The strip layout of `face` at element size `size`: a narrow face is cut across, and a
/// round end of any face is capped. A face that is not narrow has no cuts, and its round end
/// may be either pair of opposite sides.
fn plan(
    face: &Face,
    size: f64,
    shared: &dyn Fn(usize) -> bool,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<Plan> {
    let an = round_end_corner(face, analyse(face, None));
    if an.holes > 0 {
        return None;
    }
    // three of its corners must be real (a round end's tangent vertex may be the fourth), two
    // of a narrow one (round at both ends): a smooth outline's corners picked by angle alone
    // are no strip's (its O-grid's instead)
    if let Ok(Sides::Four {
        corners,
        p,
        q,
        r,
        s,
    }) = &an.sides
    {
        let real = corners
            .iter()
            .filter(|&&c| an.angles[c] < crate::tfi::sides::CORNER_MAX_DEG)
            .count();
        let narrow = r.length() + s.length() <= NARROW * (p.length() + q.length());
        if real < if narrow { 2 } else { 3 } {
            return None;
        }
    }
    let cuts = cuts(&an, size, shared, may_cut)?;
    let caps = cap::find(&an, &cuts, size, shared);
    if !cuts.is_empty() || caps.iter().any(Option::is_some) {
        return Some((an, cuts, caps));
    }
    let turned = turned(&an)?;
    let caps = cap::find(&turned, &[], size, shared);
    caps.iter()
        .any(Option::is_some)
        .then_some((turned, vec![], caps))
}

/// The analysis of a 4-sided face with its corners turned by one: S becomes P.
fn turned(an: &Analysis) -> Option<Analysis> {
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
    let sides = Sides::Four {
        corners: [corners[1], corners[2], corners[3], corners[0]],
        p: s.clone(),
        s: q.reversed(),
        q: r.clone(),
        r: p.reversed(),
    };
    Some(Analysis {
        host: Ok(sides.clone()),
        sides: Ok(sides),
        ..an.clone()
    })
}

/// The cuts of a strip at element size `size`, P to Q, in order along it: none when the face
/// is not narrow or its long sides have no vertex inside them; None when it is not 4-sided.
/// A foot inside an edge another face shares (`shared`) makes no cut: strips end their cuts
/// at vertices there, so they never cut a neighbour; only a reflex corner facing a fillet
/// cuts into the fillet's middle, where `may_cut` lets it (the cut then runs on through the
/// neighbour, [`choose`]).
fn cuts(
    an: &Analysis,
    size: f64,
    shared: &dyn Fn(usize) -> bool,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<Vec<Cut>> {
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
        return Some(vec![]);
    }
    let lp = &an.outer;
    let nv = lp.vertex_at.len();
    // loop vertices strictly inside P (corner 0 → 1) and inside Q (corner 3 → 2, loop order 2 → 3)
    let inside = |a: usize, b: usize| inside(nv, a, b);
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
    let mark = |on_p: bool, f: f64| {
        mark_at(if on_p { p } else { q }, f).filter(|m| may_cut(lp.edges[m.k].edge))
    };
    let kept = choose(all, [lp_len, lq_len], gap, &mark);
    Some(kept)
}

/// A 3-sided face one of whose sides runs straight into a round end (a tab: three right
/// angles and a quarter arc tangent to a long side) as a 4-sided one, the tangent vertex its
/// fourth corner, so that end can be capped; any other analysis as it is.
fn round_end_corner(face: &Face, an: Analysis) -> Analysis {
    let Ok(Sides::Three { corners, .. }) = &an.sides else {
        return an;
    };
    let lp = &an.outer;
    let (n, nv) = (lp.pts.len(), lp.vertex_at.len());
    // loop edge k, from vertex k to k + 1, is an arc: longer than its chord
    let round = |k: usize| {
        let (a, b) = (lp.vertex_at[k], lp.vertex_at[(k + 1) % nv]);
        let span = match (b + n - a) % n {
            0 => n,
            s => s,
        };
        let len: f64 = (0..span)
            .map(|j| lp.pts[(a + j) % n].p.distance(lp.pts[(a + j + 1) % n].p))
            .sum();
        len >= cap::ROUND * lp.pts[a].p.distance(lp.pts[b].p)
    };
    let tangent = (0..nv).find(|&v| {
        !corners.contains(&v)
            && an.angles[v] >= cap::SMOOTH
            && ((round(v) && corners.contains(&((v + 1) % nv)))
                || (round((v + nv - 1) % nv) && corners.contains(&((v + nv - 1) % nv))))
    });
    match tangent {
        Some(v) => {
            let mut four = corners.to_vec();
            four.push(v);
            four.sort_unstable();
            let an4 = analyse(face, Some(&four));
            if matches!(an4.sides, Ok(Sides::Four { .. })) {
                an4
            } else {
                an
            }
        }
        None => an,
    }
}

/// How many blocks the strip layout makes of `face`, and how many round ends it caps (None
/// when it is no strip).
pub(super) fn blocks(
    face: &Face,
    size: f64,
    shared: &dyn Fn(usize) -> bool,
) -> Option<(usize, usize)> {
    plan(face, size, shared, &|_| true).map(|(_, c, caps)| {
        let caps = caps.iter().flatten().count();
        (c.len() + 1 + 3 * caps, caps)
    })
}

/// The blocks of a strip, and the points where its edges were cut: one block between
/// consecutive cuts, and three at each round end ([`cap`]).
pub(super) fn split(
    face: &Face,
    size: f64,
    shared: &dyn Fn(usize) -> bool,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<(Vec<Face>, Vec<EdgeCut>)> {
    let (an, cuts, caps) = plan(face, size, shared, may_cut)?;
    let Ok(Sides::Four { corners, .. }) = &an.sides else {
        return None;
    };
    let lp = &an.outer;
    let mut marks = vec![];
    let mut at = |end: End| match end {
        End::Vertex(v) => At::Vertex(v),
        End::Mark(m) => {
            marks.push(m);
            At::Mark(marks.len() - 1)
        }
    };
    let cut_at: Vec<(At, At)> = cuts.iter().map(|c| (at(c.on_p), at(c.on_q))).collect();
    let cap_at: Vec<Option<[At; 3]>> = caps
        .iter()
        .map(|c| c.map(|c| [at(c.foot), at(c.long_mid), at(c.end_mid)]))
        .collect();
    let mut b = Builder::new(face);
    let (pieces, starts) = b.cut_loop(lp, &marks);
    let start = |a: At| start_of(&starts, a);
    let ends: Vec<(usize, usize)> = cut_at
        .iter()
        .map(|&(p, q)| Some((start(p)?, start(q)?)))
        .collect::<Option<_>>()?;
    let [ca, cb, cc, cd] = [0, 1, 2, 3].map(|k| start(At::Vertex(corners[k])));
    let (ca, cb, cc, cd) = (ca?, cb?, cc?, cd?);
    let cap_starts: Vec<Option<[usize; 3]>> = cap_at
        .iter()
        .map(|c| c.map(|c| c.map(start)))
        .map(|c| match c {
            None => Some(None),
            Some([Some(f), Some(l), Some(e)]) => Some(Some([f, l, e])),
            Some(_) => None,
        })
        .collect::<Option<_>>()?;
    // the ends of the strip: its corners, or the cut to a cap's foot
    let mut end_cut = [None, None];
    let corner_pairs = [(ca, cd), (cb, cc)];
    for k in 0..2 {
        if let (Some(c), Some(st)) = (&caps[k], cap_starts[k]) {
            end_cut[k] = Some(cap::cut(&mut b, &starts, c, st[0], corner_pairs[k]));
        }
    }
    let (first, last) = (
        end_cut[0].as_ref().map_or((ca, cd), |c| c.ends),
        end_cut[1].as_ref().map_or((cb, cc), |c| c.ends),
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
    let mut sides: Vec<[Vec<LoopEdge>; 4]> = Vec::with_capacity(n + 6);
    for k in 0..n {
        let (p0, q0) = if k == 0 { first } else { ends[k - 1] };
        let (p1, q1) = if k + 1 == n { last } else { ends[k] };
        let right = match (&end_cut[1], k + 1 == n) {
            (Some(c), true) => c.halves.map(fwd).to_vec(),
            (None, true) => run(cb, cc),
            _ => vec![fwd(edges[k])],
        };
        let left = match (&end_cut[0], k == 0) {
            (Some(c), true) => c.halves.map(fwd).to_vec(),
            (None, true) => run(cd, ca),
            _ => vec![back(edges[k - 1])],
        };
        sides.push([run(p0, p1), right, run(q1, q0), left]);
    }
    // the caps' blocks, before the first block and after the last
    for k in 0..2 {
        let (Some(c), Some(st), Some(cc_)) = (&caps[k], cap_starts[k], &end_cut[k]) else {
            continue;
        };
        let (pc, qc) = corner_pairs[k];
        let x = if c.tangent_on_p { qc } else { pc };
        let three = cap::blocks(&mut b, &pieces, &starts, c, cc_, st, x);
        if k == 0 {
            sides.splice(0..0, three);
        } else {
            sides.extend(three);
        }
    }
    let total = sides.len();
    let blocks = sides
        .into_iter()
        .enumerate()
        .map(|(k, s)| b.block(s, k + 1, total))
        .collect();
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
