//! weldmap: structured quad meshes of CAD faces whose grid lines pass through spot welds.
//!
//! The pipeline runs one way: STEP faces ([`step`]) → four logical sides ([`sides`]) → boundary
//! curves in (u,v) with arc-length tables ([`param`]) → welds projected and inverted to Coons
//! (s,t) by Newton ([`welds`], [`coons`], paper eqns 11-16) → soft points reflected onto the sides,
//! merged, and the boundary re-seeded ([`seeding`], eqns 17-19) → boundary-blended TFI ([`grid`],
//! eqns 20-21) → exact snap ([`snap`]) → 3D quads ([`mesh`]) → quality ([`quality`], eqn 22) →
//! files ([`export`]). [`pipeline`] alone chains the stages.

pub mod coons;
pub mod error;
pub mod export;
pub mod fill;
pub mod geom;
pub mod grid;
pub mod mesh;
pub mod model;
pub mod param;
pub mod pipeline;
pub mod quality;
pub mod seeding;
pub mod sides;
pub mod snap;
pub mod spline;
pub mod step;
pub mod svg;
pub mod welds;

pub use error::{Error, Result};
pub use mesh::QuadMesh;
pub use pipeline::{mesh_face, FaceReport, MeshOptions, Method};
