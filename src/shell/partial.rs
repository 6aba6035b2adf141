//! Sides shared only in part: an end of one face's side inside another's side (a floor edge
//! that sewing split where two walls meet it, a wall shorter than the edge). Where shorter
//! sides lie end to end along a longer one, the long side's chain dictates their nodes
//! (docs/method.md, "Sides shared in part").

use super::chains::{ChainRef, Chains};
use crate::geometry::param::Chain;
use glam::DVec3;
use std::collections::{HashMap, HashSet};

/// For each face, the other faces one of whose side ends lies inside one of its sides (not at
/// an end): sides shared in part, which the chains cannot join. Sides are found through a grid
/// of cells over their bounding boxes, so this stays near linear in the number of faces.
pub fn partial_sides(chains: &[Vec<&Chain>], tol: f64) -> Vec<Vec<usize>> {
    let n = chains.len();
    let sides: Vec<(usize, &Chain)> = chains
        .iter()
        .enumerate()
        .flat_map(|(f, cs)| cs.iter().map(move |c| (f, *c)))
        .collect();
    let mut out = vec![vec![]; n];
    if sides.is_empty() {
        return out;
    }
    let bbox = |c: &Chain| {
        c.pts.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), b| (lo.min(b.p), hi.max(b.p)),
        )
    };
    let boxes: Vec<(DVec3, DVec3)> = sides.iter().map(|(_, c)| bbox(c)).collect();
    let mut lens: Vec<f64> = sides.iter().map(|(_, c)| c.length()).collect();
    lens.sort_by(f64::total_cmp);
    let h = lens[lens.len() / 2].max(tol * 1e3).max(f64::MIN_POSITIVE);
    let cell = |p: DVec3| ((p / h).floor()).as_ivec3();
    let mut grid: std::collections::HashMap<glam::IVec3, Vec<usize>> = Default::default();
    let mut big = vec![];
    for (k, &(lo, hi)) in boxes.iter().enumerate() {
        let (a, b) = (cell(lo - DVec3::splat(tol)), cell(hi + DVec3::splat(tol)));
        let d = b - a + glam::IVec3::ONE;
        if (d.x as i64) * (d.y as i64) * (d.z as i64) > 64 {
            big.push(k);
            continue;
        }
        for x in a.x..=b.x {
            for y in a.y..=b.y {
                for z in a.z..=b.z {
                    grid.entry(glam::IVec3::new(x, y, z)).or_default().push(k);
                }
            }
        }
    }
    let empty = vec![];
    for (f, c) in &sides {
        for end in [c.pts[0].p, c.pts[c.pts.len() - 1].p] {
            let near = grid.get(&cell(end)).unwrap_or(&empty);
            for &k in near.iter().chain(&big) {
                let (g, other) = sides[k];
                if g == *f || out[g].contains(f) {
                    continue;
                }
                let (lo, hi) = boxes[k];
                if end.cmplt(lo - DVec3::splat(tol)).any()
                    || end.cmpgt(hi + DVec3::splat(tol)).any()
                {
                    continue;
                }
                let (a, b) = (other.pts[0].p, other.pts[other.pts.len() - 1].p);
                if end.distance(a) <= tol || end.distance(b) <= tol {
                    continue;
                }
                let x = other.nearest_fraction(end);
                if other.point_at(x).p.distance(end) <= tol.max(1e-4 * other.length()) {
                    out[g].push(*f);
                    out[*f].push(g);
                }
            }
        }
    }
    for o in &mut out {
        o.sort_unstable();
        o.dedup();
    }
    out
}

/// One neighbour's side lying along a part of a longer side.
pub struct Piece {
    pub face: usize,
    /// Side index 0..4 (P, Q, R, S) within its face.
    pub side: usize,
    /// Where the piece starts and ends along the longer side (arc fractions); x1 < x0 when it
    /// runs the other way.
    pub x0: f64,
    pub x1: f64,
}

/// A side along which lie one or more shorter sides of other faces, end to end, perhaps with
/// stretches between them that are nobody else's.
pub struct Composite {
    /// (face, side index 0..4)
    pub side: (usize, usize),
    pub pieces: Vec<Piece>,
}

/// The sides along which neighbours' shorter sides lie (found among the face pairs `partial`
/// names), with the gaps between them; overlapping pieces are not a composite.
pub fn composite_sides(chains: &[Vec<&Chain>], partial: &[Vec<usize>], tol: f64) -> Vec<Composite> {
    let mut out = vec![];
    for (f, sides) in chains.iter().enumerate() {
        for (k, x) in sides.iter().enumerate() {
            let len = x.length().max(f64::MIN_POSITIVE);
            let on = |p: DVec3| {
                let fr = x.nearest_fraction(p);
                (x.point_at(fr).p.distance(p) <= tol.max(1e-4 * len)).then_some(fr)
            };
            let mut pieces = vec![];
            for &g in &partial[f] {
                for (kk, y) in chains[g].iter().enumerate() {
                    if y.length() >= len * (1.0 - 1e-9) {
                        continue;
                    }
                    let (a, b, mid) = (y.pts[0].p, y.pts[y.pts.len() - 1].p, y.point_at(0.5).p);
                    if let (Some(x0), Some(x1), Some(_)) = (on(a), on(b), on(mid)) {
                        pieces.push(Piece {
                            face: g,
                            side: kk,
                            x0,
                            x1,
                        });
                    }
                }
            }
            if pieces.is_empty() {
                continue;
            }
            pieces.sort_by(|a, b| a.x0.min(a.x1).total_cmp(&b.x0.min(b.x1)));
            let gap = 10.0 * tol / len + 1e-9;
            let mut at = 0.0;
            let mut gaps = vec![];
            let mut overlaps = false;
            for p in &pieces {
                let (lo, hi) = (p.x0.min(p.x1), p.x0.max(p.x1));
                if lo < at - gap {
                    overlaps = true;
                } else if lo > at + gap {
                    gaps.push((at, lo));
                }
                at = at.max(hi);
            }
            if at < 1.0 - gap {
                gaps.push((at, 1.0));
            }
            if !overlaps && pieces.len() + gaps.len() >= 2 {
                out.push(Composite {
                    side: (f, k),
                    pieces,
                });
            }
        }
    }
    out
}

/// A piece's chain dictated by a long side's chain: the piece runs from `x0` to `x1` along the
/// long side (its own fractions), and takes the long chain's nodes within that stretch.
#[derive(Clone, Copy, Debug)]
pub struct Link {
    pub long: ChainRef,
    pub piece: ChainRef,
    pub x0: f64,
    pub x1: f64,
}

impl Link {
    /// A fraction along the piece (in the piece chain's coordinate) as one along the long
    /// chain's coordinate.
    pub fn piece_to_long(&self, c: f64) -> f64 {
        let y = self.piece.to_chain(c);
        self.long.to_chain(self.x0 + (self.x1 - self.x0) * y)
    }

    /// The piece chain's coordinate of the long chain's `u` (the inverse of
    /// [`Link::piece_to_long`]), clamped to the piece.
    pub fn long_to_piece(&self, u: f64) -> f64 {
        let x = self.long.to_chain(u);
        self.piece
            .to_chain(((x - self.x0) / (self.x1 - self.x0)).clamp(0.0, 1.0))
    }
}

/// The links that can be planned, and the face pairs whose partly shared sides they settle.
pub struct Links {
    pub links: Vec<Link>,
    /// (smaller face, larger face) of each settled pair.
    pub tiled: HashSet<(usize, usize)>,
    /// Piece chain root → the long chain root that dictates it.
    pub dictated: HashMap<usize, usize>,
}

/// Links for each composite side. A piece that is the long side's own chain, or dictates
/// pieces of its own, cannot be planned this way: its composite is left to the warning. A
/// piece that two long sides would dictate (a hat's wall between two end flanges) joins the two
/// long chains into one when the piece sits at the same place along both; otherwise the second
/// composite is left to the warning too.
pub fn plan_links(composites: &[Composite], chains: &mut Chains) -> Links {
    for _ in 0..=composites.len() {
        let (links, joins) = try_links(composites, chains);
        if joins.is_empty() {
            return links;
        }
        for (a, b, flipped) in joins {
            chains.unite(a, b, flipped);
        }
    }
    try_links(composites, chains).0
}

/// Where a piece's ends must agree for two long chains to share it (chain fractions).
const SAME_PLACE: f64 = 1e-4;

/// One round of [`plan_links`]: the links, and the long chains to join before the next.
fn try_links(composites: &[Composite], chains: &mut Chains) -> (Links, Vec<(usize, usize, bool)>) {
    let mut out = Links {
        links: vec![],
        tiled: Default::default(),
        dictated: Default::default(),
    };
    let mut joins = vec![];
    'composite: for c in composites {
        let long = chains.of(c.side.0, c.side.1 / 2);
        let mut mine = vec![];
        for pc in &c.pieces {
            let piece = chains.of(pc.face, pc.side / 2);
            let (rp, rx) = (piece.root, long.root);
            let link = Link {
                long,
                piece,
                x0: pc.x0,
                x1: pc.x1,
            };
            if let Some(&o) = out.dictated.get(&rp).filter(|&&o| o != rx) {
                // dictated already by another long chain: join the two if the piece agrees
                let old = out
                    .links
                    .iter()
                    .find(|l| l.piece.root == rp && l.long.root == o);
                if let Some(old) = old {
                    let at = |l: &Link| [0.0, 1.0].map(|c| l.piece_to_long(c));
                    let (a, b) = (at(old), at(&link));
                    let same = (0..2).all(|k| (a[k] - b[k]).abs() < SAME_PLACE);
                    let flipped = (0..2).all(|k| (a[k] - (1.0 - b[k])).abs() < SAME_PLACE);
                    if same || flipped {
                        joins.push((o, rx, flipped && !same));
                    }
                }
                continue 'composite;
            }
            if rp == rx
                || out.links.iter().any(|l| l.long.root == rp)
                || out.dictated.contains_key(&rx)
            {
                continue 'composite;
            }
            mine.push(link);
        }
        for l in &mine {
            out.dictated.insert(l.piece.root, l.long.root);
        }
        out.links.extend(mine);
        for pc in &c.pieces {
            out.tiled
                .insert((c.side.0.min(pc.face), c.side.0.max(pc.face)));
        }
    }
    (out, joins)
}

impl Link {
    /// The piece's two ends along the long chain's coordinate.
    pub fn ends(&self) -> [f64; 2] {
        [0.0, 1.0].map(|y| self.long.to_chain(self.x0 + (self.x1 - self.x0) * y))
    }
}
