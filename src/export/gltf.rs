//! glTF 2.0 (binary `.glb`, or `.gltf` with the buffer embedded as a data URI), via gltf-json.
//!
//! Per face one mesh and one named node: a TRIANGLES primitive (two per quad, POSITION, NORMAL,
//! COLOR_0 by distortion D on the SVG's scale: by default each node takes the worst D of its
//! quads; with [`ColourBy::Element`](super::ColourBy) each element has its own vertices and one
//! flat colour), two LINES primitives with the quad edges (the structured grid) lifted off
//! either side of the surface, and the weld nodes as POINTS (and an octahedron at each in a
//! node named `welds`, as viewers draw points a pixel wide; an assembly's connectors are LINES
//! in a node `connectors`). A face filled with triangles (the triangle fallback) has its
//! triangles in the TRIANGLES primitive, coloured on their own scale (smallest angle, see
//! `colour.rs`), and their edges in LINES. Positions are in metres, as glTF requires.

use super::ExportOptions;
use crate::colour::{triangle_value, viridis};
use crate::mesh::QuadMesh;
use crate::quality::tri_quality;
use gltf_json as json;
use json::validation::{Checked::Valid, USize64};
use std::collections::BTreeMap;
use std::io::Write;

#[cfg(target_endian = "big")]
compile_error!("the glTF writer copies buffers as they lie in memory: little-endian targets only");

struct Builder {
    root: json::Root,
    bin: Vec<u8>,
}

impl Builder {
    /// Append raw bytes as a buffer view (4-byte aligned).
    fn view(
        &mut self,
        bytes: &[u8],
        target: json::buffer::Target,
    ) -> json::Index<json::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: Some(Valid(target)),
            extensions: Default::default(),
            extras: Default::default(),
        })
    }

    fn vec3(&mut self, data: &[[f32; 3]], with_bounds: bool) -> json::Index<json::Accessor> {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        let view = self.view(&bytes, json::buffer::Target::ArrayBuffer);
        let (min, max) = if with_bounds {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in data {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            (
                Some(json::Value::from(lo.to_vec())),
                Some(json::Value::from(hi.to_vec())),
            )
        } else {
            (None, None)
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(data.len()),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::F32,
            )),
            extensions: Default::default(),
            extras: Default::default(),
            type_: Valid(json::accessor::Type::Vec3),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    fn indices(&mut self, data: &[u32]) -> json::Index<json::Accessor> {
        let view = self.view(
            bytemuck::cast_slice(data),
            json::buffer::Target::ElementArrayBuffer,
        );
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(data.len()),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::U32,
            )),
            extensions: Default::default(),
            extras: Default::default(),
            type_: Valid(json::accessor::Type::Scalar),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    fn material(&mut self, name: &str, rgba: [f32; 4]) -> json::Index<json::Material> {
        self.root.push(json::Material {
            name: Some(name.into()),
            double_sided: true,
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(rgba),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.9),
                ..Default::default()
            },
            ..Default::default()
        })
    }
}

fn primitive(
    attrs: Vec<(json::mesh::Semantic, json::Index<json::Accessor>)>,
    indices: Option<json::Index<json::Accessor>>,
    material: json::Index<json::Material>,
    mode: json::mesh::Mode,
) -> json::mesh::Primitive {
    let attributes: BTreeMap<_, _> = attrs.into_iter().map(|(s, a)| (Valid(s), a)).collect();
    json::mesh::Primitive {
        attributes,
        extensions: Default::default(),
        extras: Default::default(),
        indices,
        material: Some(material),
        mode: Valid(mode),
        targets: None,
    }
}

/// One face's arrays: a vertex per node it uses (the lines'; the triangles' too when colours
/// are per node), per-element corner vertices when colours are per element, the triangles (two
/// per quad) and the grid's edges.
struct BlockArrays {
    /// Mesh node of each node-local vertex.
    used: Vec<usize>,
    /// Per element colours: the node-local vertex of each triangle vertex (corners repeat).
    corners: Option<Vec<u32>>,
    /// Colour value of each triangle vertex: per node the worst (lowest) of the elements round
    /// it, per element the element's own (D for a quad, [`triangle_value`] for a triangle).
    value: Vec<f64>,
    /// Triangles, into the triangle vertices.
    tri: Vec<u32>,
    /// Grid edges, into the node-local vertices.
    lines: Vec<u32>,
}

/// The arrays of `block`; `local` maps mesh nodes to local vertices (all `u32::MAX` between
/// blocks: it is reset before returning).
fn block_arrays(
    mesh: &QuadMesh,
    block: &crate::mesh::Block,
    quality: &[crate::quality::QuadQuality],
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
    let mut value = vec![f64::INFINITY; if by_element { 0 } else { used.len() }];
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
        let d = quality[block.quads.start + k].distortion;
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
    }
}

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
    arrays: BlockArrays,
    mats: &Materials,
    lift: f64,
    to_m: &dyn Fn(glam::DVec3) -> [f32; 3],
) -> Vec<json::mesh::Primitive> {
    let mut prims = Vec::new();
    if !arrays.tri.is_empty() {
        let node_of = |v: usize| match &arrays.corners {
            Some(cs) => arrays.used[cs[v] as usize],
            None => arrays.used[v],
        };
        let nv = arrays.value.len();
        let pos: Vec<[f32; 3]> = (0..nv).map(|v| to_m(mesh.nodes[node_of(v)])).collect();
        let p = b.vec3(&pos, true);
        drop(pos);
        let nrm: Vec<[f32; 3]> = (0..nv)
            .map(|v| mesh.normals[node_of(v)].as_vec3().to_array())
            .collect();
        let n = b.vec3(&nrm, false);
        drop(nrm);
        let col: Vec<[f32; 3]> = arrays
            .value
            .iter()
            .map(|&d| viridis(d).map(|x| x as f32 / 255.0))
            .collect();
        let c = b.vec3(&col, false);
        drop(col);
        let t = b.indices(&arrays.tri);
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
        let li = b.indices(&arrays.lines);
        for side in [1.0, -1.0] {
            let lifted: Vec<[f32; 3]> = arrays
                .used
                .iter()
                .map(|&i| to_m(mesh.nodes[i] + mesh.normals[i] * (side * lift)))
                .collect();
            let lp = b.vec3(&lifted, true);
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
        let wp = b.vec3(&welds, true);
        prims.push(primitive(
            vec![(json::mesh::Semantic::Positions, wp)],
            None,
            mats.welds,
            json::mesh::Mode::Points,
        ));
    }
    prims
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

/// A small octahedron at every weld node (a fifth of the mean element edge across), in a node
/// named `welds`: viewers draw a POINTS primitive one pixel wide, so the points alone vanish.
fn weld_markers(
    b: &mut Builder,
    mesh: &QuadMesh,
    material: json::Index<json::Material>,
    to_m: &dyn Fn(glam::DVec3) -> [f32; 3],
) -> Option<json::Index<json::Node>> {
    if mesh.welds.is_empty() || (mesh.quads.is_empty() && mesh.tris.is_empty()) {
        return None;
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
    let (p, n, t) = (b.vec3(&pos, true), b.vec3(&nrm, false), b.indices(&idx));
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
    Some(b.root.push(json::Node {
        mesh: Some(m),
        name: Some("welds".into()),
        ..Default::default()
    }))
}

/// How far the grid lines stand off the surface, as a fraction of the mean element edge: far
/// enough for a 24-bit depth buffer at any sensible view, too little to see.
const LINE_LIFT: f64 = 0.01;

/// The glTF document and its binary buffer.
fn build(mesh: &QuadMesh, opts: &ExportOptions) -> (json::Root, Vec<u8>) {
    let s = opts.metres_per_unit;
    let to_m = |p: glam::DVec3| [(p.x * s) as f32, (p.y * s) as f32, (p.z * s) as f32];
    let quality = mesh.quality();
    // the whole buffer, reserved once: growing it by doubling would hold two copies at a time
    let estimate = 36 * mesh.nodes.len() + 40 * mesh.quads.len() + 12 * mesh.welds.len() + 1024;
    let mut b = Builder {
        root: json::Root::default(),
        bin: Vec::with_capacity(estimate),
    };
    b.root.asset.generator = Some(format!("weldmap {}", env!("CARGO_PKG_VERSION")));
    let mats = Materials {
        shell: b.material("shell", [1.0, 1.0, 1.0, 1.0]),
        grid: b.material("grid", [0.08, 0.08, 0.08, 1.0]),
        welds: b.material("welds", [1.0, 0.16, 0.43, 1.0]),
    };
    let mut nodes = Vec::new();
    let mut local = vec![u32::MAX; mesh.nodes.len()];
    let by_element = opts.colour_by == super::ColourBy::Element;
    let lift = LINE_LIFT * mean_edge(mesh);
    for block in &mesh.blocks {
        let arrays = block_arrays(mesh, block, &quality, by_element, &mut local);
        let prims = block_primitives(&mut b, mesh, block, arrays, &mats, lift, &to_m);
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
    if let Some(n) = weld_markers(&mut b, mesh, mats.welds, &to_m) {
        nodes.push(n);
    }
    let cs = opts.connectors(mesh);
    if !cs.is_empty() {
        // the connectors as line segments of their own, in a node named `connectors`
        let pos: Vec<[f32; 3]> = cs
            .iter()
            .flat_map(|c| [to_m(mesh.nodes[c.a]), to_m(mesh.nodes[c.b])])
            .collect();
        let p = b.vec3(&pos, true);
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
    while !b.bin.len().is_multiple_of(4) {
        b.bin.push(0);
    }
    b.root.push(json::Buffer {
        byte_length: USize64::from(b.bin.len()),
        name: None,
        uri: None,
        extensions: Default::default(),
        extras: Default::default(),
    });
    (b.root, b.bin)
}

/// Binary glTF.
pub fn write_glb(
    mesh: &QuadMesh,
    opts: &ExportOptions,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let (root, bin) = build(mesh, opts);
    let json = json::serialize::to_vec(&root).map_err(std::io::Error::other)?;
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            // filled in by to_writer
            length: 0,
        },
        json: std::borrow::Cow::Owned(json),
        bin: Some(std::borrow::Cow::Owned(bin)),
    };
    glb.to_writer(out).map_err(std::io::Error::other)
}

/// JSON glTF with the buffer embedded as a base64 data URI.
pub fn write_gltf(
    mesh: &QuadMesh,
    opts: &ExportOptions,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    use base64::Engine;
    let (mut root, bin) = build(mesh, opts);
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
