//! The six wall meshes of a hex block read back as one structured box: from the quads alone
//! (the shell plan made them conform), the eight nodes with three neighbours are the block's
//! corners, grid lines are walked straight through the four-neighbour nodes, and each face's
//! grid is filled quad by quad from two of its edges. docs/method.md, "Solids".

use crate::mesh::QuadMesh;
use std::collections::HashMap;

/// A box of `(L+1) × (M+1) × (N+1)` node positions, the wall nodes known: `ids[idx(i,j,k)]`
/// is the skin node there (None inside). (ξ, η, ζ) = (i, j, k) is right-handed.
pub struct BoxGrid {
    pub counts: [usize; 3],
    pub ids: Vec<Option<usize>>,
}

impl BoxGrid {
    #[inline]
    pub fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        let [l, m, _] = self.counts;
        (k * (m + 1) + j) * (l + 1) + i
    }

    /// Nodes in the box, interior included.
    pub fn len(&self) -> usize {
        let [l, m, n] = self.counts;
        (l + 1) * (m + 1) * (n + 1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Quads by corner: (corner, one neighbour, the other) → the opposite corner.
struct Quads {
    opposite: HashMap<(usize, usize, usize), usize>,
    neighbours: Vec<Vec<usize>>,
}

impl Quads {
    fn new(mesh: &QuadMesh) -> Quads {
        let mut opposite = HashMap::with_capacity(4 * mesh.quads.len());
        let mut neighbours = vec![vec![]; mesh.nodes.len()];
        for q in &mesh.quads {
            for k in 0..4 {
                let (a, b, d) = (q[k], q[(k + 1) % 4], q[(k + 3) % 4]);
                opposite.insert((a, b.min(d), b.max(d)), q[(k + 2) % 4]);
                for n in [b, d] {
                    if !neighbours[a].contains(&n) {
                        neighbours[a].push(n);
                    }
                }
            }
        }
        Quads {
            opposite,
            neighbours,
        }
    }

    fn opposite(&self, a: usize, b: usize, d: usize) -> Option<usize> {
        self.opposite.get(&(a, b.min(d), b.max(d))).copied()
    }

    /// The node after `cur` on the grid line from `prev`: the neighbour of `cur` that shares
    /// no quad with the edge (prev, cur).
    fn straight(&self, prev: usize, cur: usize) -> Option<usize> {
        let nb = &self.neighbours[cur];
        let beside: Vec<usize> = nb
            .iter()
            .copied()
            .filter(|&n| n != prev && self.opposite(cur, prev, n).is_some())
            .collect();
        let mut rest = nb
            .iter()
            .copied()
            .filter(|&n| n != prev && !beside.contains(&n));
        let next = rest.next();
        next.filter(|_| rest.next().is_none())
    }

    /// The grid line from corner `a` through `b` to the next corner (three neighbours).
    fn walk(&self, a: usize, b: usize) -> Result<Vec<usize>, String> {
        let mut line = vec![a, b];
        while self.neighbours[*line.last().unwrap_or(&a)].len() == 4 {
            let n = line.len();
            let next = self
                .straight(line[n - 2], line[n - 1])
                .ok_or_else(|| format!("a grid line stops at node {}", line[n - 1]))?;
            if line.len() > self.neighbours.len() {
                return Err("a grid line runs round without reaching a corner".into());
            }
            line.push(next);
        }
        Ok(line)
    }

    /// The grid of a face from its first row (`row[i]`, i along) and column (`col[j]`): node
    /// (i, j) at `g[j * row.len() + i]`.
    fn fill(&self, row: &[usize], col: &[usize]) -> Result<Vec<usize>, String> {
        let (ni, nj) = (row.len(), col.len());
        if row.first() != col.first() {
            return Err("a face's edges do not meet at its corner".into());
        }
        let mut g = vec![usize::MAX; ni * nj];
        g[..ni].copy_from_slice(row);
        for (j, &c) in col.iter().enumerate() {
            g[j * ni] = c;
        }
        for j in 0..nj - 1 {
            for i in 0..ni - 1 {
                let (a, b, d) = (g[j * ni + i], g[j * ni + i + 1], g[(j + 1) * ni + i]);
                g[(j + 1) * ni + i + 1] = self
                    .opposite(a, b, d)
                    .ok_or_else(|| format!("no quad at nodes {a}, {b}, {d}"))?;
            }
        }
        Ok(g)
    }
}

/// The skin's box: every skin node at its (i, j, k) on the walls. Err says why the six face
/// meshes are no structured box.
pub fn box_grid(mesh: &QuadMesh) -> Result<BoxGrid, String> {
    let quads = Quads::new(mesh);
    let valence = |n: usize| quads.neighbours[n].len();
    let used: Vec<usize> = (0..mesh.nodes.len()).filter(|&n| valence(n) > 0).collect();
    let corners: Vec<usize> = used.iter().copied().filter(|&n| valence(n) == 3).collect();
    if let Some(&odd) = used.iter().find(|&&n| !(3..=4).contains(&valence(n))) {
        return Err(format!(
            "node {odd} has {} neighbours: the wall meshes are no structured box",
            valence(odd)
        ));
    }
    if corners.len() != 8 {
        return Err(format!(
            "the wall meshes have {} block corners (nodes with three neighbours), not 8",
            corners.len()
        ));
    }
    let c0 = corners[0];
    let p = |n: usize| mesh.nodes[n];
    let mut first = quads.neighbours[c0].clone();
    let d = |n: usize| p(n) - p(c0);
    if d(first[0]).cross(d(first[1])).dot(d(first[2])) < 0.0 {
        first.swap(0, 1);
    }
    let [ex, ey, ez] = [0, 1, 2].map(|k| quads.walk(c0, first[k]));
    let (ex, ey, ez) = (ex?, ey?, ez?);
    let counts = [ex.len() - 1, ey.len() - 1, ez.len() - 1];
    let [l, m, n] = counts;
    // the faces through corner 0, then the far ones from their rows and columns there
    let bottom = quads.fill(&ex, &ey)?; // (i, j) at k = 0
    let front = quads.fill(&ex, &ez)?; // (i, k) at j = 0
    let left = quads.fill(&ey, &ez)?; // (j, k) at i = 0
    let top_row: Vec<usize> = (0..=l).map(|i| front[n * (l + 1) + i]).collect();
    let top_col: Vec<usize> = (0..=m).map(|j| left[n * (m + 1) + j]).collect();
    let top = quads.fill(&top_row, &top_col)?; // (i, j) at k = N
    let back_row: Vec<usize> = (0..=l).map(|i| bottom[m * (l + 1) + i]).collect();
    let back_col: Vec<usize> = (0..=n).map(|k| left[k * (m + 1) + m]).collect();
    let back = quads.fill(&back_row, &back_col)?; // (i, k) at j = M
    let right_row: Vec<usize> = (0..=m).map(|j| bottom[j * (l + 1) + l]).collect();
    let right_col: Vec<usize> = (0..=n).map(|k| front[k * (l + 1) + l]).collect();
    let right = quads.fill(&right_row, &right_col)?; // (j, k) at i = L
    let mut g = BoxGrid {
        counts,
        ids: vec![],
    };
    g.ids = vec![None; g.len()];
    let put = |g: &mut BoxGrid, i: usize, j: usize, k: usize, v: usize| -> Result<(), String> {
        let at = g.idx(i, j, k);
        match g.ids[at] {
            Some(w) if w != v => Err(format!(
                "the wall meshes do not close: nodes {w} and {v} both at block position ({i}, {j}, {k})"
            )),
            _ => {
                g.ids[at] = Some(v);
                Ok(())
            }
        }
    };
    for j in 0..=m {
        for i in 0..=l {
            put(&mut g, i, j, 0, bottom[j * (l + 1) + i])?;
            put(&mut g, i, j, n, top[j * (l + 1) + i])?;
        }
    }
    for k in 0..=n {
        for i in 0..=l {
            put(&mut g, i, 0, k, front[k * (l + 1) + i])?;
            put(&mut g, i, m, k, back[k * (l + 1) + i])?;
        }
        for j in 0..=m {
            put(&mut g, 0, j, k, left[k * (m + 1) + j])?;
            put(&mut g, l, j, k, right[k * (m + 1) + j])?;
        }
    }
    let walls = 2 * (l * m + l * n + m * n);
    if mesh.quads.len() != walls {
        return Err(format!(
            "the wall meshes have {} quads, a {l} × {m} × {n} block's walls {walls}",
            mesh.quads.len()
        ));
    }
    let mut seen: Vec<usize> = g.ids.iter().flatten().copied().collect();
    seen.sort_unstable();
    seen.dedup();
    if seen.len() != used.len() || seen.len() != g.ids.iter().flatten().count() {
        return Err("a wall node sits at two block positions: the walls are no box".into());
    }
    Ok(g)
}
