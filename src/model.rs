//! A CAD face as the mesher sees it: a surface and loops of oriented edges.

use crate::geom::{EdgeCurve, FaceSurface};
use glam::DVec3;
use std::sync::Arc;

/// One CAD edge: a 3D curve between two vertices.
#[derive(Clone)]
pub struct Edge {
    pub curve: Arc<dyn EdgeCurve>,
    /// Vertex indices (start, end) within the face's vertex list.
    pub vertices: (usize, usize),
}

/// An edge used in a loop, forward or reversed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoopEdge {
    pub edge: usize,
    pub forward: bool,
}

/// A face: surface, vertices, edges and the boundary loops (outer and inner, not yet told apart).
#[derive(Clone)]
pub struct Face {
    /// 0-based index of the face in its file.
    pub index: usize,
    /// STEP entity id of the ADVANCED_FACE, when read from STEP.
    pub step_id: Option<u64>,
    /// Surface kind, for `inspect` ("PLANE", "B_SPLINE_SURFACE", ...).
    pub kind: String,
    pub surface: Arc<dyn FaceSurface>,
    pub vertices: Vec<DVec3>,
    pub edges: Vec<Edge>,
    pub loops: Vec<Vec<LoopEdge>>,
    /// false when the face's outward side is opposite to the surface normal.
    pub orientation: bool,
}

impl Face {
    /// "face 3 (STEP #17)" — how errors and reports name a face.
    pub fn label(&self) -> String {
        match self.step_id {
            Some(id) => format!("face {} (STEP #{})", self.index, id),
            None => format!("face {}", self.index),
        }
    }

    /// Start and end points of an oriented loop edge.
    pub fn loop_edge_ends(&self, le: LoopEdge) -> (usize, usize) {
        let (a, b) = self.edges[le.edge].vertices;
        if le.forward {
            (a, b)
        } else {
            (b, a)
        }
    }
}
