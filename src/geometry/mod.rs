//! Geometry the mesher works on: surfaces and curves behind one trait each, B-splines
//! evaluated on the stack, the face (surface, vertices, edges, loops) and its boundary sampled
//! in (u,v) with arc-length tables.

pub mod basis;
pub mod closed;
pub mod geom;
pub mod model;
pub mod param;
pub mod placed;
pub mod sphere;
pub mod spline;
