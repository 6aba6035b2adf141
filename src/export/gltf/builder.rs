//! The glTF document and its binary chunk's layout, built by the same calls twice: once to
//! plan (offsets, counts, bounds) and once to stream the bytes.

use gltf_json as json;
use json::accessor::{ComponentType, Type};
use json::validation::{Checked::Valid, USize64};
use std::collections::BTreeMap;
use std::io::Write;

/// The document and the binary chunk's layout, built twice over the same calls: first to plan
/// (no sink: offsets, counts and bounds only), then to stream the bytes to the sink. Only the
/// index arrays are held; vertex data is made in small chunks as it is written.
pub(super) struct Builder<'w> {
    pub(super) root: json::Root,
    /// Bytes of the binary chunk so far.
    pub(super) len: usize,
    pub(super) out: Option<&'w mut dyn Write>,
    /// Bounds of the arrays that need them, in the order they are made: found while planning
    /// (without the arrays), reused while writing.
    pub(super) bounds: Vec<Bounds>,
    /// The next of `bounds` to reuse while writing.
    pub(super) next_bound: usize,
    /// Planning a document whose arrays are made later (a deferred grid): bounds are
    /// placeholders, set once the arrays are written.
    pub(super) deferred: bool,
}

/// Low and high corners of an array of VEC3.
pub(super) type Bounds = ([f32; 3], [f32; 3]);

/// The bounds of nothing.
pub(super) fn no_bounds() -> Bounds {
    ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3])
}

/// `b` grown to hold `p`.
pub(super) fn grow((mut l, mut h): Bounds, p: [f32; 3]) -> Bounds {
    for k in 0..3 {
        l[k] = l[k].min(p[k]);
        h[k] = h[k].max(p[k]);
    }
    (l, h)
}

/// Bounds holding both.
pub(super) fn join(a: Bounds, b: Bounds) -> Bounds {
    (grow(a, b.0).0, grow(a, b.1).1)
}

/// Vertices per chunk when streaming vertex data.
pub(super) const VERTEX_CHUNK: usize = 16 * 1024;

/// Indices per chunk when streaming index data: whole quads (6) and edges (2).
pub(super) const INDEX_CHUNK: usize = 6 * 8 * 1024;

impl Builder<'_> {
    /// Items `0..n` made `chunk` at a time by `make` (in parallel) and handed to `take` in
    /// order ([`crate::util::par::ordered`]: making and writing overlap).
    pub(super) fn stream<C: Send>(
        &mut self,
        n: usize,
        chunk: usize,
        make: impl Fn(std::ops::Range<usize>) -> C + Sync,
        mut take: impl FnMut(&mut Self, C) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let made = |c: usize| make(c * chunk..((c + 1) * chunk).min(n));
        crate::util::par::ordered(n.div_ceil(chunk), made, |c| take(self, c))
    }

    /// Bytes to the binary chunk (none while planning).
    pub(super) fn put(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.len += bytes.len();
        match self.out.as_mut() {
            Some(o) => o.write_all(bytes),
            None => Ok(()),
        }
    }

    /// A buffer view of `bytes` bytes at the next 4-byte boundary; the caller puts them.
    pub(super) fn view(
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
    pub(super) fn vec3(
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
    pub(super) fn rgba8(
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

    pub(super) fn indices(&mut self, data: &[u32]) -> std::io::Result<json::Index<json::Accessor>> {
        self.indices_with(data.len(), |r| data[r].to_vec())
    }

    /// `n` indices, those of `r` being `run(r)` ([`INDEX_CHUNK`] at a time): made in parallel
    /// chunks as they are written, so a structured grid's triangles and lines are never held.
    pub(super) fn indices_with(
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
    pub(super) fn accessor(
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

    pub(super) fn material(&mut self, name: &str, rgba: [f32; 4]) -> json::Index<json::Material> {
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

pub(super) fn primitive(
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
