//! VTK XML unstructured grid (`.vtu`) for ParaView: quads with every quality metric and the face
//! index as cell data, the weld flag and the normal as point data.

use crate::mesh::QuadMesh;
use crate::quality::{cached, METRICS};
use std::io::Write;

fn array<T: std::fmt::Display>(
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
    let mut line = 0;
    for v in vals {
        write!(out, "{v} ")?;
        line += 1;
        if line % 12 == 0 {
            writeln!(out)?;
        }
    }
    writeln!(out, "\n        </DataArray>")
}

/// Write `mesh` as VTU (ASCII).
pub fn write(mesh: &QuadMesh, out: &mut dyn Write) -> std::io::Result<()> {
    let q = cached(mesh);
    let (np, nc) = (mesh.nodes.len(), mesh.quads.len());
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
    )?;
    writeln!(out, r#"      <PointData Scalars="weld" Normals="normal">"#)?;
    let mut weld = vec![0i32; np];
    for w in &mesh.welds {
        weld[w.node] = 1;
    }
    array(out, "Int32", "weld", 1, weld.iter())?;
    array(
        out,
        "Float64",
        "normal",
        3,
        mesh.normals.iter().flat_map(|n| [n.x, n.y, n.z]),
    )?;
    writeln!(out, "      </PointData>")?;
    writeln!(out, r#"      <CellData Scalars="distortion">"#)?;
    for (name, f) in METRICS {
        array(
            out,
            "Float64",
            name,
            1,
            q.iter().map(|m| {
                let v = f(m);
                if v.is_finite() {
                    v
                } else {
                    f64::MAX
                }
            }),
        )?;
    }
    let mut face = vec![0i32; nc];
    for b in &mesh.blocks {
        for e in b.quads.clone() {
            face[e] = b.face as i32;
        }
    }
    array(out, "Int32", "face", 1, face.iter())?;
    writeln!(out, "      </CellData>")?;
    writeln!(out, "      <Points>")?;
    array(
        out,
        "Float64",
        "Points",
        3,
        mesh.nodes
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .map(|x| format!("{x:.17e}")),
    )?;
    writeln!(out, "      </Points>")?;
    writeln!(out, "      <Cells>")?;
    array(out, "Int64", "connectivity", 1, mesh.quads.iter().flatten())?;
    array(out, "Int64", "offsets", 1, (1..=nc).map(|k| 4 * k))?;
    array(out, "UInt8", "types", 1, std::iter::repeat_n(9u8, nc))?;
    writeln!(out, "      </Cells>")?;
    writeln!(out, "    </Piece>")?;
    writeln!(out, "  </UnstructuredGrid>")?;
    writeln!(out, "</VTKFile>")
}
