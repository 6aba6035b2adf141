//! Placing welds on a face: projection onto the surface, inverse Coons (paper eqns 11-16) and
//! the snap of welds next to a side onto it. Bad welds go through [`WeldSkips`].

use crate::cad::welds::Weld;
use crate::error::Result;
use crate::geometry::geom::{project, FaceSurface};
use crate::report::WeldSkips;
use crate::tfi::coons::Coons;
use glam::{DVec2, DVec3};

/// A weld projected onto the face.
#[derive(Clone, Debug)]
pub struct Placed {
    /// Index into the face's welds.
    pub weld: usize,
    pub uv: DVec2,
    pub point: DVec3,
    /// Distance from the weld to the surface.
    pub offset: f64,
    /// Coons (s, t); zero where no Coons patch was used (3-sided faces).
    pub st: DVec2,
    pub iterations: usize,
    /// Whether its s (index 0) or t (index 1) lies on a side: the weld is nearer that side than
    /// the edge tolerance and takes the boundary node at its foot ([`near_sides`]).
    pub on_side: [bool; 2],
    /// Distance to the nearest of the four sides (3D); infinite where not measured.
    pub edge_distance: f64,
}

/// The message for a weld `distance` from the surface, beyond `weld_tol`.
pub fn off_surface(distance: f64, weld_tol: f64) -> String {
    format!("{distance:.4} from the surface, more than the weld tolerance {weld_tol:.4}")
}

/// Project welds onto the face and find their Coons (s, t); bad ones go to `skips`.
pub fn place_welds(
    surf: &dyn FaceSurface,
    coons: &Coons,
    welds: &[Weld],
    weld_tol: f64,
    skips: &mut WeldSkips,
) -> Result<Vec<Placed>> {
    // seeds: a coarse grid over the face itself, robust on trimmed and periodic faces
    let nseed = 12;
    let seeds: Vec<(DVec2, DVec3)> = (0..=nseed)
        .flat_map(|j| (0..=nseed).map(move |i| (i, j)))
        .map(|(i, j)| {
            let uv = coons.eval(i as f64 / nseed as f64, j as f64 / nseed as f64);
            (uv, surf.eval(uv))
        })
        .collect();
    let mut out = Vec::new();
    for (w, weld) in welds.iter().enumerate() {
        let best = seeds
            .iter()
            .min_by(|a, b| {
                a.1.distance_squared(weld.point)
                    .total_cmp(&b.1.distance_squared(weld.point))
            })
            .map(|s| s.0)
            .unwrap_or(DVec2::ZERO);
        match place_one(surf, coons, weld, best, weld_tol) {
            Ok(mut p) => {
                p.weld = w;
                out.push(p);
            }
            Err(what) => skips.bad(weld, what)?,
        }
    }
    Ok(out)
}

/// One weld: projected from `hint`, inverted to Coons (s, t), inside the face; else why not.
fn place_one(
    surf: &dyn FaceSurface,
    coons: &Coons,
    weld: &Weld,
    hint: DVec2,
    weld_tol: f64,
) -> std::result::Result<Placed, String> {
    let pr = project(surf, weld.point, hint);
    if !pr.converged && pr.distance > weld_tol {
        return Err(format!(
            "point inversion did not converge (residual distance {:.3e})",
            pr.distance
        ));
    }
    if pr.distance > weld_tol {
        return Err(off_surface(pr.distance, weld_tol));
    }
    let inv = coons.inverse(pr.uv);
    if !inv.converged {
        return Err(format!(
            "inverse Coons did not converge (residual {:.3e} in (u,v) after {} iterations)",
            inv.residual, inv.iterations
        ));
    }
    let eps = 1e-9;
    if inv.st.x < -eps || inv.st.y < -eps || inv.st.x > 1.0 + eps || inv.st.y > 1.0 + eps {
        return Err(format!(
            "outside the face (Coons s = {:.4}, t = {:.4}; {:.4} from the surface)",
            inv.st.x, inv.st.y, pr.distance
        ));
    }
    Ok(Placed {
        weld: 0,
        uv: pr.uv,
        point: pr.point,
        offset: pr.distance,
        st: inv.st.clamp(DVec2::ZERO, DVec2::ONE),
        iterations: inv.iterations,
        on_side: [false; 2],
        edge_distance: f64::INFINITY,
    })
}

/// Distance from `p` to the side `chain` (its sampled polyline).
fn distance_to(chain: &crate::geometry::param::Chain, p: DVec3) -> f64 {
    chain.point_at(chain.nearest_fraction(p)).p.distance(p)
}

/// Measure each weld's distance to the four sides. One nearer its nearest side than
/// `edge_tol` is on that side: its coordinate across the side is no soft point (no sliver row),
/// and along the side it takes the exact fraction of its foot, so its node is the boundary node
/// at its foot and its grid line still runs through it. With `corners` (a block of a split
/// face), a foot within `edge_tol` of a side's end is on the corner.
pub fn near_sides(placed: &mut [Placed], coons: &Coons, edge_tol: f64, corners: bool) {
    for pl in placed {
        let d = [&coons.p, &coons.q, &coons.r, &coons.s].map(|c| distance_to(c, pl.point));
        let k = (0..4).min_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap_or(0);
        pl.edge_distance = d[k];
        if d[k] >= edge_tol {
            continue;
        }
        let side = [&coons.p, &coons.q, &coons.r, &coons.s][k];
        let mut foot = side.nearest_fraction(pl.point);
        // on a block (`corners`), a foot this near the side's end is on the corner: on both
        // sides (a block's corner is a point of our cuts, not of the CAD boundary)
        let corner = corners && foot.min(1.0 - foot) * side.length() < edge_tol;
        if corner {
            foot = foot.round();
        }
        match k {
            // P (t = 0) and Q (t = 1): t is on the side, s is the foot's fraction along it
            0 => (pl.st.y, pl.st.x) = (0.0, foot),
            1 => (pl.st.y, pl.st.x) = (1.0, foot),
            // R (s = 0) and S (s = 1)
            2 => (pl.st.x, pl.st.y) = (0.0, foot),
            _ => (pl.st.x, pl.st.y) = (1.0, foot),
        }
        pl.on_side[usize::from(k < 2)] = true;
        if corner {
            pl.on_side[usize::from(k >= 2)] = true;
        }
    }
}

/// Is `x` inside (tol, 1 − tol): a soft point of its own, not on a side?
pub fn interior(x: f64, tol: f64) -> bool {
    x > tol && x < 1.0 - tol
}
