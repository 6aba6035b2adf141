//! A CAD face as the mesher sees it: a surface and loops of oriented edges.

use crate::geometry::geom::{EdgeCurve, FaceSurface};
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
    /// How far the file allows an edge to lie off its surface (its
    /// UNCERTAINTY_MEASURE_WITH_UNIT, model units; 0 when it states none).
    pub tolerance: f64,
    /// A block of a face split for meshing (docs/method.md, "Blocks"): (block number from 1, blocks).
    pub block: Option<(usize, usize)>,
    /// A block's four corners, known from how it was built (indices of its loop's vertices,
    /// in loop order); corner picking by angle decides for faces without them.
    pub corners: Option<[usize; 4]>,
    /// The face's loops sampled and inverted onto its surface, made on first use
    /// (`param::sample_loops`): the boundary analysis, the block split, the weld outlines and
    /// the counts all read the same samples. A face is not changed once built.
    pub sampled: Memo,
}

/// A value made once on first use and kept (type-erased, so that the module that makes it
/// need not be known here).
#[derive(Clone, Default)]
pub struct Memo(std::sync::OnceLock<Arc<dyn std::any::Any + Send + Sync>>);

impl Memo {
    /// The kept value, made by `make` the first time; None if it was kept as another type.
    pub fn get_or_make<T: std::any::Any + Send + Sync>(
        &self,
        make: impl FnOnce() -> T,
    ) -> Option<&T> {
        self.0.get_or_init(|| Arc::new(make())).downcast_ref::<T>()
    }
}

impl Face {
    /// "face 3 (STEP #17)" — how errors and reports name a face.
    pub fn label(&self) -> String {
        let face = match self.step_id {
            Some(id) => format!("face {} (STEP #{})", self.index, id),
            None => format!("face {}", self.index),
        };
        match self.block {
            Some((k, n)) => format!("{face} block {k}/{n}"),
            None => face,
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

impl Face {
    /// A face built in code with truck-modeling (its oriented surface and boundary wires).
    pub fn from_truck(face: &truck_modeling::Face, index: usize) -> Face {
        use crate::geometry::geom::{v3, TruckCurve, TruckSurface};
        use truck_modeling::Surface;
        let surface = face.oriented_surface();
        let clamp = !matches!(surface, Surface::Plane(_) | Surface::RevolutedCurve(_));
        let kind = match surface {
            Surface::Plane(_) => "PLANE",
            Surface::BSplineSurface(_) => "B_SPLINE_SURFACE",
            Surface::NurbsSurface(_) => "NURBS_SURFACE",
            Surface::RevolutedCurve(_) => "SURFACE_OF_REVOLUTION",
        };
        let mut vertices = Vec::new();
        let mut ids: std::collections::HashMap<truck_modeling::VertexID, usize> =
            Default::default();
        let mut vid = |v: &truck_modeling::Vertex, vertices: &mut Vec<DVec3>| {
            *ids.entry(v.id()).or_insert_with(|| {
                vertices.push(v3(v.point()));
                vertices.len() - 1
            })
        };
        let mut edges = Vec::new();
        let mut loops = Vec::new();
        for wire in face.boundaries() {
            let mut lp = Vec::new();
            for e in wire.edge_iter() {
                let (a, b) = (vid(e.front(), &mut vertices), vid(e.back(), &mut vertices));
                edges.push(Edge {
                    curve: Arc::new(TruckCurve(e.oriented_curve())),
                    vertices: (a, b),
                });
                lp.push(LoopEdge {
                    edge: edges.len() - 1,
                    forward: true,
                });
            }
            loops.push(lp);
        }
        Face {
            index,
            step_id: None,
            kind: kind.into(),
            surface: Arc::new(TruckSurface::new(surface, clamp)),
            vertices,
            edges,
            loops,
            orientation: true,
            tolerance: 0.0,
            block: None,
            corners: None,
            sampled: Memo::default(),
        }
    }
}
