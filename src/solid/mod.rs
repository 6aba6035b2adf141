//! Solids as logical hex blocks (the paper's Fig. 7–8): a solid of six mappable faces that
//! meet as a topological cube. The six faces are meshed first as one conforming shell by the
//! shell plan, so every point's soft points ride the chains round the block; the skin is read
//! back as a structured box ([`skin`]) and the interior filled by 3-D TFI ([`tfi`]).
//! docs/method.md, "Solids"; docs/ARCHITECTURE.md, "Solids".

pub mod quality;
pub mod skin;
pub mod sweep;
pub mod tfi;

use crate::blocks::shared_edge_pairs;
use crate::cad::welds::Weld;
use crate::error::{Error, Result};
use crate::geometry::model::Face;
use crate::mesh::quality::QualitySummary;
use crate::mesh::{QuadMesh, WeldNode};
use crate::options::{MeshOptions, Method, JOIN_TOL};
use crate::shell::{mesh_shell, nearest_nodes, ShellMesh};
use crate::tfi::sides::{analyse, Sides};
use crate::util::unionfind::UnionFind;
use glam::DVec3;
use quality::{hex_quality, hex_summary, HexQuality};
use skin::BoxGrid;

/// A hex mesh of one block.
#[derive(Debug)]
pub struct HexMesh {
    /// The skin's nodes first (in the skin's order), then the interior's.
    pub nodes: Vec<DVec3>,
    /// Hexahedra in VTK order, positive volume.
    pub hexes: Vec<[usize; 8]>,
    /// (L, M, N): hexes along the block's three directions; a sweep's are (the source's
    /// quads, 1, layers).
    pub counts: [usize; 3],
    /// The wall meshes: the shell of the six faces, node for node the first of `nodes`.
    pub skin: QuadMesh,
    /// The points (loads, welds) on nodes.
    pub loads: Vec<WeldNode>,
    pub quality: Vec<HexQuality>,
    /// A sweep's caps and layers (None for a hex block).
    pub sweep: Option<sweep::SweepLayout>,
}

impl HexMesh {
    /// `L x M x N = H hexes, K nodes, P points on nodes` (a sweep: `Q quads x N layers`).
    pub fn counts_text(&self) -> String {
        let c = self.counts;
        if let Some(s) = &self.sweep {
            return format!(
                "swept from {} to {}: {} quads x {} layers = {} hexes, {} nodes, {} points on nodes",
                s.source,
                s.target,
                s.source_quads,
                s.layers,
                self.hexes.len(),
                self.nodes.len(),
                self.loads.len()
            );
        }
        format!(
            "{} x {} x {} = {} hexes, {} nodes, {} points on nodes",
            c[0],
            c[1],
            c[2],
            self.hexes.len(),
            self.nodes.len(),
            self.loads.len()
        )
    }

    /// The skin with each quad's distortion the adjacent hex's D (for the viewers' colours)
    /// and the loads as its welds.
    pub fn coloured_skin(&self) -> QuadMesh {
        let mut skin = self.skin.clone();
        let mut quality = skin.quad_quality();
        let key = |v: [usize; 4]| {
            let mut k = v;
            k.sort_unstable();
            k
        };
        let of_quad: std::collections::HashMap<[usize; 4], usize> = skin
            .quads
            .iter()
            .enumerate()
            .map(|(e, q)| (key(*q), e))
            .collect();
        for (h, q) in self.hexes.iter().zip(&self.quality) {
            for f in quality::HEX_FACES {
                if let Some(&e) = of_quad.get(&key(f.map(|c| h[c]))) {
                    quality[e].distortion = q.distortion;
                }
            }
        }
        skin.quality = quality;
        skin.welds = self.loads.clone();
        skin
    }
}

/// A meshed solid: the hexes, the shell that gave their walls, and their quality.
#[derive(Debug)]
pub struct SolidMesh {
    pub hex: HexMesh,
    /// The walls' shell: its reports and summary (its mesh is `hex.skin`).
    pub shell: ShellMesh,
    pub method: Method,
    pub summary: QualitySummary,
    /// Largest distance from a point to its node.
    pub point_to_node: f64,
    /// Largest distance a wall node moved onto a point (snap).
    pub max_snap: f64,
}

fn refuse(solid: &str, what: String) -> Error {
    Error::Unmappable {
        face: solid.into(),
        what,
    }
}

/// Refuse a solid that is no logical hex block, naming the face that breaks it: six faces,
/// each 4-sided without holes, each meeting four others and opposite the sixth.
pub fn check_block(solid: &str, faces: &[&Face]) -> Result<()> {
    if faces.len() != 6 {
        return Err(refuse(
            solid,
            format!(
                "has {} faces; a hex block needs 6 meeting as a topological cube",
                faces.len()
            ),
        ));
    }
    for f in faces {
        let an = analyse(f, None);
        let why = match &an.sides {
            _ if an.holes > 0 => Some(format!("{} has a hole", f.label())),
            Ok(Sides::Four { .. }) => None,
            Ok(Sides::Three { .. }) => Some(format!("{} has 3 corners, not 4", f.label())),
            Err(e) => Some(format!("{}: {e}", f.label())),
        };
        if let Some(w) = why {
            return Err(refuse(solid, format!("is no hex block: {w}")));
        }
    }
    let mut meets = [[false; 6]; 6];
    for ((a, _), (b, _)) in shared_edge_pairs(faces) {
        meets[a][b] = true;
        meets[b][a] = true;
    }
    for (k, f) in faces.iter().enumerate() {
        let n = meets[k].iter().filter(|&&m| m).count();
        if n != 4 {
            return Err(refuse(
                solid,
                format!(
                    "is no hex block: {} meets {n} of the other faces, not 4",
                    f.label()
                ),
            ));
        }
    }
    Ok(())
}

/// Side middles with their direction, and each direction's mean length.
type Directions = (Vec<(DVec3, usize)>, [f64; 3]);

/// The block's three edge directions: each face's four sides (their middles, as the shell
/// plan sees them) by direction, 0 the longest on average, and each direction's mean length.
/// Opposite sides of a face run alike, and so do the two faces' sides on one edge.
fn directions(solid: &str, faces: &[&Face]) -> Result<Directions> {
    let mut slots = vec![]; // (middle, length), 4 per face in P, Q, R, S order
    for f in faces {
        let Ok(Sides::Four { p, q, r, s, .. }) = &analyse(f, None).sides else {
            return Err(refuse(solid, format!("{} is not 4-sided", f.label())));
        };
        slots.extend([p, q, r, s].map(|c| (c.point_at(0.5).p, c.length())));
    }
    let scale = slots.iter().map(|s| s.1).fold(0.0, f64::max);
    let mut uf = UnionFind::new(slots.len());
    for f in 0..faces.len() {
        uf.union(4 * f, 4 * f + 1, false);
        uf.union(4 * f + 2, 4 * f + 3, false);
    }
    for a in 0..slots.len() {
        for b in a + 1..slots.len() {
            if slots[a].0.distance(slots[b].0) <= JOIN_TOL * scale {
                uf.union(a, b, false);
            }
        }
    }
    let mut roots: Vec<usize> = (0..slots.len()).map(|k| uf.find(k).0).collect();
    let mut classes = roots.clone();
    classes.sort_unstable();
    classes.dedup();
    if classes.len() != 3 {
        return Err(refuse(
            solid,
            format!(
                "is no hex block: its faces' sides run in {} directions, not 3",
                classes.len()
            ),
        ));
    }
    let mean = |c: usize| {
        let l: Vec<f64> = (0..slots.len())
            .filter(|&k| roots[k] == c)
            .map(|k| slots[k].1)
            .collect();
        l.iter().sum::<f64>() / l.len() as f64
    };
    classes.sort_by(|&a, &b| mean(b).total_cmp(&mean(a)));
    let lens = [mean(classes[0]), mean(classes[1]), mean(classes[2])];
    for r in roots.iter_mut() {
        *r = classes.iter().position(|c| c == r).unwrap_or(0);
    }
    Ok((
        slots.iter().zip(roots).map(|(s, d)| (s.0, d)).collect(),
        lens,
    ))
}

/// Every node of the box numbered (the skin's own, then the interior's in box order), each
/// box position's node, and the hexes.
fn number(g: &BoxGrid, skin: &[DVec3], all: &[DVec3]) -> (Vec<DVec3>, Vec<usize>, Vec<[usize; 8]>) {
    let [l, m, n] = g.counts;
    let mut nodes = skin.to_vec();
    let mut id = vec![0; g.len()];
    for (at, p) in all.iter().enumerate() {
        id[at] = match g.ids[at] {
            Some(s) => s,
            None => {
                nodes.push(*p);
                nodes.len() - 1
            }
        };
    }
    let mut hexes = Vec::with_capacity(l * m * n);
    for k in 0..n {
        for j in 0..m {
            for i in 0..l {
                let v = |a: usize, b: usize, c: usize| id[g.idx(i + a, j + b, k + c)];
                hexes.push([
                    v(0, 0, 0),
                    v(1, 0, 0),
                    v(1, 1, 0),
                    v(0, 1, 0),
                    v(0, 0, 1),
                    v(1, 0, 1),
                    v(1, 1, 1),
                    v(0, 1, 1),
                ]);
            }
        }
    }
    (nodes, id, hexes)
}

/// The box's counts, its longest direction first (by the four edges' summed polyline
/// lengths), as `counts` takes them.
fn longest_first(g: &BoxGrid, nodes: &[DVec3], id: &[usize]) -> [usize; 3] {
    let c = g.counts;
    let at = |a: [usize; 3]| nodes[id[g.idx(a[0], a[1], a[2])]];
    let edge_len = |d: usize| {
        let others: Vec<usize> = (0..3).filter(|&k| k != d).collect();
        let mut total = 0.0;
        for (x, y) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let mut a = [0; 3];
            a[others[0]] = x * c[others[0]];
            a[others[1]] = y * c[others[1]];
            for t in 0..c[d] {
                let (mut p, mut q) = (a, a);
                p[d] = t;
                q[d] = t + 1;
                total += at(p).distance(at(q));
            }
        }
        total
    };
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| edge_len(b).total_cmp(&edge_len(a)));
    order.map(|d| c[d])
}

/// Mesh `faces`, one solid's, as a hex block with `points` on its walls, or, when it is no
/// block, as a sweep ([`sweep`]). `Constrained` meshes the walls with the points on nodes,
/// then the interior; `Plain` ignores them; `Snap` is plain, then the nearest wall node moves
/// onto each point (Fig. 7). `counts` fixes a block's hexes along the three directions,
/// longest first (soft points may add to them); else `opts.size` decides.
pub fn mesh_solid(
    solid: &str,
    faces: &[&Face],
    points: &[Weld],
    opts: &MeshOptions,
    counts: Option<[usize; 3]>,
) -> Result<SolidMesh> {
    mesh_solid_from(solid, faces, points, opts, counts, None)
}

/// What [`mesh_solid`] would do with `faces`: a hex block, a sweep between two caps, or
/// neither and why (one line naming the faces).
pub fn plan_solid(
    solid: &str,
    faces: &[&Face],
    points: &[Weld],
    source: Option<usize>,
) -> Result<Option<sweep::Caps>> {
    if source.is_none() && check_block(solid, faces).is_ok() {
        return Ok(None);
    }
    match sweep::choose_caps(faces, points, source) {
        Ok(c) => Ok(Some(c)),
        Err(why) => {
            let block = match check_block(solid, faces) {
                Err(Error::Unmappable { what, .. }) => what,
                _ => "is a hex block".into(),
            };
            Err(refuse(solid, format!("{block}, and {why}")))
        }
    }
}

/// [`mesh_solid`], the sweep's source fixed by `source` (a face index of the file) when given.
pub fn mesh_solid_from(
    solid: &str,
    faces: &[&Face],
    points: &[Weld],
    opts: &MeshOptions,
    counts: Option<[usize; 3]>,
    source: Option<usize>,
) -> Result<SolidMesh> {
    if let Some(caps) = plan_solid(solid, faces, points, source)? {
        if counts.is_some() {
            return Err(Error::Options(format!(
                "{solid} is swept, not a hex block: give --size, not --counts"
            )));
        }
        // a sweep that fails says why the solid was no block too
        return sweep::mesh_sweep(solid, faces, points, opts, caps).map_err(|e| match e {
            Error::Unmappable { face, what } => match check_block(solid, faces) {
                Err(Error::Unmappable { what: block, .. }) => Error::Unmappable {
                    face,
                    what: format!("{block}, and {what}"),
                },
                _ => Error::Unmappable { face, what },
            },
            e => e,
        });
    }
    let (size, chain_counts) = match counts {
        Some(c) => {
            let (slots, lens) = directions(solid, faces)?;
            let size = (0..3).map(|d| lens[d] / c[d] as f64).sum::<f64>() / 3.0;
            (
                Some(size),
                slots.into_iter().map(|(m, d)| (m, c[d])).collect(),
            )
        }
        None => (opts.size, vec![]),
    };
    let walls = MeshOptions {
        size,
        chain_counts,
        blocks: false,
        fallback: crate::options::Fallback::None,
        method: match opts.method {
            Method::Constrained => Method::Constrained,
            _ => Method::Plain,
        },
        ..opts.clone()
    };
    let mut shell = mesh_shell(faces, points, &walls)?;
    if let Some(e) = shell.failed.first() {
        return Err(refuse(solid, format!("a wall could not be meshed: {e}")));
    }
    let g = skin::box_grid(&shell.mesh)
        .map_err(|w| refuse(solid, format!("its wall meshes are no block: {w}")))?;
    if g.len() > opts.max_nodes {
        return Err(Error::TooManyNodes {
            face: solid.into(),
            nodes: g.len(),
            max: opts.max_nodes,
        });
    }
    let skin_nodes = &shell.mesh.nodes;
    let wall = |i: usize, j: usize, k: usize| {
        skin_nodes[g.ids[g.idx(i, j, k)].expect("wall positions are skin nodes")]
    };
    let all = tfi::interior(&g, &wall);
    let (mut nodes, id, hexes) = number(&g, skin_nodes, &all);
    // the walls' mesh is the skin: moved, not copied (the shell keeps its reports)
    let mut skin = std::mem::take(&mut shell.mesh);
    let loads = match opts.method {
        Method::Constrained => skin.welds.clone(),
        _ => nearest_nodes(faces, points, &skin.nodes),
    };
    let mut max_snap: f64 = 0.0;
    if opts.method == Method::Snap {
        for w in &loads {
            max_snap = max_snap.max(nodes[w.node].distance(w.position));
            nodes[w.node] = w.position;
            skin.nodes[w.node] = w.position;
        }
        skin.quality.clear();
    }
    let point_to_node = loads
        .iter()
        .map(|w| nodes[w.node].distance(w.position))
        .fold(0.0, f64::max);
    let counts = longest_first(&g, &nodes, &id);
    let quality: Vec<HexQuality> = {
        use rayon::prelude::*;
        hexes
            .par_iter()
            .map(|h| hex_quality(&h.map(|v| nodes[v])))
            .collect()
    };
    let summary = hex_summary(&quality, &opts.limits);
    Ok(SolidMesh {
        hex: HexMesh {
            nodes,
            hexes,
            counts,
            skin,
            loads,
            quality,
            sweep: None,
        },
        shell,
        method: opts.method,
        summary,
        point_to_node,
        max_snap,
    })
}
