//! Writers, one module per format; the format follows the output file's extension.

pub mod obj;

use crate::error::{Error, Result};
use crate::mesh::QuadMesh;
use std::io::Write;
use std::path::Path;

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Obj,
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
            other => Err(Error::Options(format!(
                "{}: unknown output format '{}' (known: .obj)",
                path.display(),
                other.unwrap_or("")
            ))),
        }
    }
}

/// Write a mesh in `format`.
pub fn write(mesh: &QuadMesh, format: Format, out: &mut dyn Write) -> std::io::Result<()> {
    match format {
        Format::Obj => obj::write(mesh, out),
    }
}

/// Write every output to a temporary file beside its target, then rename them all: on any
/// error nothing of the run is left behind.
/// `extra` are further files (report, picture) already rendered, committed with the meshes.
pub fn write_all(
    mesh: &QuadMesh,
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
            write(mesh, format, &mut w).map_err(werr)?;
            w.flush().map_err(werr)?;
        }
        temps.push((tmp, path.clone()));
    }
    for (tmp, path) in temps {
        tmp.persist(&path).map_err(|e| Error::Write {
            path: path.clone(),
            source: e.error,
        })?;
    }
    Ok(())
}
