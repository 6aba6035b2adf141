//! The one union-find of the crate: with a parity per element, so that it can say whether two
//! joined elements run the same way or opposite ways (chains of opposite sides), and with the
//! smallest index as each group's root (groups of coincident points).

/// Union-find over `0..n` with parity: `find(x)` gives x's root and whether x is flipped
/// relative to it.
#[derive(Clone, Debug)]
pub struct UnionFind {
    parent: Vec<usize>,
    /// Parity of each element relative to its parent (relative to the root after `find`).
    parity: Vec<bool>,
    /// A group joined in contradiction (a and b both same-way and opposite).
    conflict: Vec<bool>,
}

impl UnionFind {
    pub fn new(n: usize) -> UnionFind {
        UnionFind {
            parent: (0..n).collect(),
            parity: vec![false; n],
            conflict: vec![false; n],
        }
    }

    /// The root of x's group and x's parity relative to it (paths are compressed).
    pub fn find(&mut self, x: usize) -> (usize, bool) {
        let mut path = vec![];
        let mut r = x;
        while self.parent[r] != r {
            path.push(r);
            r = self.parent[r];
        }
        // from the node next to the root down: each takes its parent's parity to the root
        for &node in path.iter().rev() {
            let up = self.parent[node];
            if up != r {
                self.parity[node] ^= self.parity[up];
            }
            self.parent[node] = r;
        }
        (r, x != r && self.parity[x])
    }

    /// Join a and b, with b flipped relative to a when `flipped`. The smaller root stays root.
    /// Joining two of one group with the other parity marks the group as in conflict.
    pub fn union(&mut self, a: usize, b: usize, flipped: bool) {
        let (ra, pa) = self.find(a);
        let (rb, pb) = self.find(b);
        if ra == rb {
            if pa ^ pb != flipped {
                self.conflict[ra] = true;
            }
            return;
        }
        let (root, child) = (ra.min(rb), ra.max(rb));
        self.parent[child] = root;
        self.parity[child] = pa ^ pb ^ flipped;
        self.conflict[root] |= self.conflict[child];
    }

    /// true when x's group was joined in contradiction.
    pub fn in_conflict(&mut self, x: usize) -> bool {
        let (r, _) = self.find(x);
        self.conflict[r]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parity_composes_along_paths_and_conflicts_are_kept() {
        let mut u = UnionFind::new(5);
        u.union(3, 4, true);
        u.union(2, 3, true);
        u.union(0, 2, false);
        assert_eq!(u.find(4), (0, false));
        assert_eq!(u.find(3), (0, true));
        assert!(!u.in_conflict(4));
        u.union(1, 0, false);
        u.union(4, 0, true);
        assert!(u.in_conflict(1) && u.in_conflict(3));
        assert_eq!(u.find(1).0, 0);
    }
}
