//! Where the blocks of one face meet (docs/method.md, "Blocks", block corners): a corner inside
//! the face joins three blocks (or five), and each block, mapped on its own, keeps its corner
//! square, so the others there get 135° (a rounded rectangle's O-grid, the corners of a
//! polygon's). Once the shell's shared nodes are merged, the nodes round each such corner
//! move by the guarded local search of `mesh::relax` over the face's blocks as one mesh: a
//! move is kept only when the worst element round the node gets better.

use crate::geometry::model::Face;
use crate::mesh::relax::{grow, relax};
use crate::mesh::QuadMesh;
use crate::options::MeshOptions;
use crate::report::FaceReport;
use std::collections::{BTreeMap, HashMap};

/// Smoothing sweeps round the block corners.
const SWEEPS: usize = 30;
/// Rings of nodes round an irregular corner that may move.
const RINGS: usize = 2;

/// Smooth round the block corners inside each split face of `mesh` (`faces`: the shell's
/// faces, blocks included; `reports` theirs), and refresh the quality of the blocks touched.
pub(super) fn relax_block_corners(
    mesh: &mut QuadMesh,
    faces: &[&Face],
    reports: &mut [FaceReport],
    opts: &MeshOptions,
) {
    let mut groups: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    for (k, b) in mesh.blocks.iter().enumerate() {
        if !b.quads.is_empty() && b.tris.is_empty() {
            groups.entry((b.part, b.face)).or_default().push(k);
        }
    }
    // every reported weld's node is one of the mesh's welds
    let mut weld = vec![false; mesh.nodes.len()];
    for w in &mesh.welds {
        weld[w.node] = true;
    }
    // a block's surface: any block of its face's
    let split: HashMap<usize, &Face> = faces
        .iter()
        .filter(|f| f.block.is_some())
        .map(|&f| (f.index, f))
        .collect();
    let mut touched: Vec<usize> = vec![];
    for ((_, index), blocks) in groups {
        let Some(&face) = split.get(&index) else {
            continue;
        };
        if blocks.len() < 2 {
            continue;
        }
        let quads: Vec<usize> = blocks
            .iter()
            .flat_map(|&b| mesh.blocks[b].quads.clone())
            .collect();
        if smooth_group(mesh, &quads, &weld, face) {
            touched.extend(blocks);
        }
    }
    if touched.is_empty() {
        return;
    }
    mesh.quality.clear();
    mesh.distortion.clear();
    super::remeasure_blocks(mesh, reports, touched, opts);
}

/// Smooth the nodes of `quads` (one face's blocks) within [`RINGS`] of an inner node that is
/// not in four of them; the group's boundary and the welds stay. Returns whether any moved.
fn smooth_group(mesh: &mut QuadMesh, quads: &[usize], weld: &[bool], face: &Face) -> bool {
    // the group as a mesh of its own
    let mut local: HashMap<usize, usize> = HashMap::new();
    let mut sub = QuadMesh::default();
    let mut global = vec![];
    for &q in quads {
        let mut lq = [0; 4];
        for (c, &v) in mesh.quads[q].iter().enumerate() {
            lq[c] = *local.entry(v).or_insert_with(|| {
                global.push(v);
                sub.nodes.push(mesh.nodes[v]);
                sub.uv.push(mesh.uv[v]);
                sub.normals.push(mesh.normals[v]);
                global.len() - 1
            });
        }
        sub.quads.push(lq);
    }
    let n = sub.nodes.len();
    let mut fixed = vec![false; n];
    for [a, b] in sub.boundary_edges() {
        fixed[a] = true;
        fixed[b] = true;
    }
    let mut uses = vec![0usize; n];
    for q in &sub.quads {
        for &v in q {
            uses[v] += 1;
        }
    }
    // an inner node in other than four quads, and the rings round it
    let mut near: Vec<bool> = (0..n).map(|v| !fixed[v] && uses[v] != 4).collect();
    if !near.iter().any(|&x| x) {
        return false;
    }
    grow(&sub, &mut near, RINGS);
    let movable: Vec<usize> = (0..n)
        .filter(|&v| near[v] && !fixed[v] && !weld[global[v]])
        .collect();
    if movable.is_empty() || relax(&mut sub, &movable, face.surface.as_ref(), SWEEPS) == 0 {
        return false;
    }
    for &v in &movable {
        let g = global[v];
        mesh.nodes[g] = sub.nodes[v];
        mesh.uv[g] = sub.uv[v];
        mesh.normals[g] = sub.normals[v];
    }
    true
}
