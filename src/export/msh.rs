//! gmsh `.msh` 4.1 (ASCII): one surface entity and physical group per face, the weld nodes as
//! point entities in a physical group "welds". Quads are type 3; triangles of filled faces
//! (the triangle fallback) are type 2, tagged after every quad.

use super::text::{ints_line, par_lines, xyz_line};
use crate::mesh::quality::{Limits, QualityAcc, QualityChunk, QualitySummary};
use crate::mesh::{Block, QuadMesh};
use crate::shell::deferred::DeferredFace;
use glam::DVec3;
use std::io::Write;

/// Write `mesh` as gmsh MSH 4.1. Node and element tags are 1-based in mesh order; the
/// connectors of an assembly are 2-node lines (type 1) on one curve entity, physical group
/// "connectors", tagged after the points.
pub fn write(
    mesh: &QuadMesh,
    opts: &super::ExportOptions,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let weld_nodes = mesh.weld_node_ids();
    let cs = opts.connectors(mesh);
    writeln!(out, "$MeshFormat\n4.1 0 8\n$EndMeshFormat")?;
    physical_names(mesh, &weld_nodes, !cs.is_empty(), out)?;
    let bounds: Vec<(DVec3, DVec3)> = mesh.blocks.iter().map(|b| block_bounds(mesh, b)).collect();
    entities(mesh, &weld_nodes, cs, &bounds, out)?;
    nodes(mesh, &weld_nodes, out)?;
    elements(mesh, &weld_nodes, cs, out)
}

/// Write a deferred grid's mesh as [`write`] writes the mesh `mesh_shell` gives for it, byte
/// for byte, its rows made in bands and never held, measuring their quality against `limits`
/// on the way. The nodes' bounding box comes before them (in `$Entities`): a first pass of the
/// rows finds it, a second writes them.
pub fn write_deferred(
    face: &DeferredFace,
    limits: &Limits,
    out: &mut dyn Write,
) -> std::io::Result<QualitySummary> {
    use rayon::prelude::*;
    let (m, n) = (face.m(), face.n());
    let (w, nodes, quads) = (m + 1, (m + 1) * (n + 1), m * n);
    let tfi = face.tfi();
    let maker = tfi.rows();
    let per_band = face.rows_per_band();
    let bands = (n + 1).div_ceil(per_band);
    let rows_of = |b: usize| b * per_band..((b + 1) * per_band).min(n + 1);
    let none = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let bounds = (0..bands)
        .into_par_iter()
        .map(|b| {
            let (xyz, _) = face.band(&maker, rows_of(b));
            xyz.iter().fold(none, |(lo, hi), &p| (lo.min(p), hi.max(p)))
        })
        .reduce(|| none, |a, b| (a.0.min(b.0), a.1.max(b.1)));
    let plan = QuadMesh {
        blocks: vec![Block {
            face: 0,
            part: 0,
            name: face.name(),
            nodes: 0..nodes,
            quads: 0..quads,
            tris: 0..0,
        }],
        ..Default::default()
    };
    writeln!(out, "$MeshFormat\n4.1 0 8\n$EndMeshFormat")?;
    physical_names(&plan, &[], false, out)?;
    entities(&plan, &[], &[], &[bounds], out)?;
    writeln!(out, "$Nodes\n1 {nodes} 1 {nodes}\n2 1 0 {nodes}")?;
    par_lines(out, nodes, |k, b| ints_line(b, &[k + 1]))?;
    let mut acc = QualityAcc::new(quads, limits);
    let gate = acc.gate();
    let make = |b: usize| {
        let rows = rows_of(b);
        let (xyz, nrm) = face.band(&maker, rows.start..(rows.end + 1).min(n + 1));
        let quality = face.band_quality(&xyz, &nrm, rows.end.min(n) - rows.start, &gate);
        let mut text = Vec::with_capacity(64 * rows.len() * w);
        for &p in &xyz[..rows.len() * w] {
            xyz_line(&mut text, p, b" ");
        }
        (quality, text)
    };
    let take = |(quality, text): (QualityChunk, Vec<u8>)| {
        acc.add_chunk(&quality);
        out.write_all(&text)
    };
    crate::util::par::ordered(bands, make, take)?;
    writeln!(
        out,
        "$EndNodes\n$Elements\n1 {quads} 1 {quads}\n2 1 3 {quads}"
    )?;
    let flipped = face.flipped();
    par_lines(out, quads, |e, b| {
        let a = (e / m) * w + e % m;
        let [c1, c2, c3] = if flipped {
            [a + w, a + w + 1, a + 1]
        } else {
            [a + 1, a + w + 1, a + w]
        };
        ints_line(b, &[e + 1, a + 1, c1 + 1, c2 + 1, c3 + 1]);
    })?;
    writeln!(out, "$EndElements")?;
    Ok(acc.finish())
}

/// A physical group per face (dimension 2) and one for the weld nodes (dimension 0).
fn physical_names(
    mesh: &QuadMesh,
    weld_nodes: &[usize],
    connectors: bool,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    writeln!(out, "$PhysicalNames")?;
    writeln!(
        out,
        "{}",
        mesh.blocks.len() + usize::from(!weld_nodes.is_empty()) + usize::from(connectors)
    )?;
    if connectors {
        writeln!(out, "1 1 \"connectors\"")?;
    }
    for (k, b) in mesh.blocks.iter().enumerate() {
        writeln!(out, "2 {} \"{}\"", k + 1, b.name)?;
    }
    if !weld_nodes.is_empty() {
        writeln!(out, "0 1 \"welds\"")?;
    }
    writeln!(out, "$EndPhysicalNames")
}

/// Entities: a point per weld node, a curve for the connectors, a surface per face (with
/// its bounding box).
fn entities(
    mesh: &QuadMesh,
    weld_nodes: &[usize],
    cs: &[crate::mesh::Connector],
    bounds: &[(DVec3, DVec3)],
    out: &mut dyn Write,
) -> std::io::Result<()> {
    writeln!(out, "$Entities")?;
    let curves = usize::from(!cs.is_empty());
    writeln!(out, "{} {curves} {} 0", weld_nodes.len(), mesh.blocks.len())?;
    for (k, &n) in weld_nodes.iter().enumerate() {
        let p = mesh.nodes[n];
        writeln!(out, "{} {:.17e} {:.17e} {:.17e} 1 1", k + 1, p.x, p.y, p.z)?;
    }
    if !cs.is_empty() {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for c in cs {
            for i in [c.a, c.b] {
                lo = lo.min(mesh.nodes[i]);
                hi = hi.max(mesh.nodes[i]);
            }
        }
        writeln!(
            out,
            "1 {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} 1 1 0",
            lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
        )?;
    }
    for (k, &(mut lo, mut hi)) in bounds.iter().enumerate() {
        if !lo.is_finite() {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        writeln!(
            out,
            "{} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} 1 {} 0",
            k + 1,
            lo.x,
            lo.y,
            lo.z,
            hi.x,
            hi.y,
            hi.z,
            k + 1
        )?;
    }
    writeln!(out, "$EndEntities")
}

/// The bounding box of the nodes of block `b`'s elements (infinite when it has none).
fn block_bounds(mesh: &QuadMesh, b: &crate::mesh::Block) -> (DVec3, DVec3) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for &i in mesh.quads[b.quads.clone()]
        .iter()
        .flatten()
        .chain(mesh.tris[b.tris.clone()].iter().flatten())
    {
        lo = lo.min(mesh.nodes[i]);
        hi = hi.max(mesh.nodes[i]);
    }
    (lo, hi)
}

/// Nodes: each in exactly one entity (weld points first, then the face that first uses it).
fn nodes(mesh: &QuadMesh, weld_nodes: &[usize], out: &mut dyn Write) -> std::io::Result<()> {
    let is_weld: std::collections::HashSet<usize> = weld_nodes.iter().copied().collect();
    let mut owner = vec![usize::MAX; mesh.nodes.len()];
    for (k, b) in mesh.blocks.iter().enumerate() {
        for &i in mesh.quads[b.quads.clone()]
            .iter()
            .flatten()
            .chain(mesh.tris[b.tris.clone()].iter().flatten())
        {
            if owner[i] == usize::MAX && !is_weld.contains(&i) {
                owner[i] = k;
            }
        }
    }
    let n = mesh.nodes.len();
    let loose = (0..n)
        .filter(|i| owner[*i] == usize::MAX && !is_weld.contains(i))
        .count();
    let blocks = weld_nodes.len() + mesh.blocks.len() + usize::from(loose > 0);
    writeln!(out, "$Nodes")?;
    writeln!(out, "{blocks} {n} 1 {n}")?;
    let coords = |out: &mut dyn Write, ids: &[usize]| -> std::io::Result<()> {
        par_lines(out, ids.len(), |k, b| ints_line(b, &[ids[k] + 1]))?;
        par_lines(out, ids.len(), |k, b| xyz_line(b, mesh.nodes[ids[k]], b" "))
    };
    for (k, &i) in weld_nodes.iter().enumerate() {
        writeln!(out, "0 {} 0 1", k + 1)?;
        coords(out, &[i])?;
    }
    for k in 0..mesh.blocks.len() {
        let ids: Vec<usize> = (0..n).filter(|&i| owner[i] == k).collect();
        writeln!(out, "2 {} 0 {}", k + 1, ids.len())?;
        coords(out, &ids)?;
    }
    if loose > 0 {
        let ids: Vec<usize> = (0..n)
            .filter(|&i| owner[i] == usize::MAX && !is_weld.contains(&i))
            .collect();
        writeln!(out, "2 1 0 {}", ids.len())?;
        coords(out, &ids)?;
    }
    writeln!(out, "$EndNodes")
}

/// Elements: a block per face and element type (a face with neither keeps an empty quad
/// block), then a point element per weld node.
fn elements(
    mesh: &QuadMesh,
    weld_nodes: &[usize],
    cs: &[crate::mesh::Connector],
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let (nq, nt) = (mesh.quads.len(), mesh.tris.len());
    let ne = nq + nt + weld_nodes.len() + cs.len();
    let tri_blocks = mesh.blocks.iter().filter(|b| !b.tris.is_empty()).count();
    let quad_blocks = mesh
        .blocks
        .iter()
        .filter(|b| !b.quads.is_empty() || b.tris.is_empty())
        .count();
    writeln!(out, "$Elements")?;
    writeln!(
        out,
        "{} {ne} 1 {ne}",
        weld_nodes.len() + quad_blocks + tri_blocks + usize::from(!cs.is_empty())
    )?;
    for (k, b) in mesh.blocks.iter().enumerate() {
        if !b.tris.is_empty() {
            writeln!(out, "2 {} 2 {}", k + 1, b.tris.len())?;
            par_lines(out, b.tris.len(), |j, buf| {
                let (e, t) = (b.tris.start + j, mesh.tris[b.tris.start + j]);
                ints_line(buf, &[nq + e + 1, t[0] + 1, t[1] + 1, t[2] + 1]);
            })?;
            if b.quads.is_empty() {
                continue;
            }
        }
        writeln!(out, "2 {} 3 {}", k + 1, b.quads.len())?;
        par_lines(out, b.quads.len(), |j, buf| {
            let (e, q) = (b.quads.start + j, mesh.quads[b.quads.start + j]);
            ints_line(buf, &[e + 1, q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1]);
        })?;
    }
    for (k, &i) in weld_nodes.iter().enumerate() {
        writeln!(out, "0 {} 15 1", k + 1)?;
        writeln!(out, "{} {}", nq + nt + k + 1, i + 1)?;
    }
    if !cs.is_empty() {
        writeln!(out, "1 1 1 {}", cs.len())?;
        let first = nq + nt + weld_nodes.len() + 1;
        for (k, c) in cs.iter().enumerate() {
            writeln!(out, "{} {} {}", first + k, c.a + 1, c.b + 1)?;
        }
    }
    writeln!(out, "$EndElements")
}
