//! Boundary-blended TFI (eqns 20-21, the "intersection of lines" form of docs/method.md).

use crate::coons::Coons;
use crate::geom::FaceSurface;
use crate::model::Face;
use glam::{DVec2, DVec3};

/// Node parameters on the four sides: `p`, `q` have m+1 entries, `r`, `s` have n+1.
#[derive(Clone, Debug)]
pub struct SideParams {
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub r: Vec<f64>,
    pub s: Vec<f64>,
}

/// A structured grid of (m+1) × (n+1) nodes, row-major with i along s fastest.
#[derive(Clone, Debug)]
pub struct Grid {
    pub m: usize,
    pub n: usize,
    pub uv: Vec<DVec2>,
    pub xyz: Vec<DVec3>,
    /// Unit surface normal (of the parametrisation) at each node.
    pub nrm: Vec<DVec3>,
}

impl Grid {
    #[inline]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        j * (self.m + 1) + i
    }
}

/// The blended Coons parameters of node (i, j), eqn 21:
/// `s = (u1 + v1 (u2 − u1)) / (1 − (u2 − u1)(v2 − v1))`, `t = v1 + s (v2 − v1)`.
#[inline]
pub fn blended_st(u1: f64, u2: f64, v1: f64, v2: f64) -> DVec2 {
    let du = u2 - u1;
    let dv = v2 - v1;
    let s = (u1 + v1 * du) / (1.0 - du * dv);
    DVec2::new(s, v1 + s * dv)
}

/// Build the grid; boundary nodes are evaluated exactly on their CAD curves, interior nodes by
/// E(s,t) mapped through the surface. Rows are computed in parallel.
pub fn tfi(coons: &Coons, sp: &SideParams, surf: &dyn FaceSurface, face: Option<&Face>) -> Grid {
    use rayon::prelude::*;
    let m = sp.p.len() - 1;
    let n = sp.r.len() - 1;
    let count = (m + 1) * (n + 1);
    let mut uv = vec![DVec2::ZERO; count];
    let mut xyz = vec![DVec3::ZERO; count];
    let mut nrm = vec![DVec3::ZERO; count];
    // opposite sides with the same parameters (no blending): the sides' points once per
    // column and row, not per node
    let plain = sp.p == sp.q && sp.r == sp.s;
    let (cols, rows): (Vec<[DVec2; 2]>, Vec<[DVec2; 2]>) = if plain {
        (
            sp.p.iter()
                .map(|&s| [coons.p.uv_at(s), coons.q.uv_at(s)])
                .collect(),
            sp.r.iter()
                .map(|&t| [coons.r.uv_at(t), coons.s.uv_at(t)])
                .collect(),
        )
    } else {
        (vec![], vec![])
    };
    // E(s,t) of node (i, j), an interior one
    let interior_uv = |i: usize, j: usize| {
        let (u1, u2, v1, v2) = (sp.p[i], sp.q[i], sp.r[j], sp.s[j]);
        if plain {
            let ([ps, qs], [rt, st]) = (cols[i], rows[j]);
            coons.blend(u1, v1, [ps, qs, rt, st])
        } else {
            let c = blended_st(u1, u2, v1, v2);
            coons.eval(c.x, c.y)
        }
    };
    // a face whose sides are iso-lines of its surface has its interior at the columns' u by
    // the rows' v: the surface evaluates such a row with each column's basis found once
    let us: Vec<f64> = if plain && m >= 2 && n >= 2 {
        (0..=m).map(|i| interior_uv(i, 1).x).collect()
    } else {
        vec![]
    };
    let rows_of = (!us.is_empty()).then(|| surf.grid_rows(&us));
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()));
    let row = |j: usize, uv: &mut [DVec2], xyz: &mut [DVec3], nrm: &mut [DVec3]| {
        if j > 0 && j < n {
            for (i, w) in uv.iter_mut().enumerate().take(m).skip(1) {
                *w = interior_uv(i, j);
            }
            let v = uv[1].y;
            let on_iso = |i: usize| same(uv[i].x, us[i]) && same(uv[i].y, v);
            match rows_of.as_ref().filter(|_| (1..m).all(on_iso)) {
                Some(eval_row) => {
                    eval_row(v, xyz, nrm);
                    for (w, &u) in uv.iter_mut().zip(&us).take(m).skip(1) {
                        *w = DVec2::new(u, v);
                    }
                }
                None => {
                    for i in 1..m {
                        (xyz[i], nrm[i]) = surf.eval_normal(uv[i]);
                    }
                }
            }
        }
        // boundary nodes exactly on their CAD curves
        let edge_row = j == 0 || j == n;
        for i in (0..=m).filter(|&i| edge_row || i == 0 || i == m) {
            let (u1, u2, v1, v2) = (sp.p[i], sp.q[i], sp.r[j], sp.s[j]);
            let (w, p) = if j == 0 {
                coons.p.exact_at(u1, surf, face)
            } else if j == n {
                coons.q.exact_at(u2, surf, face)
            } else if i == 0 {
                coons.r.exact_at(v1, surf, face)
            } else {
                coons.s.exact_at(v2, surf, face)
            };
            uv[i] = w;
            xyz[i] = p;
            nrm[i] = surf.normal(w);
        }
    };
    if count < 4096 {
        for (j, ((u, x), nv)) in uv
            .chunks_mut(m + 1)
            .zip(xyz.chunks_mut(m + 1))
            .zip(nrm.chunks_mut(m + 1))
            .enumerate()
        {
            row(j, u, x, nv);
        }
    } else {
        uv.par_chunks_mut(m + 1)
            .zip(xyz.par_chunks_mut(m + 1))
            .zip(nrm.par_chunks_mut(m + 1))
            .enumerate()
            .for_each(|(j, ((u, x), nv))| row(j, u, x, nv));
    }
    Grid { m, n, uv, xyz, nrm }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blending_reproduces_the_boundary() {
        // on the sides the blended parameters are the side's own
        let st = blended_st(0.3, 0.4, 0.0, 0.0);
        assert!((st - DVec2::new(0.3, 0.0)).length() < 1e-15);
        let st = blended_st(0.3, 0.4, 1.0, 1.0);
        assert!((st - DVec2::new(0.4, 1.0)).length() < 1e-15);
        let st = blended_st(0.0, 0.0, 0.2, 0.6);
        assert!((st - DVec2::new(0.0, 0.2)).length() < 1e-15);
        let st = blended_st(1.0, 1.0, 0.2, 0.6);
        assert!((st - DVec2::new(1.0, 0.6)).length() < 1e-15);
        // equal parameters on opposite sides give the plain (s, t)
        let st = blended_st(0.25, 0.25, 0.7, 0.7);
        assert!((st - DVec2::new(0.25, 0.7)).length() < 1e-15);
    }
}
