//! Nastran bulk data (`.bdf`): GRID* (large field, 16 characters keep the coordinates), CQUAD4
//! (and CTRIA3 for filled faces, numbered after the quads; a tapered sheet's T1..T4 on a
//! continuation) with one PSHELL per face, MAT1, and
//! the weld nodes in a SET1.

use super::text::{int_field, nastran16, par_lines};
use super::{ExportOptions, UnitSystem};
use crate::mesh::QuadMesh;
use std::io::Write;

/// A real in at most 8 characters (Nastran short field), e.g. `210000.`, `.3`, `7.85E-9`.
pub(super) fn f8(x: f64) -> String {
    for p in 0..=6 {
        let s = format!("{x:.p$}");
        let s = if s.contains('.') { s } else { format!("{s}.") };
        if s.len() <= 8
            && (s.parse::<f64>().unwrap_or(f64::NAN) - x).abs() <= 1e-12 * x.abs().max(1.0)
        {
            return s;
        }
    }
    // none exact: the nearest that fits (a measured thickness 1.2499946 is `1.249995`, not
    // `1.250E0`)
    let fixed = (0..=7).map(|p| {
        let s = format!("{x:.p$}");
        if s.contains('.') {
            s
        } else {
            format!("{s}.")
        }
    });
    let exp = (0..=3).map(|p| format!("{x:.p$E}"));
    fixed
        .chain(exp)
        .filter(|s| s.len() <= 8)
        .map(|s| ((s.parse::<f64>().unwrap_or(f64::NAN) - x).abs(), s))
        .filter(|(e, _)| e.is_finite())
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.len().cmp(&b.1.len())))
        .map(|(_, s)| s)
        .unwrap_or_else(|| format!("{x:.1E}"))
}

/// Write `mesh` as Nastran bulk data. Node and element ids are 1-based in mesh order.
pub fn write(mesh: &QuadMesh, opts: &ExportOptions, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        out,
        "$ weldmap {}: {} nodes, {} CQUAD4, {} CTRIA3, {} welds",
        env!("CARGO_PKG_VERSION"),
        mesh.nodes.len(),
        mesh.quads.len(),
        mesh.tris.len(),
        mesh.welds.len()
    )?;
    let (sys, scale) = UnitSystem::for_model(opts.metres_per_unit);
    writeln!(out, "$ units: {}", sys.header(scale))?;
    writeln!(out, "SOL 101")?;
    writeln!(out, "CEND")?;
    writeln!(out, "BEGIN BULK")?;
    mat1s(out, opts, sys)?;
    for (k, b) in mesh.blocks.iter().enumerate() {
        let mid = opts.material_of(b.part) + 1;
        writeln!(out, "$ PSHELL {} for {}", k + 1, b.name)?;
        writeln!(
            out,
            "PSHELL  {:<8}{:<8}{:<8}{:<8}",
            k + 1,
            mid,
            f8(opts.thickness_of(b.part) * scale),
            mid
        )?;
    }
    grids(out, &mesh.nodes, scale)?;
    // a tapered sheet's thickness at each corner (T1..T4 on a continuation, which overrides
    // the PSHELL's), when every corner has one
    let nodal = |corners: &[usize]| -> Option<Vec<f64>> {
        let t = &mesh.thickness;
        (opts.nodal_thickness && !t.is_empty())
            .then(|| corners.iter().map(|&i| t[i] * scale).collect::<Vec<f64>>())
            .filter(|ts| ts.iter().all(|x| x.is_finite()))
    };
    for (k, b) in mesh.blocks.iter().enumerate() {
        let card = |buf: &mut Vec<u8>, name: &[u8], ids: &[usize], corners: &[usize]| {
            buf.extend_from_slice(name);
            for &id in ids {
                int_field(buf, id, 8);
            }
            if let Some(ts) = nodal(corners) {
                // THETA, ZOFFS (and a CTRIA3's empty ninth field) blank, then the
                // continuation: field 2 blank, TFLAG blank (the Ti are lengths), T1..Tn
                buf.resize(buf.len() + 8 * (9 - 1 - ids.len()), b' ');
                buf.extend_from_slice(b"+\n+                       ");
                for t in ts {
                    buf.extend_from_slice(format!("{:<8}", f8(t)).as_bytes());
                }
            }
            buf.push(b'\n');
        };
        par_lines(out, b.quads.len(), |j, buf| {
            let (e, q) = (b.quads.start + j, mesh.quads[b.quads.start + j]);
            let ids = [e + 1, k + 1, q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1];
            card(buf, b"CQUAD4  ", &ids, &q);
        })?;
        par_lines(out, b.tris.len(), |j, buf| {
            let (e, t) = (b.tris.start + j, mesh.tris[b.tris.start + j]);
            let ids = [
                mesh.quads.len() + e + 1,
                k + 1,
                t[0] + 1,
                t[1] + 1,
                t[2] + 1,
            ];
            card(buf, b"CTRIA3  ", &ids, &t);
        })?;
    }
    connectors(mesh, opts, scale, out)?;
    if !mesh.welds.is_empty() {
        writeln!(out, "$ weld nodes: {}", mesh.weld_node_list())?;
        let ids: Vec<usize> = mesh.weld_node_ids().iter().map(|i| i + 1).collect();
        set1(out, 1, &ids)?;
    }
    writeln!(out, "ENDDATA")
}

/// The connectors, numbered after the quads and triangles: CWELD (ALIGN) with one PWELD per
/// diameter, RBE2, or CBAR with one PBAR per diameter (a solid circle of the weld's diameter).
fn connectors(
    mesh: &QuadMesh,
    opts: &ExportOptions,
    scale: f64,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let cs = opts.connectors(mesh);
    if cs.is_empty() {
        return Ok(());
    }
    let first = mesh.quads.len() + mesh.tris.len() + 1;
    let diameters = crate::mesh::connector_diameters(cs);
    let pid = |d: f64| mesh.blocks.len() + 1 + diameters.iter().position(|&x| x == d).unwrap_or(0);
    writeln!(
        out,
        "$ {} connectors ({:?}), one per weld and sheet pair",
        cs.len(),
        opts.connect
    )?;
    for &dia in &diameters {
        let d = dia * scale;
        match opts.connect {
            super::Connect::Cweld => writeln!(out, "PWELD   {:<8}{:<8}{:<8}", pid(dia), 1, f8(d))?,
            super::Connect::Bar => {
                let pi = std::f64::consts::PI;
                let (a, i) = (pi * d * d / 4.0, pi * d.powi(4) / 64.0);
                writeln!(
                    out,
                    "PBAR    {:<8}{:<8}{:<8}{:<8}{:<8}{:<8}",
                    pid(dia),
                    1,
                    f8(a),
                    f8(i),
                    f8(i),
                    f8(2.0 * i)
                )?
            }
            _ => {}
        }
    }
    for (k, c) in cs.iter().enumerate() {
        let (eid, ga, gb) = (first + k, c.a + 1, c.b + 1);
        writeln!(out, "$ weld {}", c.id)?;
        match opts.connect {
            super::Connect::Cweld => writeln!(
                out,
                "CWELD   {:<8}{:<8}{:<8}{:<8}{:<8}{:<8}",
                eid,
                pid(c.diameter),
                "",
                "ALIGN",
                ga,
                gb
            )?,
            super::Connect::Rbe2 => {
                writeln!(out, "RBE2    {:<8}{:<8}{:<8}{:<8}", eid, ga, 123456, gb)?
            }
            super::Connect::Bar => {
                let x = super::across(mesh.nodes[c.b] - mesh.nodes[c.a]);
                writeln!(
                    out,
                    "CBAR    {:<8}{:<8}{:<8}{:<8}{:<8}{:<8}{:<8}",
                    eid,
                    pid(c.diameter),
                    ga,
                    gb,
                    f8(x.x),
                    f8(x.y),
                    f8(x.z)
                )?
            }
            super::Connect::None => {}
        }
    }
    Ok(())
}

/// GRID* cards (large field: 16 characters keep the coordinates), ids from 1.
pub(super) fn grids(out: &mut dyn Write, nodes: &[glam::DVec3], scale: f64) -> std::io::Result<()> {
    par_lines(out, nodes.len(), |i, buf| {
        let p = nodes[i] * scale;
        buf.extend_from_slice(b"GRID*   ");
        int_field(buf, i + 1, 16);
        buf.extend_from_slice(&[b' '; 16]);
        nastran16(buf, p.x);
        nastran16(buf, p.y);
        buf.extend_from_slice(b"\n*       ");
        nastran16(buf, p.z);
        buf.push(b'\n');
    })
}

/// One MAT1 per material of `opts` (ids from 1), in the deck's unit system.
pub(super) fn mat1s(
    out: &mut dyn Write,
    opts: &ExportOptions,
    sys: UnitSystem,
) -> std::io::Result<()> {
    for (k, (_, m)) in opts.materials().into_iter().enumerate() {
        writeln!(out, "$ material {}", m.name)?;
        writeln!(
            out,
            "MAT1    {:<8}{:<8}{:<8}{:<8}{:<8}",
            k + 1,
            f8(sys.stress(m.e)),
            "",
            f8(m.nu),
            f8(sys.density(m.rho))
        )?;
    }
    Ok(())
}

/// A SET1 of `ids`: SID, then 7 ids on the first line and 8 on each continuation.
pub(super) fn set1(out: &mut dyn Write, sid: usize, ids: &[usize]) -> std::io::Result<()> {
    let mut line = format!("SET1    {sid:<8}");
    let mut fields = 1;
    for id in ids {
        if fields == 8 {
            writeln!(out, "{line}+")?;
            line = "+       ".to_string();
            fields = 0;
        }
        line += &format!("{id:<8}");
        fields += 1;
    }
    writeln!(out, "{line}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_fields_fit() {
        assert_eq!(f8(210000.0), "210000.");
        assert_eq!(f8(0.33), "0.33");
        assert_eq!(f8(0.3), "0.3");
        assert_eq!(f8(1.0), "1.");
        assert!(f8(7.85e-9).len() <= 8);
        assert!((f8(7.85e-9).parse::<f64>().unwrap() - 7.85e-9).abs() < 1e-12);
        // not exact in 8 characters: the nearest that fits, within 1e-6 of a sheet's thickness
        assert_eq!(f8(1.2499945747233052), "1.249995");
        assert_eq!(f8(2.0 / 3.0), "0.666667");
        assert_eq!(f8(123456789.0), "1.235E8");
        for x in [1.2499945747233052, 0.6180339887, 1.0 / 3.0, 12.345678901] {
            let back: f64 = f8(x).parse().unwrap();
            assert!(
                f8(x).len() <= 8 && (back - x).abs() <= 1e-6 * x,
                "{x}: {}",
                f8(x)
            );
        }
    }
}
