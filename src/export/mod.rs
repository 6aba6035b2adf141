//! Writers, one module per format, and one registry of them ([`FORMATS`]): a format is a
//! module with a [`Writer`] and one line in the registry; the extension lookup, the CLI's help
//! and the "known formats" messages all come from it (docs/ARCHITECTURE.md, "Add a format").

pub mod abaqus;
pub mod gltf;
pub mod hexes;
pub mod msh;
pub mod nastran;
pub mod obj;
pub mod svg;
mod text;
pub mod vtu;

pub use crate::cad::units::{Material, UnitSystem};
use crate::error::{Error, Result};
use crate::mesh::quality::QualitySummary;
use crate::mesh::QuadMesh;
use crate::shell::deferred::DeferredFace;
use std::io::Write;
use std::path::Path;

/// The one writer signature: the mesh and options in, bytes out to a sink (buffered by the
/// caller), so a writer may stream its rows.
pub type Writer = fn(&QuadMesh, &ExportOptions, &mut dyn Write) -> std::io::Result<()>;

/// One output format.
pub struct FormatDef {
    /// Its name for `--format`.
    pub name: &'static str,
    /// File extensions that select it, lowercase; the first is the one written by batch.
    pub extensions: &'static [&'static str],
    /// What it is, for the help text.
    pub what: &'static str,
    pub write: Writer,
}

/// Every output format.
pub const FORMATS: &[FormatDef] = &[
    FormatDef {
        name: "obj",
        extensions: &["obj"],
        what: "Wavefront OBJ (viewers)",
        write: obj::write,
    },
    FormatDef {
        name: "glb",
        extensions: &["glb"],
        what: "binary glTF, quality colours (viewers)",
        write: gltf::write_glb,
    },
    FormatDef {
        name: "gltf",
        extensions: &["gltf"],
        what: "glTF with an embedded buffer",
        write: gltf::write_gltf,
    },
    FormatDef {
        name: "bdf",
        extensions: &["bdf", "nas", "dat"],
        what: "Nastran bulk data",
        write: nastran::write,
    },
    FormatDef {
        name: "inp",
        extensions: &["inp"],
        what: "Abaqus input",
        write: abaqus::write,
    },
    FormatDef {
        name: "vtu",
        extensions: &["vtu"],
        what: "VTK unstructured grid with quality (ParaView)",
        write: vtu::write,
    },
    FormatDef {
        name: "msh",
        extensions: &["msh"],
        what: "gmsh MSH 4.1",
        write: msh::write,
    },
];

/// An output format of the registry.
#[derive(Clone, Copy)]
pub struct Format(pub &'static FormatDef);

impl std::fmt::Debug for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Format({})", self.0.name)
    }
}

impl PartialEq for Format {
    fn eq(&self, other: &Format) -> bool {
        self.0.name == other.0.name
    }
}

impl Format {
    /// The format called `name` (`--format`), or the one an extension selects.
    pub fn named(name: &str) -> Option<Format> {
        let name = name.to_ascii_lowercase();
        FORMATS
            .iter()
            .find(|f| f.name == name || f.extensions.contains(&name.as_str()))
            .map(Format)
    }

    /// The format called `name`, or an error listing the known ones.
    pub fn from_name(name: &str) -> Result<Format> {
        Format::named(name).ok_or_else(|| {
            Error::Options(format!(
                "unknown format '{name}' (known: {})",
                FORMATS
                    .iter()
                    .map(|f| f.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
    }

    /// The format named by a path's extension.
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        let found = ext.as_deref().and_then(|e| {
            FORMATS
                .iter()
                .find(|f| f.extensions.contains(&e))
                .map(Format)
        });
        found.ok_or_else(|| {
            Error::Options(format!(
                "{}: unknown output format '{}' (known: {})",
                path.display(),
                ext.unwrap_or_default(),
                known_extensions()
            ))
        })
    }

    /// The extension batch writes: the first of the format's.
    pub fn extension(self) -> &'static str {
        self.0.extensions[0]
    }
}

/// `.obj .glb ...`: the first extension of every format.
pub fn known_extensions() -> String {
    FORMATS
        .iter()
        .map(|f| format!(".{}", f.extensions[0]))
        .collect::<Vec<_>>()
        .join(" ")
}

/// One line per format, for help texts: `name (.ext, ...): what`.
pub fn formats_help() -> String {
    FORMATS
        .iter()
        .map(|f| {
            let ext: Vec<String> = f.extensions.iter().map(|e| format!(".{e}")).collect();
            format!("{} ({}): {}", f.name, ext.join(" "), f.what)
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// What the writers need beyond the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// glTF wants metres: the model's length unit in metres (0.001 for mm).
    pub metres_per_unit: f64,
    /// Shell thickness for PSHELL / *SHELL SECTION, model units (converted with the lengths).
    pub thickness: f64,
    /// In SI; the decks convert it to their unit system ([`UnitSystem::for_model`]).
    pub material: Material,
    /// Thickness per part of an assembly (model units); parts beyond it take `thickness`.
    /// Empty when none was given: [`ExportOptions::with_measured`] then fills it.
    pub part_thickness: Vec<f64>,
    /// Material per part of an assembly; with one or none, every part takes `material`.
    pub part_material: Vec<Material>,
    /// How the mesh's connectors are written in the decks.
    pub connect: Connect,
    /// How glTF colours the elements: per node (compact) or per element (flat).
    pub colour_by: ColourBy,
    /// The decks write a tapered sheet's thickness node by node (`QuadMesh::thickness`):
    /// set by [`ExportOptions::with_measured`] when the thickness is measured, not given.
    pub nodal_thickness: bool,
}

/// glTF colours (`--colour-by`): each node the worst value of the elements round it (one vertex
/// per node, smooth shading between), or each element its own flat colour (its own vertices:
/// up to four times as many).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColourBy {
    #[default]
    Node,
    Element,
}

/// How spot-weld connectors are written (`--connect`): Nastran CWELD (ALIGN) with a PWELD,
/// RBE2 (123456), or CBAR with a PBAR; Abaqus CONN3D2 with a BEAM connector section, *MPC
/// BEAM, or B31 with a circular *BEAM SECTION; or not at all.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Connect {
    #[default]
    Cweld,
    Rbe2,
    Bar,
    None,
}

impl ExportOptions {
    /// The shell thickness of part `k`.
    pub fn thickness_of(&self, k: usize) -> f64 {
        self.part_thickness
            .get(k)
            .copied()
            .unwrap_or(self.thickness)
    }

    /// With the thickness each sheet solid measured (`measured[k]`, part k's) where none was
    /// given: the other parts take `thickness`.
    pub fn with_measured(mut self, measured: &[Option<f64>]) -> ExportOptions {
        if self.part_thickness.is_empty() && measured.iter().any(Option::is_some) {
            self.part_thickness = measured
                .iter()
                .map(|t| t.unwrap_or(self.thickness))
                .collect();
            self.nodal_thickness = true;
        }
        self
    }

    /// The decks' materials, each with its name in the deck (unique, upper case) and its id
    /// from 1: `material`, or one per part.
    pub fn materials(&self) -> Vec<(String, &Material)> {
        let list: Vec<&Material> = if self.part_material.len() > 1 {
            self.part_material.iter().collect()
        } else {
            vec![&self.material]
        };
        let names: Vec<String> = list.iter().map(|m| m.name.to_ascii_uppercase()).collect();
        list.iter()
            .enumerate()
            .map(|(k, m)| {
                let n = &names[k];
                let unique = names.iter().filter(|x| *x == n).count() == 1;
                (
                    if unique {
                        n.clone()
                    } else {
                        format!("{n}_{}", k + 1)
                    },
                    *m,
                )
            })
            .collect()
    }

    /// The index into [`ExportOptions::materials`] of part `k`'s material.
    pub fn material_of(&self, k: usize) -> usize {
        if self.part_material.len() > 1 {
            k.min(self.part_material.len() - 1)
        } else {
            0
        }
    }

    /// The connectors the decks write (none with [`Connect::None`]).
    pub fn connectors<'m>(&self, mesh: &'m QuadMesh) -> &'m [crate::mesh::Connector] {
        match self.connect {
            Connect::None => &[],
            _ => &mesh.connectors,
        }
    }
}

/// A unit direction not near `d`: the global axis least along it (a beam's orientation).
pub fn across(d: glam::DVec3) -> glam::DVec3 {
    let a = d.abs();
    if a.x <= a.y && a.x <= a.z {
        glam::DVec3::X
    } else if a.y <= a.z {
        glam::DVec3::Y
    } else {
        glam::DVec3::Z
    }
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            metres_per_unit: 0.001,
            thickness: 1.0,
            material: Material::default(),
            part_thickness: vec![],
            part_material: vec![],
            connect: Connect::default(),
            colour_by: ColourBy::default(),
            nodal_thickness: false,
        }
    }
}

/// Write a mesh in `format`.
pub fn write(
    mesh: &QuadMesh,
    format: Format,
    opts: &ExportOptions,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    (format.0.write)(mesh, opts, out)
}

/// Write a hex mesh in every output (formats by extension, [`hexes::HEX_FORMATS`]): the
/// decks from [`hexes`], GLB and glTF of the skin coloured by the adjacent hex's D; all or
/// nothing, as [`write_all`].
pub fn write_hex_all(
    mesh: &crate::solid::HexMesh,
    opts: &ExportOptions,
    outputs: &[std::path::PathBuf],
    extra: &[(std::path::PathBuf, Vec<u8>)],
) -> Result<()> {
    let mut files = extra.to_vec();
    let mut skins = vec![];
    for path in outputs {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        match hexes::HEX_FORMATS.iter().find(|(e, _)| *e == ext) {
            Some((_, Some(w))) => {
                let mut bytes = vec![];
                w(mesh, opts, &mut bytes).map_err(|source| Error::Write {
                    path: path.clone(),
                    source,
                })?;
                files.push((path.clone(), bytes));
            }
            Some((_, None)) => skins.push(path.clone()),
            None => {
                return Err(Error::Options(format!(
                    "{}: unknown output format '{ext}' for a hex mesh (known: {})",
                    path.display(),
                    hexes::hex_extensions()
                )))
            }
        }
    }
    write_all(&mesh.coloured_skin(), opts, &skins, &files)
}

/// Files written to temporary files beside their targets, renamed together by
/// [`Staged::commit`]: a run that fails on the way leaves nothing behind.
#[derive(Default)]
struct Staged {
    temps: Vec<(tempfile::NamedTempFile, std::path::PathBuf)>,
}

impl Staged {
    /// A temporary file for `path`, written by `fill`.
    fn file(
        &mut self,
        path: &Path,
        fill: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
    ) -> Result<()> {
        let werr = |source| Error::Write {
            path: path.into(),
            source,
        };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        let mut tmp = tempfile::Builder::new()
            .prefix(".weldmap-")
            .tempfile_in(&dir)
            .map_err(werr)?;
        fill(tmp.as_file_mut()).map_err(werr)?;
        self.temps.push((tmp, path.into()));
        Ok(())
    }

    /// `bytes` for `path`.
    fn bytes(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        self.file(path, |f| f.write_all(bytes))
    }

    /// Every file renamed to its target.
    fn commit(self) -> Result<()> {
        for (tmp, path) in self.temps {
            // temporary files are created 0600; the results are ordinary files
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = tmp
                    .as_file()
                    .set_permissions(std::fs::Permissions::from_mode(0o644));
            }
            replace(tmp, &path).map_err(|source| Error::Write {
                path: path.clone(),
                source,
            })?;
        }
        Ok(())
    }
}

/// Rename `tmp` to `path`, a file there first moved aside (and put back when the rename
/// fails, removed when it succeeds). Renaming over an existing file makes ext4 allocate and
/// start writing out the new one before the rename returns (its replace-by-rename
/// heuristic): about 0.2 s for a 370 MB GLB, which the kernel otherwise writes behind.
fn replace(tmp: tempfile::NamedTempFile, path: &Path) -> std::io::Result<()> {
    let dir = tmp
        .path()
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let aside = match std::fs::symlink_metadata(path) {
        Ok(old) if old.is_file() => tempfile::Builder::new()
            .prefix(".weldmap-old-")
            .make_in(&dir, |p| std::fs::rename(path, p))
            .ok(),
        _ => None,
    };
    match tmp.persist(path) {
        Ok(_) => Ok(()),
        Err(e) => {
            // the old file back; where even that fails it is kept under its aside name
            if let Some(Err(back)) = aside.map(|old| old.persist(path)) {
                let _ = back.file.keep();
            }
            Err(e.error)
        }
    }
    // on success `aside` is dropped here, which removes the old file
}

/// Write every output to a temporary file beside its target, then rename them all: on any
/// error nothing of the run is left behind.
/// `extra` are further files (report, picture) already rendered, committed with the meshes.
pub fn write_all(
    mesh: &QuadMesh,
    opts: &ExportOptions,
    outputs: &[std::path::PathBuf],
    extra: &[(std::path::PathBuf, Vec<u8>)],
) -> Result<()> {
    let mut staged = Staged::default();
    for (path, bytes) in extra {
        staged.bytes(path, bytes)?;
    }
    for path in outputs {
        let format = Format::from_path(path)?;
        staged.file(path, |f| {
            let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
            write(mesh, format, opts, &mut w)?;
            w.flush()
        })?;
    }
    staged.commit()
}

/// The outputs a deferred grid can be written to as it is made ([`write_all_deferred`]):
/// binary glTF and gmsh msh.
pub fn can_defer(outputs: &[std::path::PathBuf]) -> bool {
    !outputs.is_empty()
        && outputs
            .iter()
            .all(|p| Format::from_path(p).is_ok_and(|f| DEFERRED.contains(&f.0.name)))
}

/// The formats a deferred grid is written in as its rows are made.
const DEFERRED: [&str; 2] = ["glb", "msh"];

/// [`write_all`] for a deferred grid: each output (see [`can_defer`]) written as the rows are
/// made, the quality measured on the way against `limits`; then the files `extra` renders from
/// that summary (the report needs it), and all renamed at once. Returns the summary.
pub fn write_all_deferred(
    face: &DeferredFace,
    limits: &crate::mesh::quality::Limits,
    opts: &ExportOptions,
    outputs: &[std::path::PathBuf],
    extra: impl FnOnce(&QualitySummary) -> Result<Vec<(std::path::PathBuf, Vec<u8>)>>,
) -> Result<QualitySummary> {
    let mut staged = Staged::default();
    let mut summary = None;
    for path in outputs {
        // unbuffered: the writer writes whole bands, each where it belongs; a panic while
        // making the rows is this face's internal error, as it is in mesh_shell
        let mut panicked = None;
        staged
            .file(path, |f| {
                let msh = Format::from_path(path).is_ok_and(|f| f.0.name == "msh");
                let wrote = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    if msh {
                        // text: buffered, written in order
                        let mut w = std::io::BufWriter::with_capacity(1 << 20, &mut *f);
                        let s = msh::write_deferred(face, limits, &mut w)?;
                        w.flush()?;
                        Ok(s)
                    } else {
                        gltf::write_glb_deferred(face, limits, opts, f)
                    }
                }));
                match wrote {
                    Ok(s) => summary = Some(s?),
                    Err(p) => {
                        panicked = Some(crate::error::panic_message(p.as_ref()));
                        return Err(std::io::Error::other("internal error"));
                    }
                }
                Ok(())
            })
            .map_err(|e| match panicked.take() {
                Some(what) => Error::Internal {
                    face: face.label(),
                    what,
                },
                None => e,
            })?;
    }
    let summary = summary.unwrap_or_default();
    for (path, bytes) in extra(&summary)? {
        staged.bytes(&path, &bytes)?;
    }
    staged.commit()?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_file_replaces_the_old_one_and_nothing_else_is_left() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("m.glb");
        std::fs::write(&out, "old").unwrap();
        let mut staged = Staged { temps: vec![] };
        staged.bytes(&out, b"new").unwrap();
        staged.bytes(&d.path().join("fresh.obj"), b"first").unwrap();
        staged.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "new");
        assert_eq!(names(d.path()), ["fresh.obj", "m.glb"]);
    }

    #[test]
    fn a_directory_in_the_way_is_an_error_and_stays() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("m.glb");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("inside"), "x").unwrap();
        let mut staged = Staged { temps: vec![] };
        staged.bytes(&out, b"new").unwrap();
        let e = staged.commit().unwrap_err().to_string();
        assert!(e.contains("m.glb"), "{e}");
        assert_eq!(names(d.path()), ["m.glb"]);
        assert_eq!(names(&out), ["inside"]);
    }
}
