//! One face's arrays for the glTF writer: its vertices, the triangles of its quads and the
//! grid's edges, made from the grid's shape when the face is one structured grid of its own.

use crate::mesh::colour::triangle_value;
use crate::mesh::quality::tri_quality;
use crate::mesh::QuadMesh;

/// One face's arrays: a vertex per node it uses (the lines'; the triangles' too when colours
/// are per node), per-element corner vertices when colours are per element, the triangles (two
/// per quad) and the grid's edges.
pub(super) struct BlockArrays {
    /// Mesh node of each node-local vertex.
    pub(super) used: Vec<usize>,
    /// Per element colours: the node-local vertex of each triangle vertex (corners repeat).
    pub(super) corners: Option<Vec<u32>>,
    /// Colour value of each triangle vertex: per node the worst (lowest) of the elements round
    /// it, per element the element's own (D for a quad, [`triangle_value`] for a triangle).
    pub(super) value: Vec<f32>,
    /// Triangles, into the triangle vertices.
    pub(super) tri: Vec<u32>,
    /// Grid edges, into the node-local vertices.
    pub(super) lines: Vec<u32>,
    /// A structured grid block coloured per node: `used`, `tri` and `lines` are empty and
    /// follow from its shape, so they are made as they are written.
    pub(super) grid: Option<GridShape>,
}

/// A block whose nodes are its own, `m` × `n` quads row by row over them ([`grid_shape`]).
#[derive(Clone, Copy)]
pub(super) struct GridShape {
    pub(super) start: usize,
    pub(super) m: usize,
    pub(super) n: usize,
    /// Quads go (i,j), (i,j+1), (i+1,j+1), (i+1,j) (the face's normal against the grid's).
    pub(super) flipped: bool,
}

impl GridShape {
    /// Node-local corners of quad `k`, in the mesh's order.
    pub(super) fn corners(&self, k: usize) -> [u32; 4] {
        self.corners_at(k % self.m, k / self.m)
    }

    pub(super) fn edge_count(&self) -> usize {
        self.m * (self.n + 1) + self.n * (self.m + 1)
    }

    /// Triangle indices `r` (two triangles, six indices, a quad; `r` in whole quads but at
    /// the end), quad after quad along the rows.
    pub(super) fn tri_run(&self, r: std::ops::Range<usize>) -> Vec<u32> {
        const FAN: [usize; 6] = [0, 1, 2, 0, 2, 3];
        let (q0, q1) = (r.start / 6, r.end.div_ceil(6));
        let mut out = Vec::with_capacity(6 * (q1 - q0));
        let (mut i, mut j) = (q0 % self.m, q0 / self.m);
        for _ in q0..q1 {
            let c = self.corners_at(i, j);
            out.extend(FAN.map(|f| c[f]));
            i += 1;
            if i == self.m {
                (i, j) = (0, j + 1);
            }
        }
        out
    }

    /// Corners of quad (i, j), node-local, in the mesh's order.
    pub(super) fn corners_at(&self, i: usize, j: usize) -> [u32; 4] {
        let a = (j * (self.m + 1) + i) as u32;
        let up = (self.m + 1) as u32;
        if self.flipped {
            [a, a + up, a + up + 1, a + 1]
        } else {
            [a, a + 1, a + up + 1, a + up]
        }
    }

    /// Line indices `r` (two an edge; `r` in whole edges): the rows' edges, then the
    /// columns'.
    pub(super) fn line_run(&self, r: std::ops::Range<usize>) -> Vec<u32> {
        let (m, row_edges) = (self.m, self.m * (self.n + 1));
        let (e0, e1) = (r.start / 2, r.end.div_ceil(2));
        let mut out = Vec::with_capacity(2 * (e1 - e0));
        let (mut i, mut j) = (e0 % m, e0 / m);
        for _ in e0..e1.min(row_edges) {
            let a = (j * (m + 1) + i) as u32;
            out.extend([a, a + 1]);
            i += 1;
            if i == m {
                (i, j) = (0, j + 1);
            }
        }
        for c in e0.max(row_edges)..e1 {
            let a = (c - row_edges) as u32;
            out.extend([a, a + (m + 1) as u32]);
        }
        out
    }
}

/// The shape of `block` when it is one structured grid over nodes of its own (a single face's
/// mesh), checked quad by quad; None for shells whose faces share nodes, and for triangles.
pub(super) fn grid_shape(mesh: &QuadMesh, block: &crate::mesh::Block) -> Option<GridShape> {
    use rayon::prelude::*;
    let quads = &mesh.quads[block.quads.clone()];
    let (first, start) = (quads.first()?, block.nodes.start);
    if !block.tris.is_empty() || first[0] != start {
        return None;
    }
    let flipped = first[1] != start + 1;
    let up = if flipped { first[1] } else { first[3] }.checked_sub(start)?;
    let m = up.checked_sub(1).filter(|&m| m > 0)?;
    let n = quads.len() / m;
    if n * m != quads.len() || (m + 1) * (n + 1) != block.nodes.len() {
        return None;
    }
    let shape = GridShape {
        start,
        m,
        n,
        flipped,
    };
    let same = quads.par_iter().enumerate().all(|(k, q)| {
        q.iter()
            .zip(shape.corners(k))
            .all(|(&a, b)| a == start + b as usize)
    });
    same.then_some(shape)
}

/// Per node of a grid block, the worst D of the quads round it.
pub(super) fn grid_values(shape: GridShape, distortion: &[f32], quads_start: usize) -> Vec<f32> {
    use rayon::prelude::*;
    let (m, n) = (shape.m, shape.n);
    (0..(m + 1) * (n + 1))
        .into_par_iter()
        .map(|v| {
            let (i, j) = (v % (m + 1), v / (m + 1));
            let mut d = f32::INFINITY;
            for qj in j.saturating_sub(1)..j.min(n - 1) + 1 {
                for qi in i.saturating_sub(1)..i.min(m - 1) + 1 {
                    d = d.min(distortion[quads_start + qj * m + qi]);
                }
            }
            d
        })
        .collect()
}

impl BlockArrays {
    /// Triangle vertices: a corner each per element when colours are per element, else a
    /// vertex per node.
    pub(super) fn vertex_len(&self) -> usize {
        self.corners.as_ref().map_or(self.used_len(), |c| c.len())
    }

    pub(super) fn used_len(&self) -> usize {
        self.grid.map_or(self.used.len(), |g| (g.m + 1) * (g.n + 1))
    }

    /// Mesh node of node-local vertex `v`.
    pub(super) fn used_at(&self, v: usize) -> usize {
        self.grid.map_or_else(|| self.used[v], |g| g.start + v)
    }

    /// Mesh node of triangle vertex `v`.
    pub(super) fn node_of(&self, v: usize) -> usize {
        match &self.corners {
            Some(cs) => self.used[cs[v] as usize],
            None => self.used_at(v),
        }
    }

    pub(super) fn tri_len(&self) -> usize {
        self.grid.map_or(self.tri.len(), |g| 6 * g.m * g.n)
    }

    /// Triangle indices `r` (see [`GridShape::tri_run`]).
    pub(super) fn tri_run(&self, r: std::ops::Range<usize>) -> Vec<u32> {
        match self.grid {
            Some(g) => g.tri_run(r),
            None => self.tri[r].to_vec(),
        }
    }

    pub(super) fn lines_len(&self) -> usize {
        self.grid.map_or(self.lines.len(), |g| 2 * g.edge_count())
    }

    /// Line indices `r` (see [`GridShape::line_run`]).
    pub(super) fn line_run(&self, r: std::ops::Range<usize>) -> Vec<u32> {
        match self.grid {
            Some(g) => g.line_run(r),
            None => self.lines[r].to_vec(),
        }
    }
}

/// The arrays of `block`; `local` maps mesh nodes to local vertices (all `u32::MAX` between
/// blocks: it is reset before returning).
pub(super) fn block_arrays(
    mesh: &QuadMesh,
    block: &crate::mesh::Block,
    distortion: &[f32],
    by_element: bool,
    local: &mut [u32],
) -> BlockArrays {
    // per element colours give each element vertices of its own: listed
    match (!by_element).then(|| grid_shape(mesh, block)).flatten() {
        Some(g) => BlockArrays {
            used: vec![],
            corners: None,
            value: grid_values(g, distortion, block.quads.start),
            tri: vec![],
            lines: vec![],
            grid: Some(g),
        },
        None => listed_arrays(mesh, block, distortion, by_element, local),
    }
}

/// [`block_arrays`] for any block: the arrays listed, edges found once each.
pub(super) fn listed_arrays(
    mesh: &QuadMesh,
    block: &crate::mesh::Block,
    distortion: &[f32],
    by_element: bool,
    local: &mut [u32],
) -> BlockArrays {
    let quads = &mesh.quads[block.quads.clone()];
    let tris = &mesh.tris[block.tris.clone()];
    let mut used: Vec<usize> = Vec::new();
    for &i in quads.iter().flatten().chain(tris.iter().flatten()) {
        if local[i] == u32::MAX {
            local[i] = used.len() as u32;
            used.push(i);
        }
    }
    let corner_count = 4 * quads.len() + 3 * tris.len();
    let mut value = vec![f32::INFINITY; if by_element { 0 } else { used.len() }];
    let mut corners = by_element.then(|| Vec::with_capacity(corner_count));
    let mut tri = Vec::with_capacity(6 * quads.len() + 3 * tris.len());
    // unique edges without sorting: each is kept at its smaller end, which has few
    let mut at_min: Vec<[u32; 6]> = vec![[u32::MAX; 6]; used.len()];
    let mut overflow: Vec<(u32, u32)> = Vec::new();
    let mut lines: Vec<u32> = Vec::with_capacity(4 * quads.len() + 3 * tris.len());
    let mut edge = |a: u32, b: u32, lines: &mut Vec<u32>| {
        let (a, b) = (a.min(b), a.max(b));
        let slot = &mut at_min[a as usize];
        if slot.contains(&b) {
            return;
        }
        if let Some(free) = slot.iter_mut().find(|x| **x == u32::MAX) {
            *free = b;
            lines.extend_from_slice(&[a, b]);
        } else if !overflow.contains(&(a, b)) {
            overflow.push((a, b));
            lines.extend_from_slice(&[a, b]);
        }
    };
    // an element's corners (node-local), its colour value, and its triangles by corner number
    let mut element = |l: &[u32], d: f64, fan: &[u32], lines: &mut Vec<u32>| {
        let d = d as f32;
        for c in 0..l.len() {
            edge(l[c], l[(c + 1) % l.len()], lines);
        }
        match corners.as_mut() {
            Some(cs) => {
                let base = cs.len() as u32;
                cs.extend_from_slice(l);
                value.extend(std::iter::repeat_n(d, l.len()));
                tri.extend(fan.iter().map(|&k| base + k));
            }
            None => {
                for &v in l {
                    let w = &mut value[v as usize];
                    *w = w.min(d);
                }
                tri.extend(fan.iter().map(|&k| l[k as usize]));
            }
        }
    };
    for (k, q) in quads.iter().enumerate() {
        let l = q.map(|i| local[i]);
        let d = distortion[block.quads.start + k] as f64;
        element(&l, d, &[0, 1, 2, 0, 2, 3], &mut lines);
    }
    for t in tris {
        let up = t.iter().map(|&i| mesh.normals[i]).sum::<glam::DVec3>();
        let d = triangle_value(&tri_quality(&t.map(|i| mesh.nodes[i]), Some(up)));
        element(&t.map(|i| local[i]), d, &[0, 1, 2], &mut lines);
    }
    for &i in &used {
        local[i] = u32::MAX;
    }
    BlockArrays {
        used,
        corners,
        value,
        tri,
        lines,
        grid: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Block;
    use glam::DVec3;

    /// A 3 × 2 grid of quads, in either orientation, and a distortion per quad.
    fn grid_mesh(flipped: bool) -> (QuadMesh, Vec<f32>) {
        let (m, n) = (3, 2);
        let mut mesh = QuadMesh::default();
        for j in 0..=n {
            for i in 0..=m {
                mesh.nodes
                    .push(DVec3::new(i as f64, j as f64 + 0.1 * i as f64, 0.0));
                mesh.normals.push(DVec3::Z);
            }
        }
        for j in 0..n {
            for i in 0..m {
                let a = j * (m + 1) + i;
                let (b, c, d) = (a + 1, a + m + 2, a + m + 1);
                mesh.quads
                    .push(if flipped { [a, d, c, b] } else { [a, b, c, d] });
            }
        }
        mesh.blocks.push(Block {
            face: 0,
            part: 0,
            name: "f".into(),
            nodes: 0..mesh.nodes.len(),
            quads: 0..mesh.quads.len(),
            tris: 0..0,
        });
        let d = (0..mesh.quads.len())
            .map(|k| 0.5 + 0.07 * k as f32)
            .collect();
        (mesh, d)
    }

    #[test]
    fn a_structured_grid_makes_the_arrays_the_listing_makes() {
        for flipped in [false, true] {
            let (mesh, d) = grid_mesh(flipped);
            let mut local = vec![u32::MAX; mesh.nodes.len()];
            let fast = block_arrays(&mesh, &mesh.blocks[0], &d, false, &mut local);
            let listed = listed_arrays(&mesh, &mesh.blocks[0], &d, false, &mut local);
            assert!(fast.grid.is_some() && listed.grid.is_none());
            // the same triangles, in the same order and orientation, by mesh node
            // (made in runs of one and of two quads or edges, as the writer's chunks end)
            let runs =
                |len: usize, step: usize, run: &dyn Fn(std::ops::Range<usize>) -> Vec<u32>| {
                    (0..len)
                        .step_by(step)
                        .flat_map(|s| run(s..(s + step).min(len)))
                        .collect::<Vec<u32>>()
                };
            let tris = |a: &BlockArrays, step: usize| -> Vec<usize> {
                runs(a.tri_len(), step, &|r| a.tri_run(r))
                    .into_iter()
                    .map(|v| a.node_of(v as usize))
                    .collect()
            };
            assert_eq!(tris(&fast, 6), tris(&listed, 6));
            assert_eq!(tris(&fast, 12), tris(&listed, 7));
            // the same edges, each once
            let edges = |a: &BlockArrays, step: usize| {
                let lines = runs(a.lines_len(), step, &|r| a.line_run(r));
                let mut e: Vec<(usize, usize)> = lines
                    .chunks(2)
                    .map(|xy| {
                        let (x, y) = (xy[0], xy[1]);
                        let (x, y) = (a.used_at(x as usize), a.used_at(y as usize));
                        (x.min(y), x.max(y))
                    })
                    .collect();
                e.sort();
                e
            };
            assert_eq!(edges(&fast, 2), edges(&listed, 2));
            assert_eq!(edges(&fast, 4), edges(&listed, 3));
            assert_eq!(edges(&fast, 2).len(), 3 * 3 + 2 * 4);
            // each node's colour value: the worst D of its quads
            for v in 0..fast.used_len() {
                let node = fast.used_at(v);
                let w = (0..listed.used_len())
                    .find(|&w| listed.used_at(w) == node)
                    .unwrap();
                assert_eq!(fast.value[v], listed.value[w], "node {node}");
            }
        }
    }

    #[test]
    fn a_shared_or_irregular_block_is_not_taken_for_a_grid() {
        let (mut mesh, _) = grid_mesh(false);
        mesh.quads.swap(0, 1);
        assert!(grid_shape(&mesh, &mesh.blocks[0]).is_none());
        let (mut mesh, _) = grid_mesh(false);
        mesh.blocks[0].nodes = 0..mesh.nodes.len() - 1;
        assert!(grid_shape(&mesh, &mesh.blocks[0]).is_none());
    }
}
