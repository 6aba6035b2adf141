//! Boundary-blended TFI (eqns 20-21, the "intersection of lines" form of docs/method.md).

use crate::geometry::geom::FaceSurface;
use crate::geometry::model::Face;
pub use crate::mesh::Grid;
use crate::tfi::coons::Coons;
use glam::{DVec2, DVec3};

/// Node parameters on the four sides: `p`, `q` have m+1 entries, `r`, `s` have n+1.
#[derive(Clone, Debug)]
pub struct SideParams {
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub r: Vec<f64>,
    pub s: Vec<f64>,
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

/// Boundary-blended TFI over one face's side parameters, made a row at a time: what
/// [`tfi`] fills a whole grid with, and what a streamed writer asks for a band of rows at a
/// time (docs/ARCHITECTURE.md, "Streaming").
pub struct Tfi<'a> {
    coons: &'a Coons,
    sp: &'a SideParams,
    surf: &'a dyn FaceSurface,
    face: Option<&'a Face>,
    /// Opposite sides with the same parameters (no blending).
    plain: bool,
    /// Unblended: the sides' points once per column ([P, Q]) and row ([R, S]), not per node.
    cols: Vec<[DVec2; 2]>,
    rows: Vec<[DVec2; 2]>,
    /// Unblended with an interior: the columns' u, for rows evaluated along iso-lines.
    us: Vec<f64>,
}

/// A surface's evaluator of a grid row at one v over fixed columns ([`FaceSurface::grid_rows`]).
pub type RowEval<'t> = Box<dyn Fn(f64, &mut [DVec3], &mut [DVec3]) + Sync + 't>;

/// A row's (u,v), points and normals, as the rows of a grid are split for [`tfi`].
type RowOut<'g> = ((&'g mut [DVec2], &'g mut [DVec3]), &'g mut [DVec3]);

/// A [`Tfi`]'s row maker (it holds the surface's row evaluator, which borrows the columns).
pub struct TfiRows<'t> {
    tfi: &'t Tfi<'t>,
    eval_row: Option<RowEval<'t>>,
}

impl<'a> Tfi<'a> {
    pub fn new(
        coons: &'a Coons,
        sp: &'a SideParams,
        surf: &'a dyn FaceSurface,
        face: Option<&'a Face>,
    ) -> Self {
        let plain = sp.p == sp.q && sp.r == sp.s;
        let (cols, rows) = if plain {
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
        let mut tfi = Tfi {
            coons,
            sp,
            surf,
            face,
            plain,
            cols,
            rows,
            us: vec![],
        };
        // a face whose sides are iso-lines of its surface has its interior at the columns' u
        // by the rows' v: the surface evaluates such a row with each column's basis found once
        let (m, n) = (tfi.m(), tfi.n());
        if plain && m >= 2 && n >= 2 {
            tfi.us = (0..=m).map(|i| tfi.interior_uv(i, 1).x).collect();
        }
        tfi
    }

    /// Quads along s (P/Q); there are m + 1 nodes a row.
    pub fn m(&self) -> usize {
        self.sp.p.len() - 1
    }

    /// Quads along t (R/S); there are n + 1 rows.
    pub fn n(&self) -> usize {
        self.sp.r.len() - 1
    }

    /// E(s,t) of node (i, j), an interior one.
    fn interior_uv(&self, i: usize, j: usize) -> DVec2 {
        let sp = self.sp;
        let (u1, u2, v1, v2) = (sp.p[i], sp.q[i], sp.r[j], sp.s[j]);
        if self.plain {
            let ([ps, qs], [rt, st]) = (self.cols[i], self.rows[j]);
            self.coons.blend(u1, v1, [ps, qs, rt, st])
        } else {
            let c = blended_st(u1, u2, v1, v2);
            self.coons.eval(c.x, c.y)
        }
    }

    pub fn rows(&self) -> TfiRows<'_> {
        TfiRows {
            tfi: self,
            eval_row: (!self.us.is_empty()).then(|| self.surf.grid_rows(&self.us)),
        }
    }
}

impl TfiRows<'_> {
    /// Row `j`'s (u,v), points and unit normals (of the parametrisation): boundary nodes
    /// exactly on their CAD curves, interior nodes by E(s,t) mapped through the surface.
    pub fn row(&self, j: usize, uv: &mut [DVec2], xyz: &mut [DVec3], nrm: &mut [DVec3]) {
        let t = self.tfi;
        let (m, n, sp, surf, us) = (t.m(), t.n(), t.sp, t.surf, &t.us);
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()));
        if j > 0 && j < n {
            for (i, w) in uv.iter_mut().enumerate().take(m).skip(1) {
                *w = t.interior_uv(i, j);
            }
            let v = uv[1].y;
            let on_iso = |i: usize| same(uv[i].x, us[i]) && same(uv[i].y, v);
            match self.eval_row.as_ref().filter(|_| (1..m).all(on_iso)) {
                Some(eval_row) => {
                    eval_row(v, xyz, nrm);
                    for (w, &u) in uv.iter_mut().zip(us).take(m).skip(1) {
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
                t.coons.p.exact_at(u1, surf, t.face)
            } else if j == n {
                t.coons.q.exact_at(u2, surf, t.face)
            } else if i == 0 {
                t.coons.r.exact_at(v1, surf, t.face)
            } else {
                t.coons.s.exact_at(v2, surf, t.face)
            };
            uv[i] = w;
            xyz[i] = p;
            nrm[i] = surf.normal(w);
        }
    }
}

/// Build the grid ([`Tfi`]); rows are computed in parallel.
pub fn tfi(coons: &Coons, sp: &SideParams, surf: &dyn FaceSurface, face: Option<&Face>) -> Grid {
    use rayon::prelude::*;
    let t = Tfi::new(coons, sp, surf, face);
    let (m, n) = (t.m(), t.n());
    let count = (m + 1) * (n + 1);
    let mut uv = vec![DVec2::ZERO; count];
    let mut xyz = vec![DVec3::ZERO; count];
    let mut nrm = vec![DVec3::ZERO; count];
    let rows = t.rows();
    let row = |(j, ((u, x), nv)): (usize, RowOut)| rows.row(j, u, x, nv);
    if count < 4096 {
        uv.chunks_mut(m + 1)
            .zip(xyz.chunks_mut(m + 1))
            .zip(nrm.chunks_mut(m + 1))
            .enumerate()
            .for_each(row);
    } else {
        uv.par_chunks_mut(m + 1)
            .zip(xyz.par_chunks_mut(m + 1))
            .zip(nrm.par_chunks_mut(m + 1))
            .enumerate()
            .for_each(row);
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
