//! Wavefront OBJ: `v`, `vn` (outward surface normals), `f a//a b//b c//c d//d` quads (and
//! `f a//a b//b c//c` triangles of filled faces), `o` per face, and a `# weld ID node N` comment
//! per weld node (N the 1-based vertex number, as in the `f` lines and the decks' node ids).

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
    for p in &mesh.nodes {
        writeln!(out, "v {:.17e} {:.17e} {:.17e}", p.x, p.y, p.z)?;
    }
    for n in &mesh.normals {
        writeln!(out, "vn {:.9} {:.9} {:.9}", n.x, n.y, n.z)?;
    }
    for b in &mesh.blocks {
        writeln!(out, "o {}", b.name)?;
        for q in &mesh.quads[b.quads.clone()] {
            let [a, b, c, d] = q.map(|i| i + 1);
            writeln!(out, "f {a}//{a} {b}//{b} {c}//{c} {d}//{d}")?;
        }
        for t in &mesh.tris[b.tris.clone()] {
            let [a, b, c] = t.map(|i| i + 1);
            writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
    }
    Ok(())
}
