//! A deferred grid ([`DeferredFace`]) written to binary glTF as its rows are made: bands of
//! rows are made in parallel, measured (the quality summary) and written in order into their
//! places in the arrays, so the mesh is never held (docs/ARCHITECTURE.md, "Streaming"). The
//! document and the binary chunk are those [`super::write_glb`] writes for the same mesh, but
//! for spaces after the JSON (its bounds are known only at the end, and written over it).

use super::arrays::{BlockArrays, GridShape};
use super::builder::{grow, join, no_bounds, Bounds, INDEX_CHUNK};
use super::{build, grid_mean_edge, sample_rows, viridis, LINE_LIFT};
use crate::export::ExportOptions;
use crate::mesh::quality::{Gate, Limits, QualityAcc, QualityChunk, QualitySummary};
use crate::mesh::{Block, QuadMesh};
use crate::shell::deferred::DeferredFace;
use glam::DVec3;
use gltf_json as json;
use std::io::{Seek, SeekFrom, Write};

/// Room left after the planned JSON for its bounds' digits: 32 bytes for each of the 18
/// numbers of three bounded arrays (an f32 is written as the f64 it widens to: at most 24).
const BOUNDS_ROOM: usize = 18 * 32;

/// The accessors whose bytes the bands write, and the views' offsets in the binary chunk.
struct Places {
    /// POSITION, NORMAL, COLOR_0, the two lifted line sets' POSITION.
    accessors: [usize; 5],
    offsets: [u64; 5],
    /// The triangle and line index arrays' offsets.
    indices: [u64; 2],
}

/// One band's bytes, made on any thread: node rows `rows` (with the row above as halo).
struct Band {
    rows: std::ops::Range<usize>,
    quality: QualityChunk,
    /// Positions, normals, lifted positions (either side), metres.
    vec3: [Vec<[f32; 3]>; 4],
    /// Colours (RGBA).
    col: Vec<[u8; 4]>,
    /// The colour values of the band's first node row from its own quads only; the row
    /// below's quads (the band before's last quad row) are taken in when written.
    first_row: Vec<f32>,
    /// D of the band's last quad row, for the next band's first node row.
    last_quads: Vec<f32>,
    bounds: [Bounds; 3],
}

/// Write `face`'s mesh as binary glTF to `out` (a file: the bands are written where they
/// belong), measuring its quality against `limits` as the rows are made.
pub fn write_glb_deferred(
    face: &DeferredFace,
    limits: &Limits,
    opts: &ExportOptions,
    out: &mut (impl Write + Seek),
) -> std::io::Result<QualitySummary> {
    let (m, n) = (face.m(), face.n());
    let (mut root, bin_len, grid) = plan(face, opts)?;
    let places = places(&root)?;
    let planned = json::serialize::to_vec(&root).map_err(std::io::Error::other)?;
    let json_len = (planned.len() + BOUNDS_ROOM).next_multiple_of(4);
    let total = u32::try_from(12 + 8 + json_len + 8 + bin_len).map_err(|_| {
        std::io::Error::other("the GLB would be beyond glTF's 4 GiB: write .msh, .vtu or a deck")
    })?;
    for word in [&b"glTF"[..], &2u32.to_le_bytes(), &total.to_le_bytes()] {
        out.write_all(word)?;
    }
    out.write_all(&(json_len as u32).to_le_bytes())?;
    out.write_all(b"JSON")?;
    write_padded(out, &planned, json_len)?;
    out.write_all(&(bin_len as u32).to_le_bytes())?;
    out.write_all(b"BIN\0")?;
    let bin0 = (12 + 8 + json_len + 8) as u64;

    let tfi = face.tfi();
    let maker = tfi.rows();
    let lift = {
        // only the sampled rows are made (rows not sampled are never asked for)
        let sampled = sample_rows(n);
        let rows: Vec<Vec<DVec3>> = sampled
            .iter()
            .map(|&j| face.band(&maker, j..j + 1).0)
            .collect();
        let row = |j: usize| &rows[sampled.iter().position(|&s| s == j).unwrap_or(0)][..];
        LINE_LIFT * grid_mean_edge(n, row)
    };
    let per_band = face.rows_per_band();
    let mut acc = QualityAcc::new(m * n, limits);
    let gate = acc.gate();
    let make = |b: usize| {
        let rows = b * per_band..((b + 1) * per_band).min(n + 1);
        make_band(face, &maker, rows, &gate, lift, opts.metres_per_unit)
    };
    let mut bounds = [no_bounds(); 3];
    let mut below: Vec<f32> = vec![];
    let take = |mut band: Band| -> std::io::Result<()> {
        acc.add_chunk(&band.quality);
        for (k, b) in band.bounds.iter().enumerate() {
            bounds[k] = join(bounds[k], *b);
        }
        // the first node row's colours, with the quads of the band before
        if !below.is_empty() {
            for (i, v) in band.first_row.iter_mut().enumerate() {
                let (a, b) = (i.saturating_sub(1), i.min(m - 1));
                *v = v.min(below[a]).min(below[b]);
            }
        }
        for (c, v) in band.col.iter_mut().zip(&band.first_row) {
            let [r, g, b] = viridis(*v as f64);
            *c = [r, g, b, 255];
        }
        below = std::mem::take(&mut band.last_quads);
        let first = (band.rows.start * (m + 1)) as u64;
        let [pos, nor, up, down] = &band.vec3;
        let arrays: [(&[u8], u64); 5] = [
            (bytemuck::cast_slice(pos), 12),
            (bytemuck::cast_slice(nor), 12),
            (bytemuck::cast_slice(&band.col), 4),
            (bytemuck::cast_slice(up), 12),
            (bytemuck::cast_slice(down), 12),
        ];
        for (k, (bytes, size)) in arrays.into_iter().enumerate() {
            out.seek(SeekFrom::Start(bin0 + places.offsets[k] + first * size))?;
            out.write_all(bytes)?;
        }
        Ok(())
    };
    crate::util::par::ordered((n + 1).div_ceil(per_band), make, take)?;

    write_indices(out, bin0, &grid, &places)?;
    // the chunk's end padding, then the document with its bounds over the planned one
    let end = root
        .buffer_views
        .iter()
        .map(|v| v.byte_offset.map_or(0, |o| o.0) + v.byte_length.0)
        .max()
        .unwrap_or(0);
    out.seek(SeekFrom::Start(bin0 + end))?;
    out.write_all(&[0u8; 3][..(bin_len as u64 - end) as usize])?;
    for (k, (lo, hi)) in [0, 3, 4].into_iter().zip(bounds) {
        let a = &mut root.accessors[places.accessors[k]];
        a.min = Some(json::Value::from(lo.to_vec()));
        a.max = Some(json::Value::from(hi.to_vec()));
    }
    let real = json::serialize::to_vec(&root).map_err(std::io::Error::other)?;
    if real.len() > json_len {
        return Err(std::io::Error::other(
            "GLB document outgrew its planned room (internal error)",
        ));
    }
    out.seek(SeekFrom::Start(20))?;
    write_padded(out, &real, json_len)?;
    out.seek(SeekFrom::Start(u64::from(total)))?;
    Ok(acc.finish())
}

/// The document of `face`'s mesh as [`build`] plans it (bounds left to fill), the binary
/// chunk's length, and the grid's arrays (its shape: nothing is listed).
fn plan(
    face: &DeferredFace,
    opts: &ExportOptions,
) -> std::io::Result<(json::Root, usize, BlockArrays)> {
    let (m, n) = (face.m(), face.n());
    let plan_mesh = QuadMesh {
        blocks: vec![Block {
            face: 0,
            part: 0,
            name: face.name(),
            nodes: 0..(m + 1) * (n + 1),
            quads: 0..m * n,
            tris: 0..0,
        }],
        ..Default::default()
    };
    let grid = BlockArrays {
        used: vec![],
        corners: None,
        value: vec![],
        tri: vec![],
        lines: vec![],
        grid: Some(GridShape {
            start: 0,
            m,
            n,
            flipped: face.flipped(),
        }),
    };
    let arrays = [grid];
    let (root, bin_len, _) = build(&plan_mesh, opts, &arrays, None, vec![], true)?;
    let [grid] = arrays;
    Ok((root, bin_len, grid))
}

/// The triangle and line index arrays, which follow from the grid's shape alone.
fn write_indices(
    out: &mut (impl Write + Seek),
    bin0: u64,
    grid: &BlockArrays,
    places: &Places,
) -> std::io::Result<()> {
    type Run<'g> = &'g (dyn Fn(std::ops::Range<usize>) -> Vec<u32> + Sync);
    let index_arrays: [(usize, Run); 2] = [
        (grid.tri_len(), &|r| grid.tri_run(r)),
        (grid.lines_len(), &|r| grid.line_run(r)),
    ];
    for ((len, run), offset) in index_arrays.into_iter().zip(places.indices) {
        out.seek(SeekFrom::Start(bin0 + offset))?;
        let chunk = INDEX_CHUNK;
        let make = |c: usize| run(c * chunk..((c + 1) * chunk).min(len));
        let take = |c: Vec<u32>| out.write_all(bytemuck::cast_slice(&c));
        crate::util::par::ordered(len.div_ceil(chunk), make, take)?;
    }
    Ok(())
}

/// `bytes` and spaces after them to `len` bytes (the GLB's JSON chunk is padded with spaces).
fn write_padded(out: &mut impl Write, bytes: &[u8], len: usize) -> std::io::Result<()> {
    out.write_all(bytes)?;
    out.write_all(&vec![b' '; len - bytes.len()])
}

/// Where the bands' arrays and the index arrays are, from the planned document: the one
/// mesh's triangles (POSITION, NORMAL, COLOR_0, indices) and its two lifted line sets.
fn places(root: &json::Root) -> std::io::Result<Places> {
    use json::mesh::Semantic;
    use json::validation::Checked::Valid;
    let bad = || std::io::Error::other("deferred GLB plan is not one grid (internal error)");
    let prims = &root.meshes.first().ok_or_else(bad)?.primitives;
    let attr = |p: usize, s: Semantic| -> std::io::Result<usize> {
        let a = prims.get(p).ok_or_else(bad)?.attributes.get(&Valid(s));
        a.map(|a| a.value()).ok_or_else(bad)
    };
    let accessors = [
        attr(0, Semantic::Positions)?,
        attr(0, Semantic::Normals)?,
        attr(0, Semantic::Colors(0))?,
        attr(1, Semantic::Positions)?,
        attr(2, Semantic::Positions)?,
    ];
    let offset = |a: usize| -> std::io::Result<u64> {
        let view = root.accessors[a].buffer_view.ok_or_else(bad)?;
        let v = &root.buffer_views[view.value()];
        Ok(v.byte_offset.map_or(0, |o| o.0))
    };
    let index = |p: usize| -> std::io::Result<u64> {
        let a = prims.get(p).and_then(|p| p.indices).ok_or_else(bad)?;
        offset(a.value())
    };
    Ok(Places {
        offsets: [
            offset(accessors[0])?,
            offset(accessors[1])?,
            offset(accessors[2])?,
            offset(accessors[3])?,
            offset(accessors[4])?,
        ],
        accessors,
        indices: [index(0)?, index(1)?],
    })
}

/// Node rows `rows` made, with the row above them (the halo) where there is one: their bytes,
/// the quality of the quads between them and the halo, and their colour values.
fn make_band(
    face: &DeferredFace,
    maker: &crate::tfi::grid::TfiRows,
    rows: std::ops::Range<usize>,
    gate: &Gate,
    lift: f64,
    s: f64,
) -> Band {
    let (m, n) = (face.m(), face.n());
    let w = m + 1;
    let (xyz, nrm) = face.band(maker, rows.start..(rows.end + 1).min(n + 1));
    let quad_rows = rows.start..rows.end.min(n);
    let quality = face.band_quality(&xyz, &nrm, quad_rows.len(), gate);
    let d = quality.distortion();
    // per quad row and node column the worse D of the quads either side of the column
    let q_rows = quad_rows.len();
    let sides: Vec<f32> = (0..q_rows * w)
        .map(|k| {
            let (q, i) = (k / w, k % w);
            let row = &d[q * m..(q + 1) * m];
            row[i.saturating_sub(1)].min(row[i.min(m - 1)])
        })
        .collect();
    let count = rows.len() * w;
    let (mut pos, mut nor, mut col) = (
        Vec::with_capacity(count),
        Vec::with_capacity(count),
        Vec::with_capacity(count),
    );
    let (mut up, mut down) = (Vec::with_capacity(count), Vec::with_capacity(count));
    let mut bounds = [no_bounds(); 3];
    let mut first_row = Vec::with_capacity(w);
    let to_m = |p: DVec3| [(p.x * s) as f32, (p.y * s) as f32, (p.z * s) as f32];
    for r in 0..rows.len() {
        for i in 0..w {
            let v = r * w + i;
            let (p, nv) = (xyz[v], nrm[v]);
            // node row r has quad rows r - 1 and r (those in the band)
            let below = if r > 0 {
                sides[(r - 1) * w + i]
            } else {
                f32::INFINITY
            };
            let above = if r < q_rows {
                sides[r * w + i]
            } else {
                f32::INFINITY
            };
            let c = below.min(above);
            if r == 0 {
                first_row.push(c);
            }
            let [cr, cg, cb] = viridis(c as f64);
            col.push([cr, cg, cb, 255u8]);
            let pm = to_m(p);
            bounds[0] = grow(bounds[0], pm);
            pos.push(pm);
            nor.push(nv.as_vec3().to_array());
            let (lu, ld) = (to_m(p + nv * lift), to_m(p + nv * -lift));
            (bounds[1], bounds[2]) = (grow(bounds[1], lu), grow(bounds[2], ld));
            up.push(lu);
            down.push(ld);
        }
    }
    let vec3 = [pos, nor, up, down];
    let last_quads = match quad_rows.len() {
        0 => vec![],
        q => d[(q - 1) * m..q * m].to_vec(),
    };
    Band {
        rows,
        quality,
        vec3,
        col,
        first_row,
        last_quads,
        bounds,
    }
}
