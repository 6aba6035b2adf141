//! The one error type: every variant names the culprit (file, line, face, weld).

use std::path::PathBuf;

/// Unusable input. Non-convergence and unmet constraints are data in the report, not errors.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {what}", path.display())]
    Step { path: PathBuf, what: String },
    #[error("{}: {face}: {what}", path.display())]
    Face {
        path: PathBuf,
        face: String,
        what: String,
    },
    #[error("{face}: {what}")]
    Unmappable { face: String, what: String },
    #[error("{}:{line}: {what}", path.display())]
    WeldFile {
        path: PathBuf,
        line: usize,
        what: String,
    },
    #[error("{face}: weld {weld}: {what}")]
    Weld {
        face: String,
        weld: String,
        what: String,
    },
    #[error("{0}")]
    Options(String),
    /// A face's mesh would be larger than `MeshOptions::max_nodes`.
    #[error("{face}: the mesh would have {nodes} nodes, more than the limit of {max} (use a larger size)")]
    TooManyNodes {
        face: String,
        nodes: usize,
        max: usize,
    },
    /// A face's meshing panicked: a bug, caught so that the other faces go on.
    #[error("{face}: internal error ({what}); please report it with the input file")]
    Internal { face: String, what: String },
    /// Another error, with the file it happened in.
    #[error("{}: {source}", path.display())]
    InFile { path: PathBuf, source: Box<Error> },
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl Error {
    /// Exit code: 3 for a face that cannot be meshed, 2 for bad arguments or input.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Unmappable { .. } | Error::Internal { .. } => 3,
            Error::InFile { source, .. } => source.exit_code(),
            _ => 2,
        }
    }

    /// true for errors about a face or weld that do not name their file yet.
    pub fn needs_file(&self) -> bool {
        matches!(
            self,
            Error::Unmappable { .. }
                | Error::Weld { .. }
                | Error::Internal { .. }
                | Error::TooManyNodes { .. }
                | Error::Options(_)
        )
    }

    /// Name the file an error about a face or weld happened in (once).
    pub fn in_file(self, path: &std::path::Path) -> Error {
        if self.needs_file() {
            Error::InFile {
                path: path.into(),
                source: Box::new(self),
            }
        } else {
            self
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// The message a caught panic carried.
pub fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}
