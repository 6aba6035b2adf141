//! Wavefront OBJ: `v`, `vn` (outward surface normals), `f a//a b//b c//c d//d` quads (and
//! `f a//a b//b c//c` triangles of filled faces), `o` per face, and a `# weld ID node N` comment
//! per weld node (N the 1-based vertex number, as in the `f` lines and the decks' node ids).

use super::text::{int, par_lines, real32, xyz_line};
use crate::mesh::QuadMesh;
use std::io::Write;

/// Write `mesh` as OBJ.
pub fn write(
    mesh: &QuadMesh,
    _opts: &super::ExportOptions,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    writeln!(out, "# weldmap {}", env!("CARGO_PKG_VERSION"))?;
    writeln!(
        out,
        "# {} nodes, {} quads, {} triangles, {} welds",
        mesh.nodes.len(),
        mesh.quads.len(),
        mesh.tris.len(),
        mesh.welds.len()
    )?;
    for w in &mesh.welds {
        writeln!(out, "# weld {} node {}", w.id, w.node + 1)?;
    }
    par_lines(out, mesh.nodes.len(), |i, buf| {
        buf.extend_from_slice(b"v ");
        xyz_line(buf, mesh.nodes[i], b" ");
    })?;
    par_lines(out, mesh.normals.len(), |i, buf| {
        let n = mesh.normals[i];
        buf.extend_from_slice(b"vn ");
        for (k, c) in [n.x, n.y, n.z].into_iter().enumerate() {
            if k > 0 {
                buf.push(b' ');
            }
            real32(buf, c);
        }
        buf.push(b'\n');
    })?;
    // `f a//a b//b ...`: each corner's vertex and normal
    let face = |buf: &mut Vec<u8>, ids: &[usize]| {
        buf.push(b'f');
        for &i in ids {
            buf.push(b' ');
            int(buf, i + 1);
            buf.extend_from_slice(b"//");
            int(buf, i + 1);
        }
        buf.push(b'\n');
    };
    for b in &mesh.blocks {
        writeln!(out, "o {}", b.name)?;
        let (quads, tris) = (&mesh.quads[b.quads.clone()], &mesh.tris[b.tris.clone()]);
        par_lines(out, quads.len(), |k, buf| face(buf, &quads[k]))?;
        par_lines(out, tris.len(), |k, buf| face(buf, &tris[k]))?;
    }
    Ok(())
}
