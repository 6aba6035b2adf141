//! Washers: rings of structured quads round each hole of a 4-sided face (docs/method.md,
//! "Washers"). Each hole gets a box in the Coons (s,t) of the face's outer loop, the hole
//! with a margin round it; the box's four lines are soft points of the face's pairs, so the
//! face's grid (and every face its chains cross) has lines there. The grid's cells inside the
//! box are taken out and the ring between the box and the hole is meshed instead: the box's
//! nodes joined to as many nodes on the hole by straight lines in (u,v), graded so that the
//! quads grow from the hole's spacing to the box's.

use crate::geometry::geom::FaceSurface;
use crate::geometry::model::Face;
use crate::geometry::param::SampledLoop;
use crate::mesh::quality::quad_quality;
use crate::mesh::{Grid, QuadMesh};
use crate::options::ON_BOUNDARY;
use crate::tfi::coons::Coons;
use glam::{DVec2, DVec3};

/// The margin round a hole inside its box, in element sizes: room for two rings or more.
const MARGIN: f64 = 1.5;
/// A box side nearer the face's side than this (element sizes) is on it.
const TO_SIDE: f64 = 0.6;
/// Lines of different boxes nearer than this (element sizes) are one.
const SAME_LINE: f64 = 0.5;
/// The least gap kept between a hole and its box, in element sizes, once the grid's lines
/// are known (merging with other lines moves a box's lines by up to half the merge tolerance).
const LEAST_GAP: f64 = 0.3;
/// Most rings a washer gets.
const MAX_RINGS: usize = 64;

/// A hole's box in the Coons (s,t) of the face: `s` from its left to its right line, `t` from
/// bottom to top; the hole's own extent `hole_s`, `hole_t`.
#[derive(Clone, Debug)]
pub(crate) struct HoleBox {
    pub hole: usize,
    pub s: [f64; 2],
    pub t: [f64; 2],
    pub hole_s: [f64; 2],
    pub hole_t: [f64; 2],
    /// 3D length of a unit of s and of t near the hole.
    scale: [f64; 2],
}

/// Each hole's box, or why the holes cannot have washers in this face at element size `size`
/// (a hole outside the outer loop's patch, too near its side, holes too near each other).
pub(crate) fn boxes(
    holes: &[SampledLoop],
    coons: &Coons,
    surf: &dyn FaceSurface,
    size: f64,
) -> Result<Vec<HoleBox>, String> {
    let mut out: Vec<HoleBox> = Vec::with_capacity(holes.len());
    for (k, lp) in holes.iter().enumerate() {
        let st: Vec<DVec2> = lp
            .pts
            .iter()
            .map(|b| {
                let inv = coons.inverse(b.uv);
                if inv.converged {
                    Ok(inv.st)
                } else {
                    Err(format!(
                        "hole {} is not inside the face's four sides",
                        k + 1
                    ))
                }
            })
            .collect::<Result<_, _>>()?;
        let lo = st
            .iter()
            .fold(DVec2::splat(f64::INFINITY), |a, &b| a.min(b));
        let hi = st
            .iter()
            .fold(DVec2::splat(f64::NEG_INFINITY), |a, &b| a.max(b));
        if lo.min_element() <= 0.0 || hi.max_element() >= 1.0 {
            return Err(format!(
                "hole {} touches or crosses the face's sides",
                k + 1
            ));
        }
        let mid = 0.5 * (lo + hi);
        let h = 1e-3;
        let at = |s: f64, t: f64| surf.eval(coons.eval(s, t));
        let scale = [
            at(mid.x + h, mid.y).distance(at(mid.x - h, mid.y)) / (2.0 * h),
            at(mid.x, mid.y + h).distance(at(mid.x, mid.y - h)) / (2.0 * h),
        ];
        if !(scale[0] > 0.0 && scale[1] > 0.0) {
            return Err(format!("the face's patch is degenerate at hole {}", k + 1));
        }
        let ms = MARGIN * size / scale[0];
        let mt = MARGIN * size / scale[1];
        let side = |x: f64, sc: f64| {
            if x * sc < TO_SIDE * size {
                0.0
            } else if (1.0 - x) * sc < TO_SIDE * size {
                1.0
            } else {
                x
            }
        };
        out.push(HoleBox {
            hole: k,
            s: [side(lo.x - ms, scale[0]), side(hi.x + ms, scale[0])],
            t: [side(lo.y - mt, scale[1]), side(hi.y + mt, scale[1])],
            hole_s: [lo.x, hi.x],
            hole_t: [lo.y, hi.y],
            scale,
        });
    }
    separate(&mut out, size)?;
    merge_lines(&mut out, size);
    for b in &out {
        check_gap(b, b.s, b.t, size, LEAST_GAP + 0.25)?;
    }
    Ok(out)
}

/// Boxes that overlap share a line between their holes instead, when the holes are apart in
/// s or in t; holes that are not cannot each have a washer.
fn separate(boxes: &mut [HoleBox], size: f64) -> Result<(), String> {
    for _ in 0..boxes.len() * boxes.len() + 1 {
        let mut changed = false;
        for a in 0..boxes.len() {
            for b in a + 1..boxes.len() {
                let overlap = |x: [f64; 2], y: [f64; 2]| x[0] < y[1] && y[0] < x[1];
                if !(overlap(boxes[a].s, boxes[b].s) && overlap(boxes[a].t, boxes[b].t)) {
                    continue;
                }
                // the direction in which the holes are farthest apart, in element sizes
                let gap = |d: usize| {
                    let (x, y) = (&boxes[a], &boxes[b]);
                    let (hx, hy) = if d == 0 {
                        (x.hole_s, y.hole_s)
                    } else {
                        (x.hole_t, y.hole_t)
                    };
                    let sc = x.scale[d].min(y.scale[d]);
                    ((hy[0] - hx[1]).max(hx[0] - hy[1])) * sc / size
                };
                let d = if gap(0) >= gap(1) { 0 } else { 1 };
                if gap(d) < 2.0 * LEAST_GAP + 0.5 {
                    return Err(format!(
                        "holes {} and {} are too near each other for a washer each",
                        boxes[a].hole + 1,
                        boxes[b].hole + 1
                    ));
                }
                let (lo, hi) = if hole_range(&boxes[a], d)[1] < hole_range(&boxes[b], d)[0] {
                    (a, b)
                } else {
                    (b, a)
                };
                let line = 0.5 * (hole_range(&boxes[lo], d)[1] + hole_range(&boxes[hi], d)[0]);
                range_mut(&mut boxes[lo], d)[1] = line;
                range_mut(&mut boxes[hi], d)[0] = line;
                changed = true;
            }
        }
        if !changed {
            return Ok(());
        }
    }
    Err("the holes' washers could not be separated".into())
}

fn hole_range(b: &HoleBox, d: usize) -> [f64; 2] {
    if d == 0 {
        b.hole_s
    } else {
        b.hole_t
    }
}

fn range_mut(b: &mut HoleBox, d: usize) -> &mut [f64; 2] {
    if d == 0 {
        &mut b.s
    } else {
        &mut b.t
    }
}

/// Lines of different boxes within [`SAME_LINE`] of each other become one (their mean), so
/// that no row of elements is left between them.
fn merge_lines(boxes: &mut [HoleBox], size: f64) {
    for d in 0..2 {
        let mut all: Vec<(f64, usize, usize)> = boxes
            .iter()
            .enumerate()
            .flat_map(|(k, b)| {
                let r = if d == 0 { b.s } else { b.t };
                [(r[0], k, 0), (r[1], k, 1)]
            })
            .filter(|&(x, ..)| x > 0.0 && x < 1.0)
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut k = 0;
        while k < all.len() {
            let sc = boxes[all[k].1].scale[d];
            let mut j = k + 1;
            while j < all.len() && (all[j].0 - all[k].0) * sc < SAME_LINE * size {
                j += 1;
            }
            let mean = all[k..j].iter().map(|x| x.0).sum::<f64>() / (j - k) as f64;
            for &(_, b, e) in &all[k..j] {
                range_mut(&mut boxes[b], d)[e] = mean;
            }
            k = j;
        }
    }
}

/// The hole must stay at least `least` element sizes inside the box `s` × `t` (a box side on
/// the face's side excepted: the hole may be nearer it).
fn check_gap(b: &HoleBox, s: [f64; 2], t: [f64; 2], size: f64, least: f64) -> Result<(), String> {
    let gaps = [
        (b.hole_s[0] - s[0]) * b.scale[0],
        (s[1] - b.hole_s[1]) * b.scale[0],
        (b.hole_t[0] - t[0]) * b.scale[1],
        (t[1] - b.hole_t[1]) * b.scale[1],
    ];
    let need = least * size;
    if gaps.iter().all(|&g| g >= need) {
        Ok(())
    } else {
        Err(format!(
            "hole {} is too near its washer's side ({:.3} of {:.3})",
            b.hole + 1,
            gaps.iter().copied().fold(f64::INFINITY, f64::min),
            need
        ))
    }
}

/// The boxes' lines: the s fractions (lines from P to Q) and the t fractions, inside (0, 1).
pub(crate) fn lines(boxes: &[HoleBox]) -> [Vec<f64>; 2] {
    let mut out = [vec![], vec![]];
    for b in boxes {
        for (d, r) in [b.s, b.t].into_iter().enumerate() {
            out[d].extend(r.into_iter().filter(|&x| x > 0.0 && x < 1.0));
        }
    }
    for v in &mut out {
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    }
    out
}

/// A box on the grid: its node indices `i0..i1` along s and `j0..j1` along t.
#[derive(Clone, Copy, Debug)]
pub(crate) struct OnGrid {
    pub i: [usize; 2],
    pub j: [usize; 2],
}

impl OnGrid {
    /// Whether grid node (i, j) lies strictly inside the box.
    pub fn holds(&self, i: usize, j: usize) -> bool {
        i > self.i[0] && i < self.i[1] && j > self.j[0] && j < self.j[1]
    }
}

/// Each box on the grid whose node fractions are `ps` (along s) and `pt`: the nodes nearest
/// its lines, the hole still inside with a gap; boxes may share a line but no cell.
pub(crate) fn on_grid(
    boxes: &[HoleBox],
    ps: &[f64],
    pt: &[f64],
    size: f64,
) -> Result<Vec<OnGrid>, String> {
    let nearest = |params: &[f64], x: f64| {
        (0..params.len())
            .min_by(|&a, &b| (params[a] - x).abs().total_cmp(&(params[b] - x).abs()))
            .unwrap_or(0)
    };
    let mut out: Vec<OnGrid> = Vec::with_capacity(boxes.len());
    for b in boxes {
        let g = OnGrid {
            i: b.s.map(|x| nearest(ps, x)),
            j: b.t.map(|x| nearest(pt, x)),
        };
        if g.i[1] < g.i[0] + 1 || g.j[1] < g.j[0] + 1 {
            return Err(format!("hole {}'s washer has no cell", b.hole + 1));
        }
        let s = [ps[g.i[0]], ps[g.i[1]]];
        let t = [pt[g.j[0]], pt[g.j[1]]];
        check_gap(b, s, t, size, LEAST_GAP)?;
        for (k, o) in out.iter().enumerate() {
            let apart =
                g.i[1] <= o.i[0] || o.i[1] <= g.i[0] || g.j[1] <= o.j[0] || o.j[1] <= g.j[0];
            if !apart {
                return Err(format!(
                    "holes {} and {} share washer cells",
                    boxes[k].hole + 1,
                    b.hole + 1
                ));
            }
        }
        out.push(g);
    }
    Ok(out)
}

/// One washer: nodes in columns round the hole (counter-clockwise, the box's node `c` first
/// at the box's corner (i0, j0)) and rows from the box (row 0, the grid's nodes) to the hole
/// (row `rings`).
pub(crate) struct Ring {
    /// The grid node of each column's box end.
    pub box_nodes: Vec<usize>,
    pub rings: usize,
    /// Nodes of rows 1..=rings, row-major: `(row - 1) * columns + column`.
    pub uv: Vec<DVec2>,
    pub xyz: Vec<DVec3>,
    pub nrm: Vec<DVec3>,
}

impl Ring {
    fn columns(&self) -> usize {
        self.box_nodes.len()
    }

    pub fn at(&self, row: usize, col: usize) -> usize {
        (row - 1) * self.columns() + col
    }
}

/// The box's nodes on the grid, counter-clockwise from its corner (i0, j0), and where its four
/// corners are in that list.
fn box_loop(grid: &Grid, g: &OnGrid) -> (Vec<usize>, [usize; 4]) {
    let ([i0, i1], [j0, j1]) = (g.i, g.j);
    let mut out = vec![];
    let mut corners = [0; 4];
    corners[0] = out.len();
    out.extend((i0..i1).map(|i| grid.idx(i, j0)));
    corners[1] = out.len();
    out.extend((j0..j1).map(|j| grid.idx(i1, j)));
    corners[2] = out.len();
    out.extend((i0 + 1..=i1).rev().map(|i| grid.idx(i, j1)));
    corners[3] = out.len();
    out.extend((j0 + 1..=j1).rev().map(|j| grid.idx(i0, j)));
    (out, corners)
}

/// The washer of `hole` in box `g` of `grid`, with rows of quads chosen for the spacing (at
/// least two). None when its quads would not all face outward.
pub(crate) fn ring(
    face: &Face,
    grid: &Grid,
    g: &OnGrid,
    hole: &SampledLoop,
    outward: f64,
) -> Option<Ring> {
    let surf = face.surface.as_ref();
    let (box_nodes, corners) = box_loop(grid, g);
    let cols = box_nodes.len();
    // the whole hole, from its first vertex
    let chain = hole.chain(0, 0);
    let len = chain.length();
    let n = hole.pts.len();
    if len <= 0.0 || n < 3 || chain.pts.len() != n + 1 {
        return None;
    }
    // the hole's point nearest each box corner: the hole's sides then face the box's in
    // proportion (a ray from the middle would hand a slot's long side to the box's short one)
    let mut at = [0.0; 4];
    for c in 0..4 {
        let corner = grid.xyz[box_nodes[corners[c]]];
        at[c] = chain.nearest_fraction(corner);
    }
    // the four must go round the hole once, in order
    let span = |a: f64, z: f64| (z - a).rem_euclid(1.0);
    let total: f64 = (0..4).map(|c| span(at[c], at[(c + 1) % 4])).sum();
    if (total - 1.0).abs() > 1e-6 {
        return None;
    }
    // hole nodes at the box side's own spacing, so that the lines between run straight
    let mut hole_uv = Vec::with_capacity(cols);
    let mut hole_p = Vec::with_capacity(cols);
    let box_uv: Vec<DVec2> = box_nodes.iter().map(|&k| grid.uv[k]).collect();
    let box_p: Vec<DVec3> = box_nodes.iter().map(|&k| grid.xyz[k]).collect();
    for c in 0..4 {
        let (a, z) = (corners[c], if c == 3 { cols } else { corners[c + 1] });
        let mut acc = vec![0.0];
        for k in a..z {
            let next = box_p[(k + 1) % cols];
            acc.push(acc.last().copied().unwrap_or(0.0) + box_p[k].distance(next));
        }
        let side = acc.last().copied().unwrap_or(0.0).max(f64::MIN_POSITIVE);
        for x in &acc[..acc.len() - 1] {
            let f = (at[c] + span(at[c], at[(c + 1) % 4]) * x / side).rem_euclid(1.0);
            let (uv, p) = chain.exact_at(f, surf, Some(face));
            hole_uv.push(uv);
            hole_p.push(p);
        }
    }
    // rings: quads about as deep as they are wide, growing from the hole's spacing to the box's
    let mean_gap = |pts: &[DVec3]| {
        (0..pts.len())
            .map(|k| pts[k].distance(pts[(k + 1) % pts.len()]))
            .sum::<f64>()
            / pts.len() as f64
    };
    let (h_in, h_out) = (mean_gap(&hole_p), mean_gap(&box_p));
    let depth = (0..cols).map(|k| hole_p[k].distance(box_p[k])).sum::<f64>() / cols as f64;
    let ratio = (h_out / h_in.max(f64::MIN_POSITIVE)).max(1e-3);
    let k_exact = if (ratio - 1.0).abs() < 1e-3 {
        depth / h_in
    } else {
        depth * ratio.ln() / (h_out - h_in)
    };
    let rings = (k_exact.round() as usize).clamp(2, MAX_RINGS);
    let q = ratio.powf(1.0 / rings as f64);
    // x(r): fraction from the hole at ring line r (0 the hole, rings the box)
    let x = |r: usize| {
        if (q - 1.0).abs() < 1e-9 {
            r as f64 / rings as f64
        } else {
            (q.powi(r as i32) - 1.0) / (q.powi(rings as i32) - 1.0)
        }
    };
    let mut w = Ring {
        box_nodes,
        rings,
        uv: Vec::with_capacity(rings * cols),
        xyz: Vec::with_capacity(rings * cols),
        nrm: Vec::with_capacity(rings * cols),
    };
    for row in 1..=rings {
        let f = x(rings - row);
        for c in 0..cols {
            let (uv, p) = if row == rings {
                (hole_uv[c], hole_p[c])
            } else {
                let uv = hole_uv[c].lerp(box_uv[c], f);
                (uv, surf.eval(uv))
            };
            w.uv.push(uv);
            w.xyz.push(p);
            w.nrm.push(surf.normal(uv));
        }
    }
    faces_outward(&w, grid, outward).then_some(w)
}

/// Every quad of the washer faces the outward side (none inverted).
fn faces_outward(w: &Ring, grid: &Grid, outward: f64) -> bool {
    let cols = w.columns();
    let node = |row: usize, c: usize| {
        if row == 0 {
            (grid.xyz[w.box_nodes[c]], grid.nrm[w.box_nodes[c]])
        } else {
            let k = w.at(row, c);
            (w.xyz[k], w.nrm[k])
        }
    };
    (0..w.rings).all(|row| {
        (0..cols).all(|c| {
            let c1 = (c + 1) % cols;
            let q = [(row, c), (row, c1), (row + 1, c1), (row + 1, c)].map(|(r, c)| node(r, c));
            let up = (q[0].1 + q[1].1 + q[2].1 + q[3].1) * outward;
            quad_quality(&q.map(|x| x.0), Some(up)).scaled_jacobian > 0.05
        })
    })
}

/// A weld inside a washer takes the washer's node nearest it (between the box and the hole),
/// which moves onto it; the other nodes of its line between the box and the hole keep their
/// share of the line on either side of it. A weld within [`ON_BOUNDARY`] × `size` of a hole
/// node takes that node where it lies (on the boundary): a ring node pulled that near the
/// hole squeezed the quads between them, and turned them over beside a sharp corner of the
/// hole. Returns the node's (row, column), how far it moved and whether it is the hole's,
/// None when every line already holds a weld.
pub(crate) fn take_node(
    w: &mut Ring,
    grid: &Grid,
    taken: &mut Vec<usize>,
    (uv, p): (DVec2, DVec3),
    surf: &dyn FaceSurface,
    size: f64,
) -> Option<(usize, usize, f64, bool)> {
    let cols = w.columns();
    let hole = (0..cols)
        .filter(|c| !taken.contains(c))
        .map(|c| (c, w.xyz[w.at(w.rings, c)].distance(p)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((col, d)) = hole {
        if d <= ON_BOUNDARY * size {
            taken.push(col);
            return Some((w.rings, col, 0.0, true));
        }
    }
    let (row, col) = (1..w.rings)
        .flat_map(|r| (0..cols).map(move |c| (r, c)))
        .filter(|(_, c)| !taken.contains(c))
        .min_by(|a, b| {
            let d = |(r, c): (usize, usize)| w.xyz[w.at(r, c)].distance_squared(p);
            d(*a).total_cmp(&d(*b))
        })?;
    taken.push(col);
    let box_uv = grid.uv[w.box_nodes[col]];
    let hole_uv = w.uv[w.at(w.rings, col)];
    let old = w.uv[w.at(row, col)];
    let moved_by = w.xyz[w.at(row, col)].distance(p);
    // fractions from the hole along the line, before and after the move
    let along = |q: DVec2| {
        let d = box_uv - hole_uv;
        (q - hole_uv).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)
    };
    let x_old = along(old).clamp(1e-9, 1.0 - 1e-9);
    for r in 1..w.rings {
        let k = w.at(r, col);
        let x = along(w.uv[k]);
        let moved = if r == row {
            uv
        } else if r > row {
            // between the weld and the hole
            hole_uv.lerp(uv, (x / x_old).clamp(0.0, 1.0))
        } else {
            uv.lerp(box_uv, ((x - x_old) / (1.0 - x_old)).clamp(0.0, 1.0))
        };
        w.uv[k] = moved;
        w.xyz[k] = if r == row { p } else { surf.eval(moved) };
        w.nrm[k] = surf.normal(moved);
    }
    Some((row, col, moved_by, false))
}

/// Put the washers into `mesh`, the grid's mesh (grid node `k` is mesh node `map[k]`): the
/// grid's cells inside each box are taken out, its nodes there dropped, and each washer's
/// nodes and quads added. Returns each old mesh node's new index (`usize::MAX` if dropped) and
/// where each washer's rows start among the mesh's nodes.
pub(crate) fn insert(
    mesh: &mut QuadMesh,
    m: usize,
    map: &[usize],
    boxes: &[OnGrid],
    rings: &[Ring],
    outward: f64,
) -> (Vec<usize>, Vec<usize>) {
    let inside = |i: usize, j: usize| {
        boxes
            .iter()
            .any(|g| i >= g.i[0] && i < g.i[1] && j >= g.j[0] && j < g.j[1])
    };
    // the grid's quads are the mesh's first, row by row
    let mut k = 0;
    mesh.quads.retain(|_| {
        let keep = !inside(k % m, k / m);
        k += 1;
        keep
    });
    let mut starts = Vec::with_capacity(rings.len());
    for w in rings {
        let start = mesh.nodes.len();
        starts.push(start);
        mesh.nodes.extend(&w.xyz);
        mesh.uv.extend(&w.uv);
        mesh.normals.extend(w.nrm.iter().map(|&v| v * outward));
        let cols = w.columns();
        let node = |row: usize, c: usize| {
            if row == 0 {
                map[w.box_nodes[c]]
            } else {
                start + w.at(row, c)
            }
        };
        for row in 0..w.rings {
            for c in 0..cols {
                let c1 = (c + 1) % cols;
                let (a, b, cc, d) = (
                    node(row, c),
                    node(row, c1),
                    node(row + 1, c1),
                    node(row + 1, c),
                );
                mesh.quads.push(if outward >= 0.0 {
                    [a, b, cc, d]
                } else {
                    [a, d, cc, b]
                });
            }
        }
    }
    // drop the nodes no quad uses any more (the grid's inside the boxes)
    let mut used = vec![false; mesh.nodes.len()];
    for &i in mesh.quads.iter().flatten() {
        used[i] = true;
    }
    let mut new = vec![usize::MAX; used.len()];
    let mut next = 0;
    for (i, &u) in used.iter().enumerate() {
        if u {
            new[i] = next;
            next += 1;
        }
    }
    keep(&mut mesh.nodes, &used);
    keep(&mut mesh.uv, &used);
    keep(&mut mesh.normals, &used);
    for q in &mut mesh.quads {
        *q = q.map(|i| new[i]);
    }
    if let Some(b) = mesh.blocks.first_mut() {
        b.nodes = 0..mesh.nodes.len();
        b.quads = 0..mesh.quads.len();
    }
    (new, starts)
}

/// Keep the items whose flag is set, in order.
fn keep<T>(v: &mut Vec<T>, flags: &[bool]) {
    let mut i = 0;
    v.retain(|_| {
        i += 1;
        flags[i - 1]
    });
}

/// The mesh nodes the washers' smoothing may move: each washer's nodes between its box and
/// its hole, and the grid's interior nodes within `reach` rows of a box (its own among them);
/// `new` and `starts` are [`insert`]'s, `map` the grid's nodes in the mesh before it.
pub(crate) fn movable(
    (m, n): (usize, usize),
    map: &[usize],
    boxes: &[OnGrid],
    rings: &[Ring],
    (new, starts): (&[usize], &[usize]),
    reach: usize,
) -> Vec<usize> {
    let mut out = vec![];
    for j in 1..n {
        for i in 1..m {
            let near = boxes.iter().any(|g| {
                i + reach >= g.i[0]
                    && i <= g.i[1] + reach
                    && j + reach >= g.j[0]
                    && j <= g.j[1] + reach
            });
            if near {
                let k = new[map[j * (m + 1) + i]];
                if k != usize::MAX {
                    out.push(k);
                }
            }
        }
    }
    for (w, &start) in rings.iter().zip(starts) {
        for row in 1..w.rings {
            for c in 0..w.columns() {
                out.push(new[start + w.at(row, c)]);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}
