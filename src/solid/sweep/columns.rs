//! The linking walls read as columns (docs/method.md, "Sweeps"): from each node on the source's
//! boundary, the wall edge that rises from it, then straight on, node by node, to the walls'
//! free edge round the target. Straight on through a four-neighbour node is the edge that
//! shares no quad with the one it came by, as `skin.rs` walks a box's edges.

use crate::mesh::QuadMesh;
use std::collections::HashMap;

/// The walls' columns: `nodes[c]` the skin nodes of column `c` from the source (layer 0) to
/// the target (layer `layers`).
#[derive(Debug)]
pub struct Columns {
    pub nodes: Vec<Vec<usize>>,
    pub layers: usize,
    /// The source's boundary edges as pairs of columns, oriented as the source's quads run.
    pub segments: Vec<[usize; 2]>,
}

impl Columns {
    /// The column of each source boundary node (None for the source's interior nodes).
    pub fn of_node(&self, n_nodes: usize) -> Vec<Option<usize>> {
        let mut out = vec![None; n_nodes];
        for (c, col) in self.nodes.iter().enumerate() {
            out[col[0]] = Some(c);
        }
        out
    }
}

fn key(a: usize, b: usize) -> (usize, usize) {
    (a.min(b), a.max(b))
}

fn node_at(skin: &QuadMesh, p: usize) -> String {
    let v = skin.nodes[p];
    format!("({:.4}, {:.4}, {:.4})", v.x, v.y, v.z)
}

/// The skin's edges and quads, to walk a column.
struct Walk<'a> {
    skin: &'a QuadMesh,
    nbrs: &'a [Vec<usize>],
    quads_of: &'a HashMap<(usize, usize), Vec<usize>>,
    in_source: &'a [bool],
    free: &'a [bool],
}

impl Walk<'_> {
    fn shares_quad(&self, a: (usize, usize), b: (usize, usize)) -> bool {
        let qa = &self.quads_of[&key(a.0, a.1)];
        self.quads_of[&key(b.0, b.1)].iter().any(|q| qa.contains(q))
    }

    /// The column from source boundary node `b`: the one wall edge that rises from it, then
    /// straight on to the walls' free edge.
    fn column(&self, b: usize) -> std::result::Result<Vec<usize>, String> {
        let rising: Vec<usize> = self.nbrs[b]
            .iter()
            .copied()
            .filter(|&c| {
                self.quads_of[&key(b, c)]
                    .iter()
                    .all(|&q| !self.in_source[q])
            })
            .collect();
        let [first] = rising[..] else {
            return Err(format!(
                "{} wall edges rise from the source's node at {}, not 1",
                rising.len(),
                node_at(self.skin, b)
            ));
        };
        let mut col = vec![b, first];
        while col.len() <= self.skin.nodes.len() {
            let (prev, cur) = (col[col.len() - 2], col[col.len() - 1]);
            let on: Vec<usize> = self.nbrs[cur]
                .iter()
                .copied()
                .filter(|&c| c != prev && !self.shares_quad((prev, cur), (cur, c)))
                .collect();
            match on[..] {
                [] => break,
                [next] => col.push(next),
                _ => {
                    return Err(format!(
                        "the walls are not structured at {} ({} edges on from it)",
                        node_at(self.skin, cur),
                        on.len()
                    ))
                }
            }
        }
        let top = *col.last().expect("two nodes at least");
        if !self.free[top] {
            return Err(format!(
                "a wall's grid line from {} ends at {}, not at the target",
                node_at(self.skin, b),
                node_at(self.skin, top)
            ));
        }
        Ok(col)
    }
}

/// Read the columns of `skin` (the source's quads `source` and the linking walls' quads, one
/// conforming mesh), or say why the walls are no sweep's.
pub fn columns(skin: &QuadMesh, source: &[usize]) -> std::result::Result<Columns, String> {
    let n = skin.nodes.len();
    let mut in_source = vec![false; skin.quads.len()];
    for &q in source {
        in_source[q] = true;
    }
    let mut quads_of: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    let mut nbrs: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (e, q) in skin.quads.iter().enumerate() {
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            let list = quads_of.entry(key(a, b)).or_default();
            if list.is_empty() {
                nbrs[a].push(b);
                nbrs[b].push(a);
            }
            list.push(e);
        }
    }
    // the source's boundary: edges of one source quad only, in that quad's direction
    let mut seg_nodes: Vec<[usize; 2]> = Vec::new();
    for &e in source {
        let q = skin.quads[e];
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            let on = quads_of[&key(a, b)]
                .iter()
                .filter(|&&x| in_source[x])
                .count();
            if on == 1 {
                seg_nodes.push([a, b]);
            }
        }
    }
    if seg_nodes.is_empty() {
        return Err("the source has no boundary".into());
    }
    let mut starts: Vec<usize> = seg_nodes.iter().flatten().copied().collect();
    starts.sort_unstable();
    starts.dedup();
    let free = skin.on_boundary();
    let at = |p: usize| node_at(skin, p);
    let walk = Walk {
        skin,
        nbrs: &nbrs,
        quads_of: &quads_of,
        in_source: &in_source,
        free: &free,
    };
    let nodes = starts
        .iter()
        .map(|&b| walk.column(b))
        .collect::<std::result::Result<Vec<_>, String>>()?;
    let layers = nodes[0].len() - 1;
    if let Some(c) = nodes.iter().find(|c| c.len() - 1 != layers) {
        return Err(format!(
            "the walls' columns have {} and {} rows (from {} and {})",
            layers,
            c.len() - 1,
            at(nodes[0][0]),
            at(c[0])
        ));
    }
    let mut seen = vec![false; n];
    for &p in nodes.iter().flatten() {
        if std::mem::replace(&mut seen[p], true) {
            return Err(format!("two of the walls' columns meet at {}", at(p)));
        }
    }
    // round the target the walls' free edge must be the columns' tops, and nothing else
    let tops = nodes.len();
    let free_count = free.iter().filter(|&&f| f).count();
    if free_count != tops {
        return Err(format!(
            "the walls leave {} open nodes besides the {tops} round the target",
            free_count - tops.min(free_count)
        ));
    }
    let col_of: HashMap<usize, usize> = starts.iter().enumerate().map(|(c, &b)| (b, c)).collect();
    let segments = seg_nodes.iter().map(|s| s.map(|p| col_of[&p])).collect();
    Ok(Columns {
        nodes,
        layers,
        segments,
    })
}
