//! glTF 2.0 (binary `.glb`, or `.gltf` with the buffer embedded as a data URI), via gltf-json.
//!
//! Per face one mesh and one named node: a TRIANGLES primitive (two per quad, POSITION, NORMAL,
//! COLOR_0 as normalised bytes, by distortion D on the SVG's scale: by default each node takes
//! the worst D of its quads; with [`ColourBy::Element`](super::ColourBy) each element has its
//! own vertices and one flat colour), two LINES primitives with the quad edges (the structured grid) lifted off
//! either side of the surface, and the weld nodes as POINTS (and an octahedron at each in a
//! node named `welds`, as viewers draw points a pixel wide; an assembly's connectors are LINES
//! in a node `connectors`). A face filled with triangles (the triangle fallback) has its
//! triangles in the TRIANGLES primitive, coloured on their own scale (smallest angle, see
//! `mesh/colour.rs`), and their edges in LINES. Positions are in metres, as glTF requires.

use super::ExportOptions;
use crate::mesh::colour::viridis;
use crate::mesh::QuadMesh;
use gltf_json as json;
use json::validation::USize64;
use std::io::Write;

mod arrays;
mod builder;
mod deferred;

use arrays::*;
use builder::*;
pub use deferred::write_glb_deferred;

#[cfg(target_endian = "big")]
compile_error!("the glTF writer copies buffers as they lie in memory: little-endian targets only");

/// The materials of every face.
struct Materials {
    shell: json::Index<json::Material>,
    grid: json::Index<json::Material>,
    welds: json::Index<json::Material>,
}

/// The primitives of one face: triangles coloured by quality, the grid as lines lifted off
/// both sides of the surface by `lift` (model units) along the normal, so that they neither
/// depth-fight with the triangles nor hide from the back, and the weld nodes as points. Each
/// array is dropped once it is in the buffer, to keep the peak low.
fn block_primitives(
    b: &mut Builder,
    mesh: &QuadMesh,
    block: &crate::mesh::Block,
    arrays: &BlockArrays,
    mats: &Materials,
    lift: f64,
    to_m: &(dyn Fn(glam::DVec3) -> [f32; 3] + Sync),
) -> std::io::Result<Vec<json::mesh::Primitive>> {
    let mut prims = Vec::new();
    if arrays.tri_len() > 0 {
        let node_of = |v: usize| arrays.node_of(v);
        let nv = arrays.vertex_len();
        let p = b.vec3(nv, true, |v| to_m(mesh.nodes[node_of(v)]))?;
        let n = b.vec3(nv, false, |v| mesh.normals[node_of(v)].as_vec3().to_array())?;
        let c = b.rgba8(nv, |v| viridis(arrays.value[v] as f64))?;
        let t = b.indices_with(arrays.tri_len(), |r| arrays.tri_run(r))?;
        prims.push(primitive(
            vec![
                (json::mesh::Semantic::Positions, p),
                (json::mesh::Semantic::Normals, n),
                (json::mesh::Semantic::Colors(0), c),
            ],
            Some(t),
            mats.shell,
            json::mesh::Mode::Triangles,
        ));
        let li = b.indices_with(arrays.lines_len(), |r| arrays.line_run(r))?;
        for side in [1.0, -1.0] {
            let lp = b.vec3(arrays.used_len(), true, |v| {
                let i = arrays.used_at(v);
                to_m(mesh.nodes[i] + mesh.normals[i] * (side * lift))
            })?;
            prims.push(primitive(
                vec![(json::mesh::Semantic::Positions, lp)],
                Some(li),
                mats.grid,
                json::mesh::Mode::Lines,
            ));
        }
    }
    let welds: Vec<[f32; 3]> = mesh
        .welds
        .iter()
        .filter(|w| block.nodes.contains(&w.node))
        .map(|w| to_m(mesh.nodes[w.node]))
        .collect();
    if !welds.is_empty() {
        let wp = b.vec3(welds.len(), true, |k| welds[k])?;
        prims.push(primitive(
            vec![(json::mesh::Semantic::Positions, wp)],
            None,
            mats.welds,
            json::mesh::Mode::Points,
        ));
    }
    Ok(prims)
}

/// The mean element edge (sampled from at most 4096 quads, or triangles), model units.
fn mean_edge(mesh: &QuadMesh) -> f64 {
    let edges = mesh
        .quads
        .iter()
        .map(|q| (q[0], q[1]))
        .chain(mesh.tris.iter().map(|t| (t[0], t[1])));
    let step = ((mesh.quads.len() + mesh.tris.len()) / 4096).max(1);
    let (sum, n) = edges
        .step_by(step)
        .map(|(a, b)| mesh.nodes[a].distance(mesh.nodes[b]))
        .fold((0.0, 0usize), |(s, n), l| (s + l, n + 1));
    sum / n.max(1) as f64
}

/// A structured grid's mean element edge: the mean of the edges along its node rows at the
/// quad rows [`sample_rows`] names (a grid made as it is written evaluates only those), model
/// units; `row(j)` is node row j.
fn grid_mean_edge<'r>(n: usize, row: impl Fn(usize) -> &'r [glam::DVec3]) -> f64 {
    let (sum, count) = sample_rows(n)
        .into_iter()
        .flat_map(|j| row(j).windows(2).map(|e| e[0].distance(e[1])))
        .fold((0.0, 0usize), |(s, c), l| (s + l, c + 1));
    sum / count.max(1) as f64
}

/// At most nine node rows of a grid of `n` quad rows, evenly spread from the first to the
/// last quad row.
fn sample_rows(n: usize) -> Vec<usize> {
    let mut rows: Vec<usize> = (0..=8).map(|k| k * n.saturating_sub(1) / 8).collect();
    rows.dedup();
    rows
}

/// A small octahedron at every weld node (a fifth of the mean element edge across), in a node
/// named `welds`: viewers draw a POINTS primitive one pixel wide, so the points alone vanish.
fn weld_markers(
    b: &mut Builder,
    mesh: &QuadMesh,
    material: json::Index<json::Material>,
    to_m: &(dyn Fn(glam::DVec3) -> [f32; 3] + Sync),
) -> std::io::Result<Option<json::Index<json::Node>>> {
    if mesh.welds.is_empty() || (mesh.quads.is_empty() && mesh.tris.is_empty()) {
        return Ok(None);
    }
    let r = 0.1 * mean_edge(mesh);
    let dirs = [
        glam::DVec3::X,
        -glam::DVec3::X,
        glam::DVec3::Y,
        -glam::DVec3::Y,
        glam::DVec3::Z,
        -glam::DVec3::Z,
    ];
    // the eight faces, counter-clockwise seen from outside
    const FACES: [[u32; 3]; 8] = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let (mut pos, mut nrm, mut idx) = (vec![], vec![], vec![]);
    for (k, w) in mesh.welds.iter().enumerate() {
        let c = mesh.nodes[w.node];
        for d in dirs {
            pos.push(to_m(c + d * r));
            nrm.push(d.as_vec3().to_array());
        }
        idx.extend(FACES.iter().flatten().map(|&i| i + 6 * k as u32));
    }
    let p = b.vec3(pos.len(), true, |k| pos[k])?;
    let n = b.vec3(nrm.len(), false, |k| nrm[k])?;
    let t = b.indices(&idx)?;
    let m = b.root.push(json::Mesh {
        extensions: Default::default(),
        extras: Default::default(),
        name: Some("welds".into()),
        primitives: vec![primitive(
            vec![
                (json::mesh::Semantic::Positions, p),
                (json::mesh::Semantic::Normals, n),
            ],
            Some(t),
            material,
            json::mesh::Mode::Triangles,
        )],
        weights: None,
    });
    Ok(Some(b.root.push(json::Node {
        mesh: Some(m),
        name: Some("welds".into()),
        ..Default::default()
    })))
}

/// How far the grid lines stand off the surface, as a fraction of the mean element edge: far
/// enough for a 24-bit depth buffer at any sensible view, too little to see.
const LINE_LIFT: f64 = 0.01;

/// Every block's arrays, made once for both passes of [`build`].
fn all_block_arrays(mesh: &QuadMesh, opts: &ExportOptions) -> Vec<BlockArrays> {
    let distortion = mesh.quad_distortions();
    let by_element = opts.colour_by == super::ColourBy::Element;
    let mut local = vec![u32::MAX; mesh.nodes.len()];
    mesh.blocks
        .iter()
        .map(|block| block_arrays(mesh, block, &distortion, by_element, &mut local))
        .collect()
}

/// The glTF document, the binary chunk's length and the arrays' bounds, the bytes streamed to
/// `out` (planning only, when `out` is None: the same document, nothing written; `bounds` from
/// the plan are reused).
fn build(
    mesh: &QuadMesh,
    opts: &ExportOptions,
    arrays: &[BlockArrays],
    out: Option<&mut dyn Write>,
    bounds: Vec<Bounds>,
    deferred: bool,
) -> std::io::Result<(json::Root, usize, Vec<Bounds>)> {
    let s = opts.metres_per_unit;
    let to_m = |p: glam::DVec3| [(p.x * s) as f32, (p.y * s) as f32, (p.z * s) as f32];
    let mut b = Builder {
        root: json::Root::default(),
        len: 0,
        out,
        bounds,
        next_bound: 0,
        deferred,
    };
    b.root.asset.generator = Some(format!("weldmap {}", env!("CARGO_PKG_VERSION")));
    let mats = Materials {
        shell: b.material("shell", [1.0, 1.0, 1.0, 1.0]),
        grid: b.material("grid", [0.08, 0.08, 0.08, 1.0]),
        welds: b.material("welds", [1.0, 0.16, 0.43, 1.0]),
    };
    let mut nodes = Vec::new();
    let lift = match arrays {
        // planning a deferred grid: no vertex is made, the writer finds its own lift
        _ if deferred => 0.0,
        [one] if mesh.blocks.len() == 1 => one.grid.map_or_else(
            || mean_edge(mesh),
            |g| {
                let w = g.m + 1;
                let row = |j: usize| &mesh.nodes[g.start + j * w..g.start + (j + 1) * w];
                grid_mean_edge(g.n, row)
            },
        ),
        _ => mean_edge(mesh),
    } * LINE_LIFT;
    for (block, arrays) in mesh.blocks.iter().zip(arrays) {
        let prims = block_primitives(&mut b, mesh, block, arrays, &mats, lift, &to_m)?;
        if prims.is_empty() {
            continue;
        }
        let m = b.root.push(json::Mesh {
            extensions: Default::default(),
            extras: Default::default(),
            name: Some(block.name.clone()),
            primitives: prims,
            weights: None,
        });
        nodes.push(b.root.push(json::Node {
            mesh: Some(m),
            name: Some(block.name.clone()),
            ..Default::default()
        }));
    }
    if let Some(n) = weld_markers(&mut b, mesh, mats.welds, &to_m)? {
        nodes.push(n);
    }
    let cs = opts.connectors(mesh);
    if !cs.is_empty() {
        // the connectors as line segments of their own, in a node named `connectors`
        let pos: Vec<[f32; 3]> = cs
            .iter()
            .flat_map(|c| [to_m(mesh.nodes[c.a]), to_m(mesh.nodes[c.b])])
            .collect();
        let p = b.vec3(pos.len(), true, |k| pos[k])?;
        let m = b.root.push(json::Mesh {
            extensions: Default::default(),
            extras: Default::default(),
            name: Some("connectors".into()),
            primitives: vec![primitive(
                vec![(json::mesh::Semantic::Positions, p)],
                None,
                mats.welds,
                json::mesh::Mode::Lines,
            )],
            weights: None,
        });
        nodes.push(b.root.push(json::Node {
            mesh: Some(m),
            name: Some("connectors".into()),
            ..Default::default()
        }));
    }
    let scene = b.root.push(json::Scene {
        extensions: Default::default(),
        extras: Default::default(),
        name: Some("weldmap".into()),
        nodes,
    });
    b.root.scene = Some(scene);
    let pad = (4 - b.len % 4) % 4;
    b.put(&[0u8; 3][..pad])?;
    b.root.push(json::Buffer {
        byte_length: USize64::from(b.len),
        name: None,
        uri: None,
        extensions: Default::default(),
        extras: Default::default(),
    });
    Ok((b.root, b.len, b.bounds))
}

/// Binary glTF, streamed: the document is planned first (offsets and bounds follow from the
/// counts), written, then the binary chunk is written as it is made. Only the index arrays
/// are held, never the whole buffer.
pub fn write_glb(
    mesh: &QuadMesh,
    opts: &ExportOptions,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let arrays = all_block_arrays(mesh, opts);
    let (root, bin_len, bounds) = build(mesh, opts, &arrays, None, vec![], false)?;
    let mut json = json::serialize::to_vec(&root).map_err(std::io::Error::other)?;
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin_len;
    let total = u32::try_from(total).map_err(|_| {
        std::io::Error::other(format!(
            "the GLB would be {total} bytes, beyond glTF's 4 GiB: write .msh, .vtu or a deck"
        ))
    })?;
    out.write_all(b"glTF")?;
    out.write_all(&2u32.to_le_bytes())?;
    out.write_all(&total.to_le_bytes())?;
    out.write_all(&(json.len() as u32).to_le_bytes())?;
    out.write_all(b"JSON")?;
    out.write_all(&json)?;
    out.write_all(&(bin_len as u32).to_le_bytes())?;
    out.write_all(b"BIN\0")?;
    let (_, written, _) = build(mesh, opts, &arrays, Some(out), bounds, false)?;
    debug_assert_eq!(written, bin_len);
    if written != bin_len {
        return Err(std::io::Error::other(
            "GLB binary chunk differs from its plan (internal error)",
        ));
    }
    Ok(())
}

/// JSON glTF with the buffer embedded as a base64 data URI.
pub fn write_gltf(
    mesh: &QuadMesh,
    opts: &ExportOptions,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    use base64::Engine;
    let arrays = all_block_arrays(mesh, opts);
    let mut bin = Vec::new();
    let (mut root, ..) = build(mesh, opts, &arrays, Some(&mut bin), vec![], false)?;
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    if let Some(buf) = root.buffers.first_mut() {
        buf.uri = Some(uri);
    }
    json::serialize::to_writer_pretty(&mut *out, &root).map_err(std::io::Error::other)?;
    out.write_all(b"\n")
}
