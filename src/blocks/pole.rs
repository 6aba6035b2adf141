//! Sphere faces through or round a pole, in a chart without one (docs/method.md, "Poles").
//!
//! In a sphere's (longitude, latitude) a pole is a whole parameter line. A cap written as one
//! circle winds round the surface instead of closing; written with a seam to the pole
//! (OpenCASCADE's way) it closes with no area; a boundary through a pole jumps along that line
//! unsampled. Such a face is given [`SphereChart`] round the middle of its boundary, where it
//! is a plain region of the plane: a cap is a disc, a seam both ways is dropped.

use crate::geometry::model::{Face, LoopEdge};
use crate::geometry::param::{sample_loops, SampledLoop};
use crate::geometry::sphere::{fit, regular_normal, SphereChart};
use glam::{DVec2, DVec3};
use std::sync::Arc;

/// Does any sample of the loop lie where a parameter line collapses (a pole)?
fn touches_pole(face: &Face, lp: &SampledLoop) -> bool {
    lp.pts.iter().step_by(4).any(|b| {
        let d = face.surface.derivs(b.uv);
        let (u, v) = (d.su.length(), d.sv.length());
        u.min(v) <= 1e-6 * u.max(v)
    })
}

/// Whether the surface's own normal `Su × Sv` looks away from the sphere's centre (+1) or
/// towards it (−1), taken on the latitude line 0 (the equator of a STEP sphere's parameters,
/// which past a pole turn over).
fn principal_sense(face: &Face, near: &[DVec2], centre: DVec3) -> Option<f64> {
    let periodic_u = face.surface.periods().0.is_some();
    near.iter().find_map(|&uv| {
        let on = if periodic_u {
            DVec2::new(uv.x, 0.0)
        } else {
            DVec2::new(0.0, uv.y)
        };
        let d = face.surface.derivs(on);
        regular_normal(&d).map(|n| n.dot(d.p - centre).signum())
    })
}

/// The face in a sphere chart when it is a sphere face whose loops do not map in its own
/// parameters; None for any other face, or when the chart does not take it either.
pub fn charted(face: &Face) -> Option<Face> {
    let (pu, pv) = face.surface.periods();
    if pu.is_none() && pv.is_none() {
        return None;
    }
    let loops = sample_loops(face);
    let all: Vec<DVec2> = loops
        .iter()
        .flat_map(|l| l.pts.iter().map(|b| b.uv))
        .collect();
    let scale = |l: &SampledLoop| {
        l.pts
            .iter()
            .map(|b| b.uv.length_squared())
            .fold(1.0, f64::max)
    };
    let clean = loops
        .iter()
        .all(|l| l.closes && l.area.abs() > 1e-12 * scale(l) && !touches_pole(face, l));
    if clean || all.is_empty() {
        return None;
    }
    let (centre, radius) = fit(&face.surface, &all)?;
    // the loops' area vector points along the outward normal at the face's middle
    let mut area = DVec3::ZERO;
    for l in &loops {
        let n = l.pts.len();
        for k in 0..n {
            area += (l.pts[k].p - centre).cross(l.pts[(k + 1) % n].p - centre);
        }
    }
    if area.length() <= 1e-9 * radius * radius {
        return None;
    }
    // +1 when the face's outward side looks away from the centre
    let away = principal_sense(face, &all, centre)? * if face.orientation { 1.0 } else { -1.0 };
    let chart = SphereChart::new(centre, radius, away * area);
    // the antipode is the chart's one singular point: the face keeps well away from it
    let reach = chart.reach(0.9 * std::f64::consts::PI);
    // a seam (an edge used both ways in one loop) and an edge of no length go
    let kept: Vec<Vec<LoopEdge>> = face
        .loops
        .iter()
        .zip(&loops)
        .map(|(lp, sl)| {
            lp.iter()
                .enumerate()
                .filter(|&(k, le)| {
                    lp.iter().filter(|o| o.edge == le.edge).count() == 1
                        && sampled_length(sl, k) > 1e-9 * radius
                })
                .map(|(_, le)| *le)
                .collect::<Vec<_>>()
        })
        .filter(|lp| !lp.is_empty())
        .collect();
    if kept.is_empty() {
        return None;
    }
    let out = Face {
        surface: Arc::new(chart),
        loops: kept,
        // the chart's normal points out of the sphere
        orientation: away > 0.0,
        sampled: Default::default(),
        ..face.clone()
    };
    let ok = sample_loops(&out).iter().all(|l| {
        l.closes
            && l.area.abs() > 1e-9 * radius * radius
            && l.pts.iter().all(|b| b.uv.length() < reach)
    });
    ok.then_some(out)
}

/// The 3D length of loop edge `k` as sampled.
fn sampled_length(l: &SampledLoop, k: usize) -> f64 {
    let n = l.pts.len();
    let (a, z) = (l.vertex_at[k], l.vertex_at.get(k + 1).copied().unwrap_or(n));
    (a..z)
        .map(|i| l.pts[i].p.distance(l.pts[(i + 1) % n].p))
        .sum()
}
