//! Rings of quads along the loops of a face the all-quad fill takes (docs/method.md, "The
//! all-quad fill", step 2): washers round its holes and a row along its outer loop, offset
//! node by node in the flat map, so that the boundary's elements are structured and the
//! triangulation's quads start a ring inside. A loop's ring is refused (and the fill meets the
//! loop itself) where it would fold, cross or crowd another loop, or hold a weld.

use super::{FlatMap, Node};
use crate::geometry::geom::FaceSurface;
use crate::geometry::param::inside_polygon;
use glam::DVec2;
use spade::Point2;

/// Washer rings round each hole, as analysts expect round a bolt or drain hole.
const HOLE_RINGS: usize = 2;
/// Rows along the outer loop.
const OUTER_RINGS: usize = 1;
/// A node whose angle on the face's side is below this (degrees) is a corner: the quad there
/// takes it and both its neighbours (the ring loses two nodes); above 360° less this, a
/// reversal: its ring turns round it in three nodes (the ring gains two).
const CORNER_DEG: f64 = 135.0;
/// The smallest and largest corner a ring quad may have in the flat map (degrees).
const RING_ANGLES: (f64, f64) = (25.0, 160.0);
/// The gap a ring keeps to every other loop and ring, and across itself, in ring depths: room
/// for the fill's coarse triangles between them.
const CLEARANCE: f64 = 1.5;
/// A weld nearer a ring than this, in ring depths, keeps the ring off that loop.
const WELD_CLEARANCE: f64 = 0.5;

/// The loops the fill's triangulation meets (each a cycle of node indices), the rings' quads
/// between them and the face's loops, and how many rings each loop got.
pub(super) struct Rings {
    pub(super) loops: Vec<Vec<usize>>,
    pub(super) quads: Vec<[usize; 4]>,
    pub(super) rings: Vec<usize>,
    /// Per loop with a ring, which of its nodes are the coarse ones (0: the even-numbered,
    /// 1: the odd): those that carry its sharper turns.
    pub(super) parity: Vec<Option<usize>>,
}

impl Rings {
    /// No rings: the triangulation meets the loops `cycles` themselves.
    pub(super) fn none(cycles: Vec<Vec<usize>>) -> Rings {
        let n = cycles.len();
        Rings {
            loops: cycles,
            quads: vec![],
            rings: vec![0; n],
            parity: vec![None; n],
        }
    }
}

/// One ring made from a loop (node indices `from`, at `at` in the flat map, the face on the
/// left when `left`): its nodes' flat positions (new ones after `first`), its loop and quads.
struct Ring {
    at: Vec<DVec2>,
    cycle: Vec<usize>,
    quads: Vec<[usize; 4]>,
    depth: f64,
    /// The face (the rest of it) lies on the ring's left.
    left: bool,
    /// The parity of its nodes that must be coarse (where it turns round a reversal).
    parity: Option<usize>,
}

/// Make the rings of every loop of the fill (`loops`: node indices, outer first; `welds`: the
/// welds' nodes), appending their nodes to `nodes`.
pub(super) fn make_rings(
    surf: &dyn FaceSurface,
    flat: &FlatMap,
    nodes: &mut Vec<Node>,
    loops: &[Vec<usize>],
    welds: &[usize],
) -> Rings {
    let p2 = |n: &Node| {
        let q = flat.to_2d(n.uv);
        DVec2::new(q.x, q.y)
    };
    let mut at: Vec<DVec2> = nodes.iter().map(p2).collect();
    let mut current: Vec<Vec<usize>> = loops.to_vec();
    let mut quads = vec![];
    let mut rings = vec![0; loops.len()];
    let mut on_ring = vec![false; welds.len()];
    let mut forced: Vec<Option<usize>> = vec![None; loops.len()];
    // holes first: their washers matter most; the outer loop's row then keeps clear of them
    let order: Vec<usize> = (1..loops.len()).chain(0..1.min(loops.len())).collect();
    for li in order {
        let want = if li == 0 { OUTER_RINGS } else { HOLE_RINGS };
        let left = face_on_left(&current[li], &at, li == 0);
        let least = if li == 0 {
            super::MIN_QUAD_LOOP
        } else {
            super::MIN_HOLE_LOOP
        };
        for _ in 0..want {
            let Some(mut ring) = ring_of(&current[li], &at, left, at.len()) else {
                break;
            };
            let Some(taken) = take_welds(&mut ring, welds, &on_ring, &at) else {
                break;
            };
            let others = current
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != li)
                .map(|(_, c)| c.as_slice());
            let all_at = |k: usize| {
                if k < at.len() {
                    at[k]
                } else {
                    ring.at[k - at.len()]
                }
            };
            if ring.cycle.len() < least || !clear(&ring, &current[li], others, &all_at) {
                break;
            }
            for k in taken {
                on_ring[k] = true;
            }
            for &q in &ring.at {
                at.push(q);
                let uv = flat.to_uv(Point2::new(q.x, q.y));
                nodes.push(Node {
                    uv,
                    p: surf.eval(uv),
                });
            }
            quads.extend(ring.quads);
            forced[li] = ring.parity;
            current[li] = ring.cycle;
            rings[li] += 1;
        }
    }
    let parity = current
        .iter()
        .zip(&rings)
        .zip(&forced)
        .map(|((c, &r), &forced)| {
            (r > 0).then(|| {
                if let Some(p) = forced {
                    return p;
                }
                // |angle − π| is the turn, whichever side the face is on
                let (angle, _) = angles(c, &at, true);
                let weight = |offset: usize| {
                    (offset..c.len())
                        .step_by(2)
                        .map(|k| (angle[k] - std::f64::consts::PI).abs())
                        .sum::<f64>()
                };
                usize::from(weight(1) > weight(0))
            })
        })
        .collect();
    Rings {
        loops: current,
        quads,
        rings,
        parity,
    }
}

/// Whether the face lies on the left of the loop `cycle` as it runs: the outer loop's inside,
/// a hole's outside.
fn face_on_left(cycle: &[usize], at: &[DVec2], outer: bool) -> bool {
    let n = cycle.len();
    let area: f64 = (0..n)
        .map(|k| at[cycle[k]].perp_dot(at[cycle[(k + 1) % n]]))
        .sum();
    (area > 0.0) == outer
}

/// The ring one depth inside the loop `cycle` (the face on the left when `left`), its new
/// nodes numbered from `first`; None where a node's neighbourhood leaves no ring (two corners
/// side by side, a quad that would fold).
fn ring_of(cycle: &[usize], at: &[DVec2], left: bool, first: usize) -> Option<Ring> {
    let corner = CORNER_DEG.to_radians();
    let (mut angle, mut depth) = angles(cycle, at, left);
    let n = cycle.len();
    // start where neither the first nor the last node is a corner, so that the node before
    // each corner makes the corner quad's fourth node before the node after it takes it
    let s = (0..n).find(|&k| angle[k] >= corner && angle[(k + n - 1) % n] >= corner)?;
    let mut cycle = cycle.to_vec();
    for v in [&mut angle, &mut depth] {
        v.rotate_left(s);
    }
    cycle.rotate_left(s);
    let p = |k: usize| at[cycle[k % n]];
    let inward = |e: DVec2| {
        let l = e.perp().normalize_or_zero();
        if left {
            l
        } else {
            -l
        }
    };
    let reversal = std::f64::consts::TAU - corner;
    let is_corner = |k: usize| angle[k % n] < corner;
    // each node's ring nodes, in order; a corner has none, and its neighbours share one
    let mut new_at: Vec<DVec2> = vec![];
    let mut own: Vec<Vec<usize>> = vec![vec![]; n];
    let add = |q: DVec2, new_at: &mut Vec<DVec2>| {
        new_at.push(q);
        first + new_at.len() - 1
    };
    // a reversal's turn must fall on a coarse node of the fill (on a middle it would bulge
    // into the coarse cell and turn its quads over): all on one parity, that of the sharpest,
    // by turning in three nodes where that puts it there and in one (on the bisector) where not
    let sharpest = (0..n)
        .filter(|&k| angle[k] > reversal)
        .max_by(|&a, &b| angle[a].total_cmp(&angle[b]));
    let turn_parity = sharpest.map(|k| (k + 1) % 2);
    for k in 0..n {
        if is_corner(k) {
            if is_corner(k + 1) || is_corner(k + n - 1) {
                return None;
            }
            continue;
        }
        let (e1, e2) = (p(k) - p(k + n - 1), p(k + 1) - p(k));
        let (n1, n2) = (inward(e1), inward(e2));
        if is_corner(k + 1) {
            // this node and the one after the corner share the corner quad's fourth node
            let q = p(k) + p(k + 2) - p(k + 1);
            own[k].push(add(q, &mut new_at));
        } else if is_corner(k + n - 1) {
            let shared = *own[(k + n - 2) % n].last()?;
            own[k].push(shared);
        } else if angle[k] > reversal && turn_parity == Some((k + 1) % 2) {
            let (a, b) = (p(k) + n1 * depth[k], p(k) + n2 * depth[k]);
            for q in [a, a + b - p(k), b] {
                own[k].push(add(q, &mut new_at));
            }
        } else {
            let bis = (n1 + n2).normalize_or_zero();
            let s = (0.5 * angle[k]).sin().max(0.5);
            own[k].push(add(p(k) + bis * depth[k] / s, &mut new_at));
        }
    }
    let mut quads = vec![];
    let mut k = 0;
    while k < n {
        let g = cycle[k];
        if is_corner(k + 1) {
            let (c, z) = (cycle[(k + 1) % n], cycle[(k + 2) % n]);
            quads.push([g, c, z, *own[k].last()?]);
            k += 2;
            continue;
        }
        if is_corner(k) {
            k += 1;
            continue;
        }
        let o = &own[k];
        if o.len() == 3 {
            quads.push([g, o[2], o[1], o[0]]);
        }
        let next = (k + 1) % n;
        quads.push([g, cycle[next], *own[next].first()?, *o.last()?]);
        k += 1;
    }
    let mut ring: Vec<usize> = vec![];
    for o in &own {
        for &v in o {
            if ring.last() != Some(&v) && ring.first() != Some(&v) {
                ring.push(v);
            }
        }
    }
    let all_at = |v: usize| if v < first { at[v] } else { new_at[v - first] };
    if !quads.iter().all(|q| fair(&q.map(all_at), left)) {
        return None;
    }
    let mean = depth.iter().sum::<f64>() / n as f64;
    Some(Ring {
        at: new_at,
        cycle: ring,
        quads,
        depth: mean,
        left,
        parity: turn_parity,
    })
}

/// Each node's angle on the face's side of the loop (radians) and its depth: the mean of its
/// two segments.
fn angles(cycle: &[usize], at: &[DVec2], left: bool) -> (Vec<f64>, Vec<f64>) {
    let n = cycle.len();
    (0..n)
        .map(|k| {
            let (a, b, c) = (
                at[cycle[(k + n - 1) % n]],
                at[cycle[k]],
                at[cycle[(k + 1) % n]],
            );
            let (e1, e2) = (b - a, c - b);
            let turn = e1.perp_dot(e2).atan2(e1.dot(e2));
            let angle = std::f64::consts::PI - if left { turn } else { -turn };
            (angle, 0.5 * (e1.length() + e2.length()))
        })
        .unzip()
}

/// A ring quad with every corner convex on the face's side and within [`RING_ANGLES`].
fn fair(q: &[DVec2; 4], left: bool) -> bool {
    let (lo, hi) = (RING_ANGLES.0.to_radians(), RING_ANGLES.1.to_radians());
    (0..4).all(|k| {
        let (a, b, c) = (q[(k + 3) % 4], q[k], q[(k + 1) % 4]);
        let (e1, e2) = (a - b, c - b);
        let cross = e2.perp_dot(e1);
        let turned = if left { cross } else { -cross };
        let ang = cross.abs().atan2(e1.dot(e2));
        turned > 0.0 && ang >= lo && ang <= hi
    })
}

/// Whether `ring` crosses nothing and keeps [`CLEARANCE`] depths from the other loops and
/// across itself, and its segments cross none of the loop `from` it was made from.
fn clear<'a>(
    ring: &Ring,
    from: &[usize],
    others: impl Iterator<Item = &'a [usize]>,
    at: &dyn Fn(usize) -> DVec2,
) -> bool {
    let gap = CLEARANCE * ring.depth;
    let segs = |c: &[usize]| -> Vec<[DVec2; 2]> {
        (0..c.len())
            .map(|k| [at(c[k]), at(c[(k + 1) % c.len()])])
            .collect()
    };
    let mine = segs(&ring.cycle);
    let grid = Grid::of(&mine, gap);
    // across itself: segments whose nearer ends are farther apart along the ring than twice
    // the gap (nearer ones are a turn, not a neck)
    let mut arc = vec![0.0];
    for s in &mine {
        arc.push(arc.last().unwrap_or(&0.0) + s[0].distance(s[1]));
    }
    let total = arc[mine.len()];
    for (i, s) in mine.iter().enumerate() {
        for j in grid.near(s, gap) {
            let (a, b) = (i.min(j), i.max(j));
            let between = (arc[b] - arc[a + 1]).min(total - arc[b + 1] + arc[a]);
            if a != b && between > 2.0 * gap && seg_distance(s, &mine[j]) < gap {
                return false;
            }
        }
    }
    for s in segs(from) {
        if grid
            .near(&s, 0.0)
            .any(|j| seg_distance(&s, &mine[j]) <= 0.0)
        {
            return false;
        }
    }
    for c in others {
        for s in segs(c) {
            if grid.near(&s, gap).any(|j| seg_distance(&s, &mine[j]) < gap) {
                return false;
            }
        }
    }
    true
}

/// Welds in the ring's quads or within [`WELD_CLEARANCE`] depths of it (of `welds`, those
/// not on a ring yet) become ring nodes: each takes the ring's new node nearest it, which is
/// dropped. Returns the welds taken, or None when two want one node or a quad would fold.
fn take_welds(
    ring: &mut Ring,
    welds: &[usize],
    on_ring: &[bool],
    at: &[DVec2],
) -> Option<Vec<usize>> {
    let first = at.len();
    let reach = WELD_CLEARANCE * ring.depth;
    let pos = |ring: &Ring, v: usize| if v < first { at[v] } else { ring.at[v - first] };
    let mut owner: Vec<Option<usize>> = vec![None; ring.at.len()];
    let mut taken = vec![];
    for (k, &w) in welds.iter().enumerate() {
        let p = at[w];
        let near = !on_ring[k]
            && ring.quads.iter().any(|q| {
                let c = q.map(|v| pos(ring, v));
                inside_polygon(&c, p) || (0..4).any(|k| point_seg(p, c[k], c[(k + 1) % 4]) < reach)
            });
        if !near {
            continue;
        }
        let j = (0..ring.at.len())
            .min_by(|&a, &b| ring.at[a].distance(p).total_cmp(&ring.at[b].distance(p)))?;
        if owner[j].replace(w).is_some() {
            return None;
        }
        ring.at[j] = p;
        taken.push(k);
    }
    if taken.is_empty() {
        return Some(taken);
    }
    if !ring
        .quads
        .iter()
        .all(|q| fair(&q.map(|v| pos(ring, v)), ring.left))
    {
        return None;
    }
    // the taken nodes are the welds'; the others renumbered in order
    let mut map = vec![0; ring.at.len()];
    let mut kept = vec![];
    for (j, o) in owner.iter().enumerate() {
        map[j] = match o {
            Some(w) => *w,
            None => {
                kept.push(ring.at[j]);
                first + kept.len() - 1
            }
        };
    }
    let renumber = |v: usize| if v < first { v } else { map[v - first] };
    for v in ring.cycle.iter_mut().chain(ring.quads.iter_mut().flatten()) {
        *v = renumber(*v);
    }
    ring.at = kept;
    Some(taken)
}

fn point_seg(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 {
        ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + d * t)
}

/// Distance between two segments (0 when they cross).
fn seg_distance(s: &[DVec2; 2], t: &[DVec2; 2]) -> f64 {
    let side = |a: DVec2, b: DVec2, p: DVec2| (b - a).perp_dot(p - a);
    let (d1, d2) = (side(s[0], s[1], t[0]), side(s[0], s[1], t[1]));
    let (d3, d4) = (side(t[0], t[1], s[0]), side(t[0], t[1], s[1]));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    point_seg(s[0], t[0], t[1])
        .min(point_seg(s[1], t[0], t[1]))
        .min(point_seg(t[0], s[0], s[1]))
        .min(point_seg(t[1], s[0], s[1]))
}

/// Segments bucketed in square cells, to find those near another without trying all pairs.
struct Grid {
    lo: DVec2,
    cell: f64,
    buckets: std::collections::HashMap<(i64, i64), Vec<usize>>,
}

impl Grid {
    fn of(segs: &[[DVec2; 2]], reach: f64) -> Grid {
        let lo = segs
            .iter()
            .flatten()
            .fold(DVec2::splat(f64::INFINITY), |a, &b| a.min(b));
        let longest = segs.iter().map(|s| s[0].distance(s[1])).fold(0.0, f64::max);
        let cell = longest.max(reach).max(f64::MIN_POSITIVE);
        let mut g = Grid {
            lo,
            cell,
            buckets: Default::default(),
        };
        for (i, s) in segs.iter().enumerate() {
            for key in g.keys(s, 0.0) {
                g.buckets.entry(key).or_default().push(i);
            }
        }
        g
    }

    fn keys(&self, s: &[DVec2; 2], reach: f64) -> Vec<(i64, i64)> {
        let a = ((s[0].min(s[1]) - self.lo - DVec2::splat(reach)) / self.cell).floor();
        let b = ((s[0].max(s[1]) - self.lo + DVec2::splat(reach)) / self.cell).floor();
        if !(a.is_finite() && b.is_finite()) || (b - a).max_element() > 1e6 {
            return vec![];
        }
        let mut keys = vec![];
        for x in a.x as i64..=b.x as i64 {
            for y in a.y as i64..=b.y as i64 {
                keys.push((x, y));
            }
        }
        keys
    }

    /// The segments in the cells within `reach` of `s` (each once).
    fn near(&self, s: &[DVec2; 2], reach: f64) -> impl Iterator<Item = usize> {
        let mut found: Vec<usize> = self
            .keys(s, reach)
            .iter()
            .filter_map(|k| self.buckets.get(k))
            .flatten()
            .copied()
            .collect();
        found.sort_unstable();
        found.dedup();
        found.into_iter()
    }
}
