//! The commands of the binary: `mesh`, `batch`, `inspect` over the library's
//! [`weldmap::mesh_shell`], and `sweep` over [`weldmap::solid::mesh_solid`]. Arguments are checked by [`args`] before any file is read.

pub mod args;
pub mod assembly;
pub mod batch;
pub mod inspect;
pub mod mesh;
pub mod sweep;

use weldmap::Error;

/// println! that does not panic when stdout is closed (`weldmap ... | head`).
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// print! likewise.
macro_rules! out_part {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($t)*);
    }};
}
pub(crate) use {out, out_part};

/// An error as the command-line user reads it: the library names its limits by their
/// `MeshOptions` fields, the user knows them as flags.
pub fn message(e: &Error) -> String {
    match e {
        Error::InFile { path, source } => format!("{}: {}", path.display(), message(source)),
        Error::TooManyNodes { face, nodes, max } => format!(
            "{face}: the mesh would have {nodes} nodes, more than --max-nodes {max} (use a larger --size)"
        ),
        e => e.to_string(),
    }
}

/// [`message`] of an error that happened in `path`, naming the file once.
pub fn message_in(e: &Error, path: &std::path::Path) -> String {
    if e.needs_file() {
        format!("{}: {}", path.display(), message(e))
    } else {
        message(e)
    }
}

pub use weldmap::job::dropped_line;
