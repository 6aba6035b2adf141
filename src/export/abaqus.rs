//! Abaqus input (`.inp`): *NODE, *ELEMENT TYPE=S4R with an ELSET per face (TYPE=S3R for the
//! triangles of filled faces, numbered after the quads), *NSET WELDS, *NODAL THICKNESS (a
//! tapered sheet), *SHELL SECTION, *MATERIAL with *ELASTIC and *DENSITY.

use super::text::{int, ints_sep, par_lines, xyz_line};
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
    node_cards(out, &mesh.nodes, k)?;
    let materials = opts.materials();
    let mat = materials[0].0.clone();
    for b in &mesh.blocks {
        let set = label(&b.name);
        if !b.tris.is_empty() {
            writeln!(out, "*ELEMENT, TYPE=S3R, ELSET={set}")?;
            par_lines(out, b.tris.len(), |j, buf| {
                let (e, t) = (b.tris.start + j, mesh.tris[b.tris.start + j]);
                let id = mesh.quads.len() + e + 1;
                ints_sep(buf, &[id, t[0] + 1, t[1] + 1, t[2] + 1], b", ");
            })?;
            if b.quads.is_empty() {
                continue;
            }
        }
        writeln!(out, "*ELEMENT, TYPE=S4R, ELSET={set}")?;
        par_lines(out, b.quads.len(), |j, buf| {
            let (e, q) = (b.quads.start + j, mesh.quads[b.quads.start + j]);
            ints_sep(buf, &[e + 1, q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1], b", ");
        })?;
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
    // a tapered sheet's thickness node by node: *NODAL THICKNESS, and the sections of the
    // blocks all of whose nodes have one take it
    let t = &mesh.thickness;
    let nodal = opts.nodal_thickness && t.iter().any(|x| x.is_finite());
    if nodal {
        writeln!(out, "*NODAL THICKNESS")?;
        for (i, x) in t.iter().enumerate().filter(|x| x.1.is_finite()) {
            writeln!(out, "{}, {}", i + 1, x * k)?;
        }
    }
    for b in &mesh.blocks {
        let corners = mesh.quads[b.quads.clone()]
            .iter()
            .flatten()
            .chain(mesh.tris[b.tris.clone()].iter().flatten());
        let by_node = nodal && corners.into_iter().all(|&i| t[i].is_finite());
        writeln!(
            out,
            "*SHELL SECTION, ELSET={}, MATERIAL={}{}",
            label(&b.name),
            materials[opts.material_of(b.part)].0,
            if by_node { ", NODAL THICKNESS" } else { "" }
        )?;
        writeln!(out, "{}", opts.thickness_of(b.part) * k)?;
    }
    connectors(mesh, opts, k, &mat, out)?;
    material_cards(out, &materials, sys)
}

/// *NODE with ids from 1, lengths scaled by `k`.
pub(super) fn node_cards(
    out: &mut dyn Write,
    nodes: &[glam::DVec3],
    k: f64,
) -> std::io::Result<()> {
    writeln!(out, "*NODE")?;
    par_lines(out, nodes.len(), |i, buf| {
        int(buf, i + 1);
        buf.extend_from_slice(b", ");
        xyz_line(buf, nodes[i] * k, b", ");
    })
}

/// *MATERIAL with *ELASTIC and *DENSITY for each (name, material), in the deck's system.
pub(super) fn material_cards(
    out: &mut dyn Write,
    materials: &[(String, &super::Material)],
    sys: UnitSystem,
) -> std::io::Result<()> {
    for (name, m) in materials {
        writeln!(out, "*MATERIAL, NAME={name}")?;
        writeln!(out, "*ELASTIC")?;
        writeln!(out, "{}, {}", sys.stress(m.e), m.nu)?;
        writeln!(out, "*DENSITY")?;
        writeln!(out, "{:e}", sys.density(m.rho))?;
    }
    Ok(())
}

/// The connectors, numbered after the quads and triangles, in ELSET CONNECTORS: CONN3D2 with a
/// BEAM connector section, *MPC BEAM, or B31 with a circular *BEAM SECTION of the weld's
/// diameter (one section per diameter).
fn connectors(
    mesh: &QuadMesh,
    opts: &ExportOptions,
    scale: f64,
    mat: &str,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let cs = opts.connectors(mesh);
    if cs.is_empty() {
        return Ok(());
    }
    let first = mesh.quads.len() + mesh.tris.len() + 1;
    let list: Vec<String> = cs
        .iter()
        .map(|c| format!("{}={}-{}", c.id, c.a + 1, c.b + 1))
        .collect();
    writeln!(
        out,
        "** connectors ({:?}): {}",
        opts.connect,
        list.join(" ")
    )?;
    let elements = |out: &mut dyn Write, ty: &str, set: &str, which: &[usize]| {
        writeln!(out, "*ELEMENT, TYPE={ty}, ELSET={set}")?;
        for &k in which {
            writeln!(out, "{}, {}, {}", first + k, cs[k].a + 1, cs[k].b + 1)?;
        }
        Ok::<(), std::io::Error>(())
    };
    let all: Vec<usize> = (0..cs.len()).collect();
    match opts.connect {
        super::Connect::Cweld => {
            elements(out, "CONN3D2", "CONNECTORS", &all)?;
            writeln!(out, "*CONNECTOR SECTION, ELSET=CONNECTORS")?;
            writeln!(out, "BEAM,")?;
        }
        super::Connect::Rbe2 => {
            writeln!(out, "*MPC")?;
            for c in cs {
                writeln!(out, "BEAM, {}, {}", c.b + 1, c.a + 1)?;
            }
        }
        super::Connect::Bar => {
            let diameters = crate::mesh::connector_diameters(cs);
            for (s, &d) in diameters.iter().enumerate() {
                let set = format!("CONNECTORS_{}", s + 1);
                let which: Vec<usize> = all
                    .iter()
                    .copied()
                    .filter(|&k| cs[k].diameter == d)
                    .collect();
                elements(out, "B31", &set, &which)?;
                let mean = which
                    .iter()
                    .map(|&k| (mesh.nodes[cs[k].b] - mesh.nodes[cs[k].a]).normalize_or_zero())
                    .sum::<glam::DVec3>();
                let n1 = super::across(mean);
                writeln!(
                    out,
                    "*BEAM SECTION, ELSET={set}, MATERIAL={mat}, SECTION=CIRC"
                )?;
                writeln!(out, "{}", 0.5 * d * scale)?;
                writeln!(out, "{}, {}, {}", n1.x, n1.y, n1.z)?;
            }
        }
        super::Connect::None => {}
    }
    Ok(())
}

/// A block's name as an Abaqus label: upper case, in double quotes when it holds anything but
/// letters, digits, `_`, `-` and `.` (an assembly's part is `BRACKET#2`).
fn label(name: &str) -> String {
    let up = name.to_ascii_uppercase();
    if up
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
    {
        up
    } else {
        format!("\"{}\"", up.replace('"', "'"))
    }
}
