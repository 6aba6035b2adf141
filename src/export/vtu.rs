//! VTK XML unstructured grid (`.vtu`) for ParaView: quads with every quality metric and the face
//! index as cell data, the weld flag and the normal as point data. Triangles of filled faces
//! (the triangle fallback) follow the quads: their scaled Jacobian, aspect ratio and angles are the
//! triangle metrics, distortion is their scaled Jacobian, warp is 0 (a triangle is flat), and
//! skew and taper, which have no triangle form, are -1. Cell array `element_nodes` tells 4 from 3
//! (and 2, a connector). README "VTU fields" lists them all.

use super::text::{par_values, Num};
use crate::mesh::quality::METRICS;
use crate::mesh::QuadMesh;
use std::io::Write;

pub(super) fn array<T: Num>(
    out: &mut dyn Write,
    ty: &str,
    name: &str,
    comps: usize,
    vals: impl Iterator<Item = T>,
) -> std::io::Result<()> {
    writeln!(
        out,
        r#"        <DataArray type="{ty}" Name="{name}" NumberOfComponents="{comps}" format="ascii">"#
    )?;
    par_values(out, vals, 12)?;
    writeln!(out, "\n        </DataArray>")
}

/// The file up to the piece's data: the XML header and a piece of `np` points, `nc` cells.
pub(super) fn open(out: &mut dyn Write, np: usize, nc: usize) -> std::io::Result<()> {
    writeln!(out, r#"<?xml version="1.0"?>"#)?;
    writeln!(out, r#"<!-- weldmap {} -->"#, env!("CARGO_PKG_VERSION"))?;
    writeln!(
        out,
        r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
    )?;
    writeln!(out, "  <UnstructuredGrid>")?;
    writeln!(
        out,
        r#"    <Piece NumberOfPoints="{np}" NumberOfCells="{nc}">"#
    )
}

/// The file after the cells' arrays.
pub(super) fn close(out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(out, "      </Cells>")?;
    writeln!(out, "    </Piece>")?;
    writeln!(out, "  </UnstructuredGrid>")?;
    writeln!(out, "</VTKFile>")
}

/// Write `mesh` as VTU (ASCII). Connectors follow the triangles as line cells (type 3), every
/// quality value -1, face -1, element_nodes 2.
pub fn write(
    mesh: &QuadMesh,
    opts: &super::ExportOptions,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let q = mesh.quality();
    let tq = mesh.tri_quality();
    let cs = opts.connectors(mesh);
    let (np, nq, nt, nl) = (
        mesh.nodes.len(),
        mesh.quads.len(),
        mesh.tris.len(),
        cs.len(),
    );
    let nc = nq + nt + nl;
    open(out, np, nc)?;
    writeln!(out, r#"      <PointData Scalars="weld" Normals="normal">"#)?;
    let mut weld = vec![0i32; np];
    for w in &mesh.welds {
        weld[w.node] = 1;
    }
    array(out, "Int32", "weld", 1, weld.iter().copied())?;
    array(
        out,
        "Float64",
        "normal",
        3,
        mesh.normals.iter().flat_map(|n| [n.x, n.y, n.z]),
    )?;
    if !mesh.thickness.is_empty() {
        // a tapered sheet's thickness at its nodes (model units), -1 on other parts' nodes
        let t = mesh
            .thickness
            .iter()
            .map(|&t| if t.is_nan() { -1.0 } else { t });
        array(out, "Float64", "thickness", 1, t)?;
    }
    writeln!(out, "      </PointData>")?;
    writeln!(out, r#"      <CellData Scalars="distortion">"#)?;
    let finite = |v: f64| if v.is_finite() { v } else { f64::MAX };
    for m in &METRICS {
        let tri = tq.iter().map(|t| m.of_tri.map_or(-1.0, |f| f(t)));
        let line = std::iter::repeat_n(-1.0, nl);
        let values = q.iter().map(m.of_quad).chain(tri).chain(line).map(finite);
        array(out, "Float64", m.key, 1, values)?;
    }
    let mut face = vec![-1i32; nc];
    for b in &mesh.blocks {
        for e in b.quads.clone() {
            face[e] = b.face as i32;
        }
        for e in b.tris.clone() {
            face[nq + e] = b.face as i32;
        }
    }
    array(out, "Int32", "face", 1, face.iter().copied())?;
    let element_nodes = std::iter::repeat_n(4u8, nq)
        .chain(std::iter::repeat_n(3u8, nt))
        .chain(std::iter::repeat_n(2u8, nl));
    array(out, "UInt8", "element_nodes", 1, element_nodes)?;
    writeln!(out, "      </CellData>")?;
    writeln!(out, "      <Points>")?;
    array(
        out,
        "Float64",
        "Points",
        3,
        mesh.nodes.iter().flat_map(|p| [p.x, p.y, p.z]),
    )?;
    writeln!(out, "      </Points>")?;
    writeln!(out, "      <Cells>")?;
    let conn = mesh
        .quads
        .iter()
        .flatten()
        .copied()
        .chain(mesh.tris.iter().flatten().copied())
        .chain(cs.iter().flat_map(|c| [c.a, c.b]));
    array(out, "Int64", "connectivity", 1, conn)?;
    let offsets = (1..=nq)
        .map(|k| 4 * k)
        .chain((1..=nt).map(|k| 4 * nq + 3 * k))
        .chain((1..=nl).map(|k| 4 * nq + 3 * nt + 2 * k));
    array(out, "Int64", "offsets", 1, offsets)?;
    let types = std::iter::repeat_n(9u8, nq)
        .chain(std::iter::repeat_n(5u8, nt))
        .chain(std::iter::repeat_n(3u8, nl));
    array(out, "UInt8", "types", 1, types)?;
    close(out)
}
