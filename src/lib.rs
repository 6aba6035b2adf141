//! weldmap: structured quad meshes of CAD faces whose grid lines pass through spot welds.
//!
//! The pipeline runs one way, and the folders are its stages (docs/ARCHITECTURE.md): STEP
//! faces ([`cad::step`]) → four logical sides ([`tfi::sides`]) → boundary curves in (u,v) with
//! arc-length tables ([`geometry::param`]) → welds projected and inverted to Coons (s,t) by
//! Newton ([`face::welds`], [`tfi::coons`], paper eqns 11-16) → soft points reflected onto the
//! sides, merged, and the boundary re-seeded ([`tfi::seeding`], [`tfi::counts`], eqns 17-19) →
//! boundary-blended TFI ([`tfi::grid`], eqns 20-21) → exact snap → 3D quads ([`mesh`]) →
//! quality ([`mesh::quality`], eqn 22) → files ([`export`]). [`face`] chains the stages for one
//! face; [`blocks`] splits faces into mapped blocks; [`shell`] plans the counts of a whole
//! shell, meshes every face, fills those that cannot be mapped ([`face::fill`]) and merges
//! shared nodes; [`solid`] and [`assembly`] build on it. [`shell::mesh_shell`] is the whole
//! job for a file's faces:
//!
//! ```
//! # fn main() -> weldmap::Result<()> {
//! use std::path::Path;
//! let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
//! let model = weldmap::step::read(&models.join("hat_channel.step"))?;
//! let welds = weldmap::welds::read(&models.join("hat_channel_welds.csv"))?;
//! let faces: Vec<_> = model.faces.iter().collect();
//! let opts = weldmap::MeshOptions {
//!     size: Some(5.0),
//!     method: weldmap::Method::Constrained,
//!     ..Default::default()
//! };
//! let shell = weldmap::mesh_shell(&faces, &welds, &opts)?;
//! assert!(shell.failed.is_empty());
//! assert_eq!(shell.reports.iter().map(|r| r.welds.len()).sum::<usize>(), welds.len());
//! # Ok(())
//! # }
//! ```

// The stages, in the order data flows through them (docs/ARCHITECTURE.md).
pub mod assembly;
pub mod blocks;
pub mod cad;
pub mod export;
pub mod face;
pub mod geometry;
pub mod mesh;
pub mod sheet;
pub mod shell;
pub mod solid;
pub mod tfi;
pub mod util;

// A run from files to a mesh and its report, for the binary and the Python package.
pub mod job;

pub mod error;
pub mod options;
pub mod report;

// Each stage's modules under the names they had before the stages were folders, so that
// `weldmap::step`, `weldmap::quality` and the rest are the same API as before.
pub use cad::{panels, step, stepscan, truck_json, units, welds};
pub use export::svg;
pub use face::fill;
pub use geometry::{geom, model, param, spline};
pub use mesh::{colour, quality};
pub use tfi::{coons, counts, grid, seeding, sides, smooth, snap};
pub use util::{par, unionfind};

pub use error::{Error, Result};
pub use face::{mesh_face, FacePlan};
pub use mesh::QuadMesh;
pub use options::{MeshOptions, Method, Tolerances};
pub use report::{FaceReport, FaceStatus, WeldReport};
pub use sheet::mesh_sheet;
pub use shell::{mesh_shell, ShellMesh};
