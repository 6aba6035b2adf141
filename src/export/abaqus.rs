//! Abaqus input (`.inp`): *NODE, *ELEMENT TYPE=S4R with an ELSET per face (TYPE=S3R for the
//! triangles of filled faces, numbered after the quads), *NSET WELDS, *SHELL SECTION,
//! *MATERIAL with *ELASTIC and *DENSITY.

use super::{ExportOptions, UnitSystem};
use crate::mesh::QuadMesh;
use std::io::Write;

/// Write `mesh` as an Abaqus input deck. Ids are 1-based in mesh order.
pub fn write(mesh: &QuadMesh, opts: &ExportOptions, out: &mut dyn Write) -> std::io::Result<()> {
    let (sys, k) = UnitSystem::for_model(opts.metres_per_unit);
    writeln!(out, "** units: {}", sys.header(k))?;
    writeln!(out, "*HEADING")?;
    writeln!(
        out,
        "weldmap {}: {} nodes, {} S4R, {} S3R, {} welds",
        env!("CARGO_PKG_VERSION"),
        mesh.nodes.len(),
        mesh.quads.len(),
        mesh.tris.len(),
        mesh.welds.len()
    )?;
    writeln!(out, "*NODE")?;
    for (i, p) in mesh.nodes.iter().enumerate() {
        let p = *p * k;
        writeln!(out, "{}, {:.12e}, {:.12e}, {:.12e}", i + 1, p.x, p.y, p.z)?;
    }
    let mat = opts.material.name.to_ascii_uppercase();
    for b in &mesh.blocks {
        let set = b.name.to_ascii_uppercase();
        if !b.tris.is_empty() {
            writeln!(out, "*ELEMENT, TYPE=S3R, ELSET={set}")?;
            for e in b.tris.clone() {
                let t = mesh.tris[e];
                let id = mesh.quads.len() + e + 1;
                writeln!(out, "{id}, {}, {}, {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
            }
            if b.quads.is_empty() {
                continue;
            }
        }
        writeln!(out, "*ELEMENT, TYPE=S4R, ELSET={set}")?;
        for e in b.quads.clone() {
            let q = mesh.quads[e];
            writeln!(
                out,
                "{}, {}, {}, {}, {}",
                e + 1,
                q[0] + 1,
                q[1] + 1,
                q[2] + 1,
                q[3] + 1
            )?;
        }
    }
    if !mesh.welds.is_empty() {
        let ids: Vec<usize> = mesh.weld_node_ids().iter().map(|i| i + 1).collect();
        writeln!(out, "** weld nodes: {}", mesh.weld_node_list())?;
        writeln!(out, "*NSET, NSET=WELDS")?;
        for chunk in ids.chunks(16) {
            writeln!(
                out,
                "{}",
                chunk
                    .iter()
                    .map(|i| i.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )?;
        }
    }
    for b in &mesh.blocks {
        writeln!(
            out,
            "*SHELL SECTION, ELSET={}, MATERIAL={mat}",
            b.name.to_ascii_uppercase()
        )?;
        writeln!(out, "{}", opts.thickness * k)?;
    }
    writeln!(out, "*MATERIAL, NAME={mat}")?;
    writeln!(out, "*ELASTIC")?;
    let m = &opts.material;
    writeln!(out, "{}, {}", sys.stress(m.e), m.nu)?;
    writeln!(out, "*DENSITY")?;
    writeln!(out, "{:e}", sys.density(m.rho))
}
