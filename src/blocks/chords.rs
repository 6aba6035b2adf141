//! Chords: where a block's corner cuts an edge another face shares, that face is cut too,
//! along its Coons iso-line from the point to its opposite side, and so on into the next face
//! until the line reaches a free edge or a corner. Every block then meets its neighbours along
//! whole sides (or sides made of whole pieces), which the shell plan can make conform.
//! docs/method.md, "Blocks".

use super::build::{back, between, fwd, Builder, Mark};
use crate::geometry::model::Face;
use crate::geometry::param::Chain;
use crate::tfi::coons::Coons;
use crate::tfi::sides::{Analysis, Sides};
use glam::DVec3;

/// Where a 4-sided face is cut: Coons s fractions (lines from P to Q) and t fractions (from R
/// to S).
#[derive(Clone, Debug, Default)]
pub(super) struct Cuts {
    pub s: Vec<f64>,
    pub t: Vec<f64>,
}

impl Cuts {
    pub fn is_empty(&self) -> bool {
        self.s.is_empty() && self.t.is_empty()
    }
}

/// A fraction this near a side's end is the end (a corner: the chord stops there).
const END: f64 = 1e-6;
/// Samples along each segment of an iso-line cut.
const ISO_SAMPLES: usize = 32;

fn four(an: &Analysis) -> Option<[&Chain; 4]> {
    match &an.sides {
        Ok(Sides::Four { p, q, r, s, .. }) => Some([p, q, r, s]),
        _ => None,
    }
}

/// The side of a 4-sided face that `p` lies on inside (not at an end): side index (P, Q, R, S)
/// and arc fraction.
fn on_side(an: &Analysis, p: DVec3, tol: f64) -> Option<(usize, f64)> {
    let sides = four(an)?;
    sides.iter().enumerate().find_map(|(k, c)| {
        let f = c.nearest_fraction(p);
        let near = tol + sagitta(c, f);
        (c.point_at(f).p.distance(p) <= near && f > END && f < 1.0 - END).then_some((k, f))
    })
}

/// How far the chain's polyline may lie off its curve about fraction `f`: twice the sagitta
/// of an arc through its samples there (a cut point is on the curve, the side's samples are
/// chords of it: 3e-3 on a circle of radius 25).
fn sagitta(c: &Chain, f: f64) -> f64 {
    let n = c.pts.len();
    if n < 3 {
        return 0.0;
    }
    let at = f * c.length();
    let k = c.arc.partition_point(|&a| a < at).clamp(1, n - 2);
    let (a, b, d) = (c.pts[k - 1].p, c.pts[k].p, c.pts[k + 1].p);
    let (u, v) = (b - a, d - b);
    let turn = u.cross(v).length().atan2(u.dot(v));
    0.25 * u.length().max(v.length()) * turn
}

/// The box round a 4-sided face's sides, widened by `pad`; None for any other face.
fn side_box(an: &Analysis, pad: f64) -> Option<(DVec3, DVec3)> {
    let sides = four(an)?;
    let (lo, hi) = sides.iter().flat_map(|c| c.pts.iter()).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.p), hi.max(b.p)),
    );
    let pad = DVec3::splat(pad + 1e-3 * (hi - lo).length());
    Some((lo - pad, hi + pad))
}

/// Carry a chord from each of `starts` (a point on a boundary, the face it comes from) across
/// the 4-sided faces. Returns each face's cuts, or every start that lands on no face that can
/// take it (the caller then does not cut those edges, all in one go: one at a time, a file of
/// 2000 faces went round the whole split once a failure).
pub(super) fn propagate(
    faces: &[Face],
    analyses: &[Analysis],
    starts: &[(usize, DVec3)],
    tol: f64,
) -> Result<Vec<Cuts>, Vec<usize>> {
    let mut cuts = vec![Cuts::default(); faces.len()];
    // a face is only looked at where its sides' box holds the point
    let boxes: Vec<Option<(DVec3, DVec3)>> = analyses.iter().map(|a| side_box(a, tol)).collect();
    let holds = |h: usize, p: DVec3| {
        boxes[h].is_some_and(|(lo, hi)| p.cmpge(lo).all() && p.cmple(hi).all())
    };
    let mut failed = vec![];
    for (n, &(from, p0)) in starts.iter().enumerate() {
        let (mut from, mut p) = (from, p0);
        let mut first = true;
        for _ in 0..=4 * faces.len() {
            let next = (0..faces.len())
                .filter(|&h| h != from && holds(h, p))
                .find_map(|h| on_side(&analyses[h], p, tol).map(|(k, f)| (h, k, f)));
            let Some((h, k, f)) = next else {
                if first {
                    failed.push(n);
                }
                break;
            };
            first = false;
            let list = if k < 2 {
                &mut cuts[h].s
            } else {
                &mut cuts[h].t
            };
            if list.iter().any(|&x| (x - f).abs() < 1e-9) {
                break;
            }
            list.push(f);
            // on to the opposite side at the same fraction
            let Some(sides) = four(&analyses[h]) else {
                failed.push(n);
                break;
            };
            let opposite = sides[k ^ 1].point_at(f);
            p = match opposite.seg {
                Some((e, t, _)) => faces[h].edges[e].curve.eval(t),
                None => opposite.p,
            };
            from = h;
        }
    }
    if !failed.is_empty() {
        return Err(failed);
    }
    for c in &mut cuts {
        c.s.sort_by(f64::total_cmp);
        c.t.sort_by(f64::total_cmp);
    }
    Ok(cuts)
}

/// Split a 4-sided face along its cuts into a grid of blocks, row by row from corner A.
#[allow(clippy::needless_range_loop)] // (i, j) index the grid of nodes, edges and pieces alike
pub(super) fn split_grid(face: &Face, an: &Analysis, cuts: &Cuts) -> Option<Vec<Face>> {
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
    let coons = Coons::new(p.clone(), q.clone(), r.clone(), s.clone());
    let mut b = Builder::new(face);
    // marks on the loop: P and Q at every s cut, R and S at every t cut
    let mark_at = |c: &Chain, f: f64| Mark::on_side(lp, c, f);
    let mut marks = vec![];
    for &f in &cuts.s {
        marks.push(mark_at(p, f)?);
        marks.push(mark_at(q, f)?);
    }
    for &f in &cuts.t {
        marks.push(mark_at(r, f)?);
        marks.push(mark_at(s, f)?);
    }
    let (pieces, starts) = b.cut_loop(lp, &marks);
    let start_of_vertex = |v: usize| starts.iter().position(|st| st.loop_vertex == Some(v));
    let start_of_mark = |m: usize| starts.iter().position(|st| st.mark == Some(m));
    let ss: Vec<f64> = [0.0]
        .into_iter()
        .chain(cuts.s.iter().copied())
        .chain([1.0])
        .collect();
    let ts: Vec<f64> = [0.0]
        .into_iter()
        .chain(cuts.t.iter().copied())
        .chain([1.0])
        .collect();
    let (ni, nj) = (ss.len() - 1, ts.len() - 1);
    // the piece each boundary node starts, and every node's vertex
    let mut start_at = vec![vec![None; nj + 1]; ni + 1];
    let c = corners.map(start_of_vertex);
    start_at[0][0] = c[0];
    start_at[ni][0] = c[1];
    start_at[ni][nj] = c[2];
    start_at[0][nj] = c[3];
    for i in 1..ni {
        start_at[i][0] = start_of_mark(2 * (i - 1));
        start_at[i][nj] = start_of_mark(2 * (i - 1) + 1);
    }
    let base = 2 * cuts.s.len();
    for j in 1..nj {
        start_at[0][j] = start_of_mark(base + 2 * (j - 1));
        start_at[ni][j] = start_of_mark(base + 2 * (j - 1) + 1);
    }
    let mut vertex = vec![vec![0; nj + 1]; ni + 1];
    for i in 0..=ni {
        for j in 0..=nj {
            let boundary = i == 0 || j == 0 || i == ni || j == nj;
            vertex[i][j] = if boundary {
                starts[start_at[i][j]?].vertex
            } else {
                b.vertex(coons.eval(ss[i], ts[j]))
            };
        }
    }
    let (along_s, along_t) = iso_edges(&mut b, &coons, &ss, &ts, &vertex);
    let run = |a: usize, z: usize| between(&pieces, a, z);
    let total = ni * nj;
    let mut blocks = Vec::with_capacity(total);
    for j in 0..nj {
        for i in 0..ni {
            let bottom = if j == 0 {
                run(start_at[i][0]?, start_at[i + 1][0]?)
            } else {
                vec![fwd(along_s[i][j])]
            };
            let right = if i + 1 == ni {
                run(start_at[ni][j]?, start_at[ni][j + 1]?)
            } else {
                vec![fwd(along_t[i + 1][j])]
            };
            let top = if j + 1 == nj {
                run(start_at[i + 1][nj]?, start_at[i][nj]?)
            } else {
                vec![back(along_s[i][j + 1])]
            };
            let left = if i == 0 {
                run(start_at[0][j + 1]?, start_at[0][j]?)
            } else {
                vec![back(along_t[i][j])]
            };
            blocks.push(b.block([bottom, right, top, left], blocks.len() + 1, total));
        }
    }
    Some(blocks)
}

/// The iso-line edges inside a face cut into a grid at fractions `ss` × `ts`: along s at each
/// inner t (`[i][j]` from node (i, j) to (i + 1, j)) and along t at each inner s (`[i][j]` from
/// (i, j) to (i, j + 1)).
#[allow(clippy::needless_range_loop)] // (i, j) index nodes and edges alike
fn iso_edges(
    b: &mut Builder,
    coons: &Coons,
    ss: &[f64],
    ts: &[f64],
    vertex: &[Vec<usize>],
) -> (Vec<Vec<usize>>, Vec<Vec<usize>>) {
    let (ni, nj) = (ss.len() - 1, ts.len() - 1);
    let mut iso = |a: (f64, f64), z: (f64, f64), va: usize, vz: usize| {
        let pts = (0..=ISO_SAMPLES)
            .map(|k| {
                let x = k as f64 / ISO_SAMPLES as f64;
                coons.eval(a.0 + (z.0 - a.0) * x, a.1 + (z.1 - a.1) * x)
            })
            .collect();
        b.path(pts, va, vz)
    };
    let mut along_s = vec![vec![usize::MAX; nj + 1]; ni];
    for j in 1..nj {
        for i in 0..ni {
            along_s[i][j] = iso(
                (ss[i], ts[j]),
                (ss[i + 1], ts[j]),
                vertex[i][j],
                vertex[i + 1][j],
            );
        }
    }
    let mut along_t = vec![vec![usize::MAX; nj]; ni + 1];
    for i in 1..ni {
        for j in 0..nj {
            along_t[i][j] = iso(
                (ss[i], ts[j]),
                (ss[i], ts[j + 1]),
                vertex[i][j],
                vertex[i][j + 1],
            );
        }
    }
    (along_s, along_t)
}
