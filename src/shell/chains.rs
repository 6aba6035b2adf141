//! Chains of opposite sides (gmsh and SMESH call them "propagation"): pair k of face f (0: P/Q
//! along s, 1: R/S along t) is element `2f + k` of one [`UnionFind`]; two faces' pairs join
//! where the faces share a whole side, flipped when that side runs opposite ways in the two.

use crate::tfi::coons::Coons;
use crate::util::unionfind::UnionFind;
use glam::DVec3;

/// A side of a 4-sided face, as the chains match it.
#[derive(Clone, Copy, Debug)]
pub struct SideKey {
    pub face: usize,
    /// 0 for P and Q (along s), 1 for R and S (along t).
    pub pair: usize,
    pub start: DVec3,
    pub end: DVec3,
    pub middle: DVec3,
}

/// Where a pair's chain is, and whether the pair runs opposite to the chain's coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChainRef {
    pub root: usize,
    pub flipped: bool,
}

impl ChainRef {
    /// A fraction along the pair in the chain's coordinate (and back: the map is its own inverse).
    pub fn to_chain(self, x: f64) -> f64 {
        if self.flipped {
            1.0 - x
        } else {
            x
        }
    }
}

/// The chains of a shell's 4-sided faces.
pub struct Chains {
    set: UnionFind,
}

impl Chains {
    /// Chains of `faces` faces, joined along the sides in `sides` that coincide within `tol`.
    pub fn join(faces: usize, sides: &[SideKey], tol: f64) -> Chains {
        let mut set = UnionFind::new(2 * faces);
        // a sweep along x over the sides' middles
        let mut order: Vec<usize> = (0..sides.len()).collect();
        order.sort_by(|&a, &b| sides[a].middle.x.total_cmp(&sides[b].middle.x));
        for ia in 0..order.len() {
            let a = sides[order[ia]];
            for &ib in order[..ia].iter().rev() {
                let b = sides[ib];
                if a.middle.x - b.middle.x > tol {
                    break;
                }
                if a.face == b.face || a.middle.distance(b.middle) > tol {
                    continue;
                }
                let same = a.start.distance(b.start) <= tol && a.end.distance(b.end) <= tol;
                let flipped = a.start.distance(b.end) <= tol && a.end.distance(b.start) <= tol;
                if same || flipped {
                    set.union(2 * a.face + a.pair, 2 * b.face + b.pair, flipped);
                }
            }
        }
        Chains { set }
    }

    /// Join, in each of `groups`, the pairs of the sides given by their middle and the end
    /// they run from: one chain, running from those ends (a sweep's sides along it, which
    /// share no edge: `MeshOptions::join_chains`).
    pub fn join_groups(&mut self, sides: &[SideKey], groups: &[Vec<[DVec3; 2]>], tol: f64) {
        for g in groups {
            let found: Vec<(usize, bool)> = g
                .iter()
                .filter_map(|&[m, from]| {
                    let s = sides.iter().find(|s| s.middle.distance(m) <= tol)?;
                    Some((
                        2 * s.face + s.pair,
                        s.start.distance(from) > s.end.distance(from),
                    ))
                })
                .collect();
            if let Some(&(a, fa)) = found.first() {
                for &(b, fb) in &found[1..] {
                    self.set.union(a, b, fa != fb);
                }
            }
        }
    }

    /// The chain of pair `pair` of face `face`.
    pub fn of(&mut self, face: usize, pair: usize) -> ChainRef {
        let (root, flipped) = self.set.find(2 * face + pair);
        ChainRef { root, flipped }
    }

    /// Join the chains rooted at `a` and `b`, `b`'s coordinate running opposite to `a`'s when
    /// `flipped` (two long sides sharing a piece).
    pub fn unite(&mut self, a: usize, b: usize, flipped: bool) {
        self.set.union(a, b, flipped);
    }

    /// true when the chain was joined in contradiction (a face's pair both ways round).
    pub fn in_conflict(&mut self, root: usize) -> bool {
        self.set.in_conflict(root)
    }
}

/// The four sides of a face's Coons patch as keys, P Q R S.
pub fn side_keys(face: usize, coons: &Coons) -> [SideKey; 4] {
    [(0, &coons.p), (0, &coons.q), (1, &coons.r), (1, &coons.s)].map(|(pair, ch)| SideKey {
        face,
        pair,
        start: ch.pts[0].p,
        end: ch.pts[ch.pts.len() - 1].p,
        middle: ch.point_at(0.5).p,
    })
}
