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
//! `colour.rs`), and their edges in LINES. Positions are in metres, as glTF requires.

use super::ExportOptions;
use crate::colour::{triangle_value, viridis};
use crate::mesh::QuadMesh;
use crate::quality::tri_quality;
use gltf_json as json;
use json::accessor::{ComponentType, Type};
use json::validation::{Checked::Valid, USize64};
use std::collections::BTreeMap;
use std::io::Write;

mod deferred;
pub use deferred::write_glb_deferred;

#[cfg(target_endian = "big")]
compile_error!("the glTF writer copies buffers as they lie in memory: little-endian targets only");

/// The document and the binary chunk's layout, built twice over the same calls: first to plan
/// (no sink: offsets, counts and bounds only), then to stream the bytes to the sink. Only the
/// index arrays are held; vertex data is made in small chunks as it is written.
struct Builder<'w> {
    root: json::Root,
    /// Bytes of the binary chunk so far.
    len: usize,
    out: Option<&'w mut dyn Write>,
    /// Bounds of the arrays that need them, in the order they are made: found while planning
    /// (without the arrays), reused while writing.
    bounds: Vec<Bounds>,
    /// The next of `bounds` to reuse while writing.
    next_bound: usize,
    /// Planning a document whose arrays are made later (a deferred grid): bounds are
    /// placeholders, set once the arrays are written.
    deferred: bool,
}

/// Low and high corners of an array of VEC3.
type Bounds = ([f32; 3], [f32; 3]);

/// The bounds of nothing.
fn no_bounds() -> Bounds {
    ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3])
}

/// `b` grown to hold `p`.
fn grow((mut l, mut h): Bounds, p: [f32; 3]) -> Bounds {
    for k in 0..3 {
        l[k] = l[k].min(p[k]);
        h[k] = h[k].max(p[k]);
    }
    (l, h)
}

/// Bounds holding both.
fn join(a: Bounds, b: Bounds) -> Bounds {
    (grow(a, b.0).0, grow(a, b.1).1)
}

/// Vertices per chunk when streaming vertex data.
const VERTEX_CHUNK: usize = 16 * 1024;

/// Indices per chunk when streaming index data: whole quads (6) and edges (2).
const INDEX_CHUNK: usize = 6 * 8 * 1024;

impl Builder<'_> {
    /// Items `0..n` made `chunk` at a time by `make` (in parallel) and handed to `take` in
    /// order ([`crate::par::ordered`]: making and writing overlap).
    fn stream<C: Send>(
        &mut self,
        n: usize,
        chunk: usize,
        make: impl Fn(std::ops::Range<usize>) -> C + Sync,
        mut take: impl FnMut(&mut Self, C) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let made = |c: usize| make(c * chunk..((c + 1) * chunk).min(n));
        crate::par::ordered(n.div_ceil(chunk), made, |c| take(self, c))
    }

    /// Bytes to the binary chunk (none while planning).
    fn put(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.len += bytes.len();
        match self.out.as_mut() {
            Some(o) => o.write_all(bytes),
            None => Ok(()),
        }
    }

    /// A buffer view of `bytes` bytes at the next 4-byte boundary; the caller puts them.
    fn view(
        &mut self,
        bytes: usize,
        target: json::buffer::Target,
    ) -> std::io::Result<json::Index<json::buffer::View>> {
        let pad = (4 - self.len % 4) % 4;
        self.put(&[0u8; 3][..pad])?;
        Ok(self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes),
            byte_offset: Some(USize64::from(self.len)),
            byte_stride: None,
            name: None,
            target: Some(Valid(target)),
            extensions: Default::default(),
            extras: Default::default(),
        }))
    }

    /// `n` VEC3 floats, vertex `v` being `at(v)`; with bounds (POSITION needs them).
    fn vec3(
        &mut self,
        n: usize,
        with_bounds: bool,
        at: impl Fn(usize) -> [f32; 3] + Sync,
    ) -> std::io::Result<json::Index<json::Accessor>> {
        let view = self.view(12 * n, json::buffer::Target::ArrayBuffer)?;
        let writing = self.out.is_some();
        // the plan's bounds while writing; else found here in one parallel pass that keeps
        // nothing (and kept for the writing pass when planning)
        let bounds = if !with_bounds {
            None
        } else if self.deferred {
            Some(([0.0; 3], [0.0; 3]))
        } else if let Some(&b) = self.bounds.get(self.next_bound).filter(|_| writing) {
            self.next_bound += 1;
            Some(b)
        } else {
            use rayon::prelude::*;
            let b = (0..n)
                .into_par_iter()
                .with_min_len(VERTEX_CHUNK)
                .fold(no_bounds, |b, v| grow(b, at(v)))
                .reduce(no_bounds, join);
            if !writing {
                self.bounds.push(b);
            }
            Some(b)
        };
        if writing {
            // chunks made in parallel, written in order
            let make = |r: std::ops::Range<usize>| -> Vec<[f32; 3]> { r.map(&at).collect() };
            self.stream(n, VERTEX_CHUNK, make, |b, chunk| {
                b.put(bytemuck::cast_slice(&chunk))
            })?;
        }
        if !writing {
            self.len += 12 * n;
        }
        let (min, max) = match bounds {
            Some((lo, hi)) => (
                Some(json::Value::from(lo.to_vec())),
                Some(json::Value::from(hi.to_vec())),
            ),
            None => (None, None),
        };
        Ok(self.accessor(view, n, (ComponentType::F32, Type::Vec3, false), (min, max)))
    }

    /// `n` colours as normalised unsigned bytes (VEC4, opaque), colour `v` being `at(v)`: a
    /// third of float RGB's bytes, and what the colour scale has anyway.
    fn rgba8(
        &mut self,
        n: usize,
        at: impl Fn(usize) -> [u8; 3] + Sync,
    ) -> std::io::Result<json::Index<json::Accessor>> {
        let view = self.view(4 * n, json::buffer::Target::ArrayBuffer)?;
        if self.out.is_some() {
            let make = |r: std::ops::Range<usize>| -> Vec<[u8; 4]> {
                r.map(|v| {
                    let [x, y, z] = at(v);
                    [x, y, z, 255]
                })
                .collect()
            };
            self.stream(n, 4 * VERTEX_CHUNK, make, |b, chunk| {
                b.put(bytemuck::cast_slice(&chunk))
            })?;
        } else {
            self.len += 4 * n;
        }
        Ok(self.accessor(view, n, (ComponentType::U8, Type::Vec4, true), (None, None)))
    }

    fn indices(&mut self, data: &[u32]) -> std::io::Result<json::Index<json::Accessor>> {
        self.indices_with(data.len(), |r| data[r].to_vec())
    }

    /// `n` indices, those of `r` being `run(r)` ([`INDEX_CHUNK`] at a time): made in parallel
    /// chunks as they are written, so a structured grid's triangles and lines are never held.
    fn indices_with(
        &mut self,
        n: usize,
        run: impl Fn(std::ops::Range<usize>) -> Vec<u32> + Sync,
    ) -> std::io::Result<json::Index<json::Accessor>> {
        let view = self.view(4 * n, json::buffer::Target::ElementArrayBuffer)?;
        if self.out.is_some() {
            self.stream(n, INDEX_CHUNK, run, |b, chunk| {
                b.put(bytemuck::cast_slice(&chunk))
            })?;
        } else {
            self.len += 4 * n;
        }
        Ok(self.accessor(
            view,
            n,
            (ComponentType::U32, Type::Scalar, false),
            (None, None),
        ))
    }

    /// An accessor of `n` elements over all of `view`: (component, type, normalised), bounds.
    fn accessor(
        &mut self,
        view: json::Index<json::buffer::View>,
        n: usize,
        (component, type_, normalized): (ComponentType, Type, bool),
        (min, max): (Option<json::Value>, Option<json::Value>),
    ) -> json::Index<json::Accessor> {
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(n),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: Default::default(),
            extras: Default::default(),
            type_: Valid(type_),
            min,
            max,
            name: None,
            normalized,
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
    value: Vec<f32>,
    /// Triangles, into the triangle vertices.
    tri: Vec<u32>,
    /// Grid edges, into the node-local vertices.
    lines: Vec<u32>,
    /// A structured grid block coloured per node: `used`, `tri` and `lines` are empty and
    /// follow from its shape, so they are made as they are written.
    grid: Option<GridShape>,
}

/// A block whose nodes are its own, `m` × `n` quads row by row over them ([`grid_shape`]).
#[derive(Clone, Copy)]
struct GridShape {
    start: usize,
    m: usize,
    n: usize,
    /// Quads go (i,j), (i,j+1), (i+1,j+1), (i+1,j) (the face's normal against the grid's).
    flipped: bool,
}

impl GridShape {
    /// Node-local corners of quad `k`, in the mesh's order.
    fn corners(&self, k: usize) -> [u32; 4] {
        self.corners_at(k % self.m, k / self.m)
    }

    fn edge_count(&self) -> usize {
        self.m * (self.n + 1) + self.n * (self.m + 1)
    }

    /// Triangle indices `r` (two triangles, six indices, a quad; `r` in whole quads but at
    /// the end), quad after quad along the rows.
    fn tri_run(&self, r: std::ops::Range<usize>) -> Vec<u32> {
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
    fn corners_at(&self, i: usize, j: usize) -> [u32; 4] {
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
    fn line_run(&self, r: std::ops::Range<usize>) -> Vec<u32> {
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
fn grid_shape(mesh: &QuadMesh, block: &crate::mesh::Block) -> Option<GridShape> {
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
fn grid_values(shape: GridShape, distortion: &[f32], quads_start: usize) -> Vec<f32> {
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
    fn vertex_len(&self) -> usize {
        self.corners.as_ref().map_or(self.used_len(), |c| c.len())
    }

    fn used_len(&self) -> usize {
        self.grid.map_or(self.used.len(), |g| (g.m + 1) * (g.n + 1))
    }

    /// Mesh node of node-local vertex `v`.
    fn used_at(&self, v: usize) -> usize {
        self.grid.map_or_else(|| self.used[v], |g| g.start + v)
    }

    /// Mesh node of triangle vertex `v`.
    fn node_of(&self, v: usize) -> usize {
        match &self.corners {
            Some(cs) => self.used[cs[v] as usize],
            None => self.used_at(v),
        }
    }

    fn tri_len(&self) -> usize {
        self.grid.map_or(self.tri.len(), |g| 6 * g.m * g.n)
    }

    /// Triangle indices `r` (see [`GridShape::tri_run`]).
    fn tri_run(&self, r: std::ops::Range<usize>) -> Vec<u32> {
        match self.grid {
            Some(g) => g.tri_run(r),
            None => self.tri[r].to_vec(),
        }
    }

    fn lines_len(&self) -> usize {
        self.grid.map_or(self.lines.len(), |g| 2 * g.edge_count())
    }

    /// Line indices `r` (see [`GridShape::line_run`]).
    fn line_run(&self, r: std::ops::Range<usize>) -> Vec<u32> {
        match self.grid {
            Some(g) => g.line_run(r),
            None => self.lines[r].to_vec(),
        }
    }
}

/// The arrays of `block`; `local` maps mesh nodes to local vertices (all `u32::MAX` between
/// blocks: it is reset before returning).
fn block_arrays(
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
fn listed_arrays(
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
