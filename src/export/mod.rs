//! Writers, one module per format; the format follows the output file's extension.

pub mod abaqus;
pub mod gltf;
pub mod msh;
pub mod nastran;
pub mod obj;
pub mod vtu;

use crate::error::{Error, Result};
use crate::mesh::QuadMesh;
use std::io::Write;
use std::path::Path;

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Obj,
    Glb,
    Gltf,
    Nastran,
    Abaqus,
    Vtu,
    Msh,
}

/// Shell material for the solver decks (model units: mm, t, s for the default steel).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Young's modulus.
    pub e: f64,
    pub nu: f64,
    pub rho: f64,
}

impl Material {
    /// Known materials by name, in mm-t-s units.
    pub fn named(name: &str) -> Option<Material> {
        let (e, nu, rho) = match name.to_ascii_lowercase().as_str() {
            "steel" => (210000.0, 0.3, 7.85e-9),
            "aluminium" | "aluminum" => (70000.0, 0.33, 2.70e-9),
            _ => return None,
        };
        Some(Material {
            name: name.to_ascii_lowercase(),
            e,
            nu,
            rho,
        })
    }
}

/// What the writers need beyond the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// glTF wants metres: the model's length unit in metres (0.001 for mm).
    pub metres_per_unit: f64,
    /// Shell thickness for PSHELL / *SHELL SECTION, model units.
    pub thickness: f64,
    pub material: Material,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            metres_per_unit: 0.001,
            thickness: 1.0,
            material: Material::named("steel").unwrap_or(Material {
                name: "steel".into(),
                e: 210000.0,
                nu: 0.3,
                rho: 7.85e-9,
            }),
        }
    }
}

impl Format {
    /// The format named by a path's extension.
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("obj") => Ok(Format::Obj),
            Some("glb") => Ok(Format::Glb),
            Some("gltf") => Ok(Format::Gltf),
            Some("bdf") | Some("nas") | Some("dat") => Ok(Format::Nastran),
            Some("inp") => Ok(Format::Abaqus),
            Some("vtu") => Ok(Format::Vtu),
            Some("msh") => Ok(Format::Msh),
            other => Err(Error::Options(format!(
                "{}: unknown output format '{}' (known: .obj .glb .gltf .bdf .inp .vtu .msh)",
                path.display(),
                other.unwrap_or("")
            ))),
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
    match format {
        Format::Obj => obj::write(mesh, out),
        Format::Glb => gltf::write_glb(mesh, opts, out),
        Format::Gltf => gltf::write_gltf(mesh, opts, out),
        Format::Nastran => nastran::write(mesh, opts, out),
        Format::Abaqus => abaqus::write(mesh, opts, out),
        Format::Vtu => vtu::write(mesh, out),
        Format::Msh => msh::write(mesh, out),
    }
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
    let mut temps = Vec::new();
    let tmp_beside = |path: &Path| {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        tempfile::Builder::new()
            .prefix(".weldmap-")
            .tempfile_in(&dir)
            .map_err(|source| Error::Write {
                path: path.into(),
                source,
            })
    };
    for (path, bytes) in extra {
        let mut tmp = tmp_beside(path)?;
        tmp.as_file_mut()
            .write_all(bytes)
            .map_err(|source| Error::Write {
                path: path.clone(),
                source,
            })?;
        temps.push((tmp, path.clone()));
    }
    for path in outputs {
        let format = Format::from_path(path)?;
        let werr = |source| Error::Write {
            path: path.clone(),
            source,
        };
        let mut tmp = tmp_beside(path)?;
        {
            let mut w = std::io::BufWriter::new(tmp.as_file_mut());
            write(mesh, format, opts, &mut w).map_err(werr)?;
            w.flush().map_err(werr)?;
        }
        temps.push((tmp, path.clone()));
    }
    for (tmp, path) in temps {
        // temporary files are created 0600; the results are ordinary files
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = tmp
                .as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644));
        }
        tmp.persist(&path).map_err(|e| Error::Write {
            path: path.clone(),
            source: e.error,
        })?;
    }
    Ok(())
}
