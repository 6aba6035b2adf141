//! One-to-one sweeps (docs/method.md, "Sweeps"): a solid that is no hex block but runs from a
//! source face to a target face through linking faces, each 4-sided. The source and the walls
//! are meshed as one shell by the shell plan (blocks, washers, fills on the source; each
//! linking face a map carrying its points), the walls read back as columns ([`columns`]), and
//! the source's mesh carried layer by layer to the target ([`layers`]), whose nodes are
//! projected onto its surface.

pub mod caps;
pub mod columns;
pub mod layers;

use super::quality::{hex_quality, hex_summary, HexQuality};
use super::{refuse, HexMesh, SolidMesh};
use crate::cad::welds::Weld;
use crate::error::{Error, Result};
use crate::geometry::geom::{project, FaceSurface, Lattice};
use crate::geometry::model::Face;
use crate::geometry::param::sample_loops;
use crate::mesh::{Block, QuadMesh, WeldNode};
use crate::options::{Fallback, MeshOptions, Method};
use crate::shell::{assign_welds, mesh_shell, nearest_nodes, ShellMesh};
pub use caps::{choose_caps, Caps};
use glam::{DVec2, DVec3};

/// How a sweep ran: its caps and layers, for the report and `inspect --solid`.
#[derive(Clone, Debug)]
pub struct SweepLayout {
    pub source: String,
    pub target: String,
    pub layers: usize,
    pub source_quads: usize,
}

/// A face's surface with a lattice over its loops' (u,v) box, to put points onto it.
struct Onto<'f> {
    face: &'f Face,
    lattice: Lattice,
}

impl<'f> Onto<'f> {
    fn new(face: &'f Face) -> Onto<'f> {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for b in sample_loops(face).iter().flat_map(|l| l.pts.iter()) {
            lo = lo.min(b.uv);
            hi = hi.max(b.uv);
        }
        let n = 16;
        let at = |a: f64, b: f64| -> Vec<f64> {
            (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
        };
        let lattice = Lattice::new(face.surface.as_ref(), &at(lo.x, hi.x), &at(lo.y, hi.y));
        Onto { face, lattice }
    }

    /// The surface's nearest point to `p`, its (u,v) and outward normal.
    fn foot(&self, p: DVec3) -> (DVec3, DVec2, DVec3) {
        let surf: &dyn FaceSurface = self.face.surface.as_ref();
        let uv = self.lattice.nearest(surf, p).unwrap_or_default();
        let pr = project(surf, p, uv);
        let n = surf.normal(pr.uv);
        let n = if self.face.orientation { n } else { -n };
        (pr.point, pr.uv, n)
    }
}

/// A source whose blocks leave no quad below this scaled Jacobian is kept without trying the
/// fill.
const GOOD_SOURCE: f64 = 0.5;

/// The source and the linking walls meshed as one shell, read back as columns.
struct Walls {
    shell: ShellMesh,
    skin: QuadMesh,
    source_quads: Vec<usize>,
    cols: columns::Columns,
}

/// Mesh the source and the walls (`walls`, every face but the target) with `points`, the
/// source by the all-quad fill when `fill`, else as the shell's blocks make it.
fn walls_of(
    solid: &str,
    walls: &[&Face],
    points: &[Weld],
    opts: &MeshOptions,
    caps: Caps,
    faces: &[&Face],
    fill: bool,
) -> Result<Walls> {
    let (source, target) = (faces[caps.source], faces[caps.target]);
    let wall_opts = MeshOptions {
        fallback: Fallback::Quad,
        fill: if fill { vec![source.index] } else { vec![] },
        join_chains: caps::rows(faces, caps).unwrap_or_default(),
        concave_chords: true,
        method: match opts.method {
            Method::Constrained => Method::Constrained,
            _ => Method::Plain,
        },
        ..opts.clone()
    };
    let mut shell = mesh_shell(walls, points, &wall_opts)?;
    if let Some(e) = shell.failed.first() {
        return Err(refuse(solid, format!("a wall could not be meshed: {e}")));
    }
    let skin = std::mem::take(&mut shell.mesh);
    if !skin.tris.is_empty() {
        return Err(refuse(
            solid,
            format!(
                "{} was meshed with triangles; a sweep needs quads",
                source.label()
            ),
        ));
    }
    let source_quads: Vec<usize> = skin
        .blocks
        .iter()
        .filter(|b| b.face == source.index)
        .flat_map(|b| b.quads.clone())
        .collect();
    let cols = columns::columns(&skin, &source_quads).map_err(|w| {
        refuse(
            solid,
            format!(
                "is no sweep from {} to {}: {w}",
                source.label(),
                target.label()
            ),
        )
    })?;
    Ok(Walls {
        shell,
        skin,
        source_quads,
        cols,
    })
}

/// The better walls: the source as its blocks make it, kept when none of its quads is below
/// [`GOOD_SOURCE`]; else filled to fit its walls, and of the two the one whose worst source
/// quad is better.
fn best_walls(
    solid: &str,
    faces: &[&Face],
    points: &[Weld],
    opts: &MeshOptions,
    caps: Caps,
) -> Result<Walls> {
    let walls: Vec<&Face> = (0..faces.len())
        .filter(|&k| k != caps.target)
        .map(|k| faces[k])
        .collect();
    let attempt = |fill: bool| walls_of(solid, &walls, points, opts, caps, faces, fill);
    let least_sj = |w: &Walls| {
        w.source_quads
            .iter()
            .map(|&q| w.skin.quality_of(q).scaled_jacobian)
            .fold(f64::INFINITY, f64::min)
    };
    match attempt(false) {
        Ok(w) if least_sj(&w) >= GOOD_SOURCE => Ok(w),
        first => match (first, attempt(true)) {
            (Ok(a), Ok(b)) => Ok(if least_sj(&b) > least_sj(&a) { b } else { a }),
            (Ok(w), Err(_)) | (Err(_), Ok(w)) => Ok(w),
            (Err(_), Err(e)) => Err(e),
        },
    }
}

/// A sweep's nodes and hexes, the skin with the target's quads added.
struct Carried {
    nodes: Vec<DVec3>,
    hexes: Vec<[usize; 8]>,
    /// The target's inside nodes (skin nodes, after the walls').
    target_nodes: std::ops::Range<usize>,
}

/// Carry the source's mesh through the walls' columns to the target (method.md, "Sweeps",
/// Layers and Hexes): the target's inside nodes and quads go into the walls' `skin`.
fn carry(
    solid: &str,
    w: &mut Walls,
    target: &Face,
    onto: &Onto,
    opts: &MeshOptions,
) -> Result<Carried> {
    let (skin, cols) = (&mut w.skin, &w.cols);
    let n = cols.layers;
    // the source's nodes: its boundary's (columns) and its inside
    let col_of = cols.of_node(skin.nodes.len());
    let mut inside: Vec<usize> = w
        .source_quads
        .iter()
        .flat_map(|&q| skin.quads[q])
        .filter(|&v| col_of[v].is_none())
        .collect();
    inside.sort_unstable();
    inside.dedup();
    let estimate = skin.nodes.len() + inside.len() * n;
    if estimate > opts.max_nodes {
        return Err(Error::TooManyNodes {
            face: solid.into(),
            nodes: estimate,
            max: opts.max_nodes,
        });
    }
    let rows: Vec<Vec<DVec3>> = (0..=n)
        .map(|k| cols.nodes.iter().map(|c| skin.nodes[c[k]]).collect())
        .collect();
    let inside_at: Vec<DVec3> = inside.iter().map(|&v| skin.nodes[v]).collect();
    let swept = layers::sweep_inside(&rows, &inside_at, &cols.segments, &|p| onto.foot(p).0);
    // numbering: the skin's nodes, the target's inside (skin too), then the layers' insides
    let n_inside = inside.len();
    let target_base = skin.nodes.len();
    let layer_base = target_base + n_inside;
    let mut local = vec![usize::MAX; skin.nodes.len()];
    for (i, &v) in inside.iter().enumerate() {
        local[v] = i;
    }
    let id = |k: usize, v: usize| -> usize {
        match col_of[v] {
            Some(c) => cols.nodes[c][k],
            None if k == 0 => v,
            None if k == n => target_base + local[v],
            None => layer_base + (k - 1) * n_inside + local[v],
        }
    };
    for &p in &swept[n - 1] {
        let (_, uv, normal) = onto.foot(p);
        skin.nodes.push(p);
        skin.uv.push(uv);
        skin.normals.push(normal);
    }
    let q0 = skin.quads.len();
    for &q in &w.source_quads {
        let s = skin.quads[q];
        // the source's quads run round its outward normal; the target's face the other way
        skin.quads.push([s[0], s[3], s[2], s[1]].map(|v| id(n, v)));
    }
    skin.blocks.push(Block {
        face: target.index,
        part: 0,
        name: crate::face::block_name(target.index, target.step_id, None),
        nodes: target_base..layer_base,
        quads: q0..skin.quads.len(),
        tris: 0..0,
    });
    skin.distortion.clear();
    skin.quality.clear();
    let mut nodes = skin.nodes.clone();
    for layer in &swept[..n - 1] {
        nodes.extend_from_slice(layer);
    }
    let mut hexes: Vec<[usize; 8]> = Vec::with_capacity(w.source_quads.len() * n);
    for k in 0..n {
        for &q in &w.source_quads {
            let s = skin.quads[q];
            let (a, b) = (s.map(|v| id(k, v)), s.map(|v| id(k + 1, v)));
            hexes.push([a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]);
        }
    }
    let signed: f64 = hexes
        .iter()
        .map(|h| {
            let p = h.map(|v| nodes[v]);
            (p[1] - p[0]).cross(p[3] - p[0]).dot(p[4] - p[0])
        })
        .sum();
    if signed < 0.0 {
        for h in &mut hexes {
            *h = [h[0], h[3], h[2], h[1], h[4], h[7], h[6], h[5]];
        }
    }
    Ok(Carried {
        nodes,
        hexes,
        target_nodes: target_base..layer_base,
    })
}

/// Each point's node, and how far a node moved to take one. Constrained: the walls' own,
/// and a point on the target takes the target's nearest free inside node, moved onto it;
/// plain and snap: the nearest skin node (snap moves it onto the point).
fn place_loads(
    c: &mut Carried,
    skin: &mut QuadMesh,
    faces: &[&Face],
    points: &[Weld],
    on_target: &[Weld],
    target: (&Face, &Onto),
    method: Method,
) -> Result<(Vec<WeldNode>, f64)> {
    let nodes = &mut c.nodes;
    let mut max_snap: f64 = 0.0;
    let loads = match method {
        Method::Constrained => {
            let mut loads = skin.welds.clone();
            for w in on_target {
                let (p, _, _) = target.1.foot(w.point);
                let Some(v) = c
                    .target_nodes
                    .clone()
                    .filter(|v| !loads.iter().any(|l| l.node == *v))
                    .min_by(|&a, &b| nodes[a].distance(p).total_cmp(&nodes[b].distance(p)))
                else {
                    return Err(Error::Weld {
                        face: target.0.label(),
                        weld: w.id.clone(),
                        what: "no free node of the swept target left for it".into(),
                    });
                };
                max_snap = max_snap.max(nodes[v].distance(p));
                nodes[v] = p;
                skin.nodes[v] = p;
                loads.push(WeldNode {
                    id: w.id.clone(),
                    node: v,
                    position: p,
                });
            }
            loads
        }
        _ => nearest_nodes(faces, points, &skin.nodes),
    };
    if method == Method::Snap {
        for w in &loads {
            max_snap = max_snap.max(nodes[w.node].distance(w.position));
            nodes[w.node] = w.position;
            skin.nodes[w.node] = w.position;
        }
    }
    Ok((loads, max_snap))
}

/// Mesh `faces`, one solid's, as a sweep from `caps.source` to `caps.target` with `points`
/// on its walls (the paper's Fig. 7–8 points, on any wall). `Constrained` meshes the source
/// and the linking walls with the points on nodes; a point on the target takes the target's
/// nearest interior node (moved onto it along the surface). `Plain` ignores the points; `Snap`
/// is plain, then the nearest wall node moves onto each point.
pub fn mesh_sweep(
    solid: &str,
    faces: &[&Face],
    points: &[Weld],
    opts: &MeshOptions,
    caps: Caps,
) -> Result<SolidMesh> {
    if opts.size.is_none() {
        return Err(Error::Options(format!(
            "{solid} is swept, not a hex block: give --size, not --counts"
        )));
    }
    let (source, target) = (faces[caps.source], faces[caps.target]);
    let per = assign_welds(faces, points);
    let wall_points: Vec<Weld> = per
        .iter()
        .enumerate()
        .filter(|&(k, _)| k != caps.target)
        .flat_map(|(_, p)| p.iter().cloned())
        .collect();
    let mut w = best_walls(solid, faces, &wall_points, opts, caps)?;
    let onto = Onto::new(target);
    let mut c = carry(solid, &mut w, target, &onto, opts)?;
    let (loads, max_snap) = place_loads(
        &mut c,
        &mut w.skin,
        faces,
        points,
        &per[caps.target],
        (target, &onto),
        opts.method,
    )?;
    let nodes = c.nodes;
    let point_to_node = loads
        .iter()
        .map(|w| nodes[w.node].distance(w.position))
        .fold(0.0, f64::max);
    let quality: Vec<HexQuality> = {
        use rayon::prelude::*;
        c.hexes
            .par_iter()
            .map(|h| hex_quality(&h.map(|v| nodes[v])))
            .collect()
    };
    let summary = hex_summary(&quality, &opts.limits);
    let (q, n) = (w.source_quads.len(), w.cols.layers);
    Ok(SolidMesh {
        hex: HexMesh {
            nodes,
            hexes: c.hexes,
            counts: [q, 1, n],
            skin: w.skin,
            loads,
            quality,
            sweep: Some(SweepLayout {
                source: source.label(),
                target: target.label(),
                layers: n,
                source_quads: q,
            }),
        },
        shell: w.shell,
        method: opts.method,
        summary,
        point_to_node,
        max_snap,
    })
}
