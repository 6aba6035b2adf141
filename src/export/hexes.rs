//! Writers of a hex block ([`HexMesh`]): VTU (VTK_HEXAHEDRON with the hex quality as cell
//! data), Abaqus INP (C3D8R, *SOLID SECTION), Nastran BDF (CHEXA, PSOLID, MAT1), gmsh MSH 4.1
//! (type 5 in a physical volume, the walls' quads and the load nodes as physical groups), and
//! GLB of the skin (its quads coloured by the adjacent hex's D, the loads as markers). Node
//! order is VTK's, which Abaqus, Nastran and gmsh share for 8-node hexahedra. Load nodes are
//! named in every deck (SET1 / NSET / physical group).

use super::nastran::{grids, mat1s, set1};
use super::text::{int_field, ints_line, ints_sep, par_lines, xyz_line};
use super::vtu::array;
use super::{ExportOptions, UnitSystem};
use crate::solid::quality::HEX_METRICS;
use crate::solid::HexMesh;
use std::io::Write;

/// A hex writer.
pub type HexWriter = fn(&HexMesh, &ExportOptions, &mut dyn Write) -> std::io::Result<()>;

/// The formats a hex mesh is written in: extension, writer (None: the skin, by the surface
/// writers).
pub const HEX_FORMATS: &[(&str, Option<HexWriter>)] = &[
    ("vtu", Some(vtu)),
    ("inp", Some(inp)),
    ("bdf", Some(bdf)),
    ("nas", Some(bdf)),
    ("dat", Some(bdf)),
    ("msh", Some(msh)),
    ("glb", None),
    ("gltf", None),
];

/// `.vtu .inp ...`: every extension a hex mesh is written in.
pub fn hex_extensions() -> String {
    HEX_FORMATS
        .iter()
        .map(|(e, _)| format!(".{e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `weldmap V: N nodes, H <element> (L x M x N), P load points`, the decks' first line.
fn summary(mesh: &HexMesh, element: &str) -> String {
    let [l, m, n] = mesh.counts;
    format!(
        "weldmap {}: {} nodes, {} {element} ({l} x {m} x {n}), {} load points",
        env!("CARGO_PKG_VERSION"),
        mesh.nodes.len(),
        mesh.hexes.len(),
        mesh.loads.len()
    )
}

/// The load nodes, sorted, 1-based.
fn load_ids(mesh: &HexMesh) -> Vec<usize> {
    let mut ids: Vec<usize> = mesh.loads.iter().map(|w| w.node + 1).collect();
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// `L1=73 L2=61 ...`: which point sits on which 1-based node.
fn load_list(mesh: &HexMesh) -> String {
    mesh.loads
        .iter()
        .map(|w| format!("{}={}", w.id, w.node + 1))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The nodes of each wall face's quads, 1-based and sorted, with the face's name.
fn wall_nodes(mesh: &HexMesh) -> Vec<(String, Vec<usize>)> {
    let skin = &mesh.skin;
    skin.blocks
        .iter()
        .map(|b| {
            let mut ids: Vec<usize> = skin.quads[b.quads.clone()]
                .iter()
                .flatten()
                .map(|&i| i + 1)
                .collect();
            ids.sort_unstable();
            ids.dedup();
            (b.name.clone(), ids)
        })
        .collect()
}

pub fn vtu(mesh: &HexMesh, _opts: &ExportOptions, out: &mut dyn Write) -> std::io::Result<()> {
    let (np, nc) = (mesh.nodes.len(), mesh.hexes.len());
    super::vtu::open(out, np, nc)?;
    writeln!(out, r#"      <PointData Scalars="load">"#)?;
    let mut load = vec![0i32; np];
    for w in &mesh.loads {
        load[w.node] = 1;
    }
    array(out, "Int32", "load", 1, load.iter().copied())?;
    writeln!(out, "      </PointData>")?;
    writeln!(out, r#"      <CellData Scalars="distortion">"#)?;
    for (key, f) in HEX_METRICS {
        let finite = |v: f64| if v.is_finite() { v } else { f64::MAX };
        array(
            out,
            "Float64",
            key,
            1,
            mesh.quality.iter().map(f).map(finite),
        )?;
    }
    writeln!(out, "      </CellData>")?;
    writeln!(out, "      <Points>")?;
    let coords = mesh.nodes.iter().flat_map(|p| [p.x, p.y, p.z]);
    array(out, "Float64", "Points", 3, coords)?;
    writeln!(out, "      </Points>")?;
    writeln!(out, "      <Cells>")?;
    array(
        out,
        "Int64",
        "connectivity",
        1,
        mesh.hexes.iter().flatten().copied(),
    )?;
    array(out, "Int64", "offsets", 1, (1..=nc).map(|k| 8 * k))?;
    array(out, "UInt8", "types", 1, std::iter::repeat_n(12u8, nc))?;
    super::vtu::close(out)
}

/// Comma-separated ids, 16 to a line (Abaqus data lines).
fn id_lines(out: &mut dyn Write, ids: &[usize]) -> std::io::Result<()> {
    for chunk in ids.chunks(16) {
        let s: Vec<String> = chunk.iter().map(|i| i.to_string()).collect();
        writeln!(out, "{}", s.join(", "))?;
    }
    Ok(())
}

pub fn inp(mesh: &HexMesh, opts: &ExportOptions, out: &mut dyn Write) -> std::io::Result<()> {
    let (sys, k) = UnitSystem::for_model(opts.metres_per_unit);
    writeln!(out, "** units: {}", sys.header(k))?;
    writeln!(out, "*HEADING")?;
    writeln!(out, "{}", summary(mesh, "C3D8R"))?;
    super::abaqus::node_cards(out, &mesh.nodes, k)?;
    writeln!(out, "*ELEMENT, TYPE=C3D8R, ELSET=SOLID")?;
    par_lines(out, mesh.hexes.len(), |e, buf| {
        let h = mesh.hexes[e];
        let ids = [e, h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7]].map(|i| i + 1);
        ints_sep(buf, &ids, b", ");
    })?;
    for (name, ids) in wall_nodes(mesh) {
        writeln!(out, "*NSET, NSET={}", name.to_ascii_uppercase())?;
        id_lines(out, &ids)?;
    }
    if !mesh.loads.is_empty() {
        writeln!(out, "** load nodes: {}", load_list(mesh))?;
        writeln!(out, "*NSET, NSET=LOADS")?;
        id_lines(out, &load_ids(mesh))?;
    }
    let materials = opts.materials();
    writeln!(
        out,
        "*SOLID SECTION, ELSET=SOLID, MATERIAL={}",
        materials[0].0
    )?;
    super::abaqus::material_cards(out, &materials[..1], sys)
}

pub fn bdf(mesh: &HexMesh, opts: &ExportOptions, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(out, "$ {}", summary(mesh, "CHEXA"))?;
    let (sys, scale) = UnitSystem::for_model(opts.metres_per_unit);
    writeln!(out, "$ units: {}", sys.header(scale))?;
    writeln!(out, "SOL 101\nCEND\nBEGIN BULK")?;
    mat1s(out, opts, sys)?;
    writeln!(out, "PSOLID  {:<8}{:<8}", 1, 1)?;
    grids(out, &mesh.nodes, scale)?;
    par_lines(out, mesh.hexes.len(), |e, buf| {
        let g = mesh.hexes[e].map(|i| i + 1);
        buf.extend_from_slice(b"CHEXA   ");
        for id in [e + 1, 1, g[0], g[1], g[2], g[3], g[4], g[5]] {
            int_field(buf, id, 8);
        }
        buf.extend_from_slice(b"+\n+       ");
        int_field(buf, g[6], 8);
        int_field(buf, g[7], 8);
        buf.push(b'\n');
    })?;
    if !mesh.loads.is_empty() {
        writeln!(out, "$ load nodes: {}", load_list(mesh))?;
        set1(out, 1, &load_ids(mesh))?;
    }
    for (k, (name, ids)) in wall_nodes(mesh).into_iter().enumerate() {
        writeln!(out, "$ wall {name}")?;
        set1(out, k + 2, &ids)?;
    }
    writeln!(out, "ENDDATA")
}

pub fn msh(mesh: &HexMesh, _opts: &ExportOptions, out: &mut dyn Write) -> std::io::Result<()> {
    let skin = &mesh.skin;
    let loads = load_ids(mesh);
    let walls = skin.blocks.len();
    writeln!(out, "$MeshFormat\n4.1 0 8\n$EndMeshFormat")?;
    writeln!(out, "$PhysicalNames")?;
    writeln!(out, "{}", 1 + walls + usize::from(!loads.is_empty()))?;
    writeln!(out, "3 1 \"solid\"")?;
    for (k, b) in skin.blocks.iter().enumerate() {
        writeln!(out, "2 {} \"{}\"", k + 1, b.name)?;
    }
    if !loads.is_empty() {
        writeln!(out, "0 1 \"loads\"")?;
    }
    writeln!(out, "$EndPhysicalNames")?;
    let (lo, hi) = mesh.nodes.iter().fold(
        (
            glam::DVec3::splat(f64::INFINITY),
            glam::DVec3::splat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let bbox = format!(
        "{:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}",
        lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
    );
    writeln!(out, "$Entities")?;
    writeln!(out, "{} 0 {walls} 1", loads.len())?;
    for (k, &n) in loads.iter().enumerate() {
        let p = mesh.nodes[n - 1];
        writeln!(out, "{} {:.17e} {:.17e} {:.17e} 1 1", k + 1, p.x, p.y, p.z)?;
    }
    for k in 0..walls {
        writeln!(out, "{} {bbox} 1 {} 0", k + 1, k + 1)?;
    }
    writeln!(out, "1 {bbox} 1 1 0")?;
    writeln!(out, "$EndEntities")?;
    // each node in one entity: the load nodes in their points, every other in the volume
    let n = mesh.nodes.len();
    writeln!(out, "$Nodes")?;
    writeln!(out, "{} {n} 1 {n}", 1 + loads.len())?;
    for (k, &i) in loads.iter().enumerate() {
        let p = mesh.nodes[i - 1];
        writeln!(
            out,
            "0 {} 0 1\n{}\n{:.17e} {:.17e} {:.17e}",
            k + 1,
            i,
            p.x,
            p.y,
            p.z
        )?;
    }
    let rest: Vec<usize> = (1..=n)
        .filter(|i| loads.binary_search(i).is_err())
        .collect();
    writeln!(out, "3 1 0 {}", rest.len())?;
    par_lines(out, rest.len(), |k, buf| ints_line(buf, &[rest[k]]))?;
    par_lines(out, rest.len(), |k, buf| {
        xyz_line(buf, mesh.nodes[rest[k] - 1], b" ")
    })?;
    writeln!(out, "$EndNodes")?;
    let (nh, nq) = (mesh.hexes.len(), skin.quads.len());
    let ne = nh + nq + loads.len();
    writeln!(out, "$Elements")?;
    writeln!(out, "{} {ne} 1 {ne}", 1 + walls + loads.len())?;
    writeln!(out, "3 1 5 {nh}")?;
    par_lines(out, mesh.hexes.len(), |e, buf| {
        let h = mesh.hexes[e];
        ints_line(
            buf,
            &[e, h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7]].map(|i| i + 1),
        );
    })?;
    for (k, b) in skin.blocks.iter().enumerate() {
        writeln!(out, "2 {} 3 {}", k + 1, b.quads.len())?;
        for e in b.quads.clone() {
            let q = skin.quads[e];
            writeln!(
                out,
                "{} {} {} {} {}",
                nh + e + 1,
                q[0] + 1,
                q[1] + 1,
                q[2] + 1,
                q[3] + 1
            )?;
        }
    }
    for (k, &i) in loads.iter().enumerate() {
        writeln!(out, "0 {} 15 1\n{} {i}", k + 1, nh + nq + k + 1)?;
    }
    writeln!(out, "$EndElements")
}
