//! Coons bilinear blending in (u,v) (paper eqn 5) and its inverse by damped Newton (eqns 11-16).

use crate::geometry::param::Chain;
use glam::DVec2;

/// A Coons patch over four sides parameterised by normalised 3D arc length.
/// P: bottom A→B (t = 0), Q: top D→C (t = 1), R: left A→D (s = 0), S: right B→C (s = 1).
#[derive(Clone, Debug)]
pub struct Coons {
    pub p: Chain,
    pub q: Chain,
    pub r: Chain,
    pub s: Chain,
    pub a: DVec2,
    pub b: DVec2,
    pub c: DVec2,
    pub d: DVec2,
    /// E at the nodes of the inverse's coarse start grid, made on the first inverse (a hole's
    /// washer box inverts every sample of the hole: 289 evaluations each, before Newton).
    start_grid: std::sync::OnceLock<Vec<DVec2>>,
}

/// Cells along each side of the inverse's coarse start grid.
const START_CELLS: usize = 16;

/// Outcome of an inverse Coons solve.
#[derive(Clone, Copy, Debug)]
pub struct Inverse {
    pub st: DVec2,
    pub iterations: usize,
    /// |E(s,t) − target| in (u,v).
    pub residual: f64,
    pub converged: bool,
}

impl Coons {
    pub fn new(p: Chain, q: Chain, r: Chain, s: Chain) -> Coons {
        let a = p.uv_at(0.0);
        let b = p.uv_at(1.0);
        let c = q.uv_at(1.0);
        let d = q.uv_at(0.0);
        Coons {
            p,
            q,
            r,
            s,
            a,
            b,
            c,
            d,
            start_grid: std::sync::OnceLock::new(),
        }
    }

    /// E(s,t), eqn 5 in the form of docs/method.md, "Coons map".
    #[inline]
    pub fn eval(&self, s: f64, t: f64) -> DVec2 {
        let (ps, qs) = (self.p.uv_at(s), self.q.uv_at(s));
        let (rt, st) = (self.r.uv_at(t), self.s.uv_at(t));
        self.blend(s, t, [ps, qs, rt, st])
    }

    /// E(s,t) from the sides' points P(s), Q(s), R(t), S(t) (eqn 10): a grid whose lines
    /// share their parameters on opposite sides finds them once per row and column.
    #[inline]
    pub fn blend(&self, s: f64, t: f64, [ps, qs, rt, st]: [DVec2; 4]) -> DVec2 {
        (1.0 - t) * ps + t * qs + (1.0 - s) * rt + s * st
            - ((1.0 - s) * (1.0 - t) * self.a
                + s * (1.0 - t) * self.b
                + s * t * self.c
                + (1.0 - s) * t * self.d)
    }

    /// E(s,t) with its analytic partial derivatives ∂E/∂s, ∂E/∂t (eqns 12-13).
    #[inline]
    pub fn eval_jacobian(&self, s: f64, t: f64) -> (DVec2, DVec2, DVec2) {
        let (ps, dps) = self.p.uv_and_tangent(s);
        let (qs, dqs) = self.q.uv_and_tangent(s);
        let (rt, drt) = self.r.uv_and_tangent(t);
        let (st, dst) = self.s.uv_and_tangent(t);
        let e = (1.0 - t) * ps + t * qs + (1.0 - s) * rt + s * st
            - ((1.0 - s) * (1.0 - t) * self.a
                + s * (1.0 - t) * self.b
                + s * t * self.c
                + (1.0 - s) * t * self.d);
        let es = (1.0 - t) * dps + t * dqs - rt + st
            - (-(1.0 - t) * self.a + (1.0 - t) * self.b + t * self.c - t * self.d);
        let et = -ps + qs + (1.0 - s) * drt + s * dst
            - (-(1.0 - s) * self.a - s * self.b + s * self.c + (1.0 - s) * self.d);
        (e, es, et)
    }

    /// Diagonal of the (u,v) bounding box of the corners and side samples: the scale of tolerances.
    pub fn uv_size(&self) -> f64 {
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for ch in [&self.p, &self.q, &self.r, &self.s] {
            for p in &ch.pts {
                lo = lo.min(p.uv);
                hi = hi.max(p.uv);
            }
        }
        (hi - lo).length()
    }

    /// Solve E(s,t) = target by Newton from the best node of a coarse grid (eqns 14-16); the step
    /// is halved while the residual grows; stops when the step² < 1e-20 or the residual is below
    /// 1e-12 of the face's (u,v) size.
    pub fn inverse(&self, target: DVec2) -> Inverse {
        let size = self.uv_size().max(f64::MIN_POSITIVE);
        let n = START_CELLS;
        let node = |i: usize, j: usize| DVec2::new(i as f64 / n as f64, j as f64 / n as f64);
        let grid = self.start_grid.get_or_init(|| {
            (0..=n)
                .flat_map(|i| (0..=n).map(move |j| (i, j)))
                .map(|(i, j)| {
                    let c = node(i, j);
                    self.eval(c.x, c.y)
                })
                .collect()
        });
        let mut st = DVec2::new(0.5, 0.5);
        let mut best = f64::INFINITY;
        for (k, e) in grid.iter().enumerate() {
            let d = e.distance_squared(target);
            if d < best {
                best = d;
                st = node(k / (n + 1), k % (n + 1));
            }
        }
        let (mut e, mut es, mut et) = self.eval_jacobian(st.x, st.y);
        let mut res = (e - target).length();
        let mut iterations = 0;
        let mut converged = res <= 1e-12 * size;
        while !converged && iterations < 100 {
            iterations += 1;
            let f = e - target;
            let det = es.x * et.y - et.x * es.y;
            if det.abs() < 1e-300 {
                break;
            }
            // eqn 14: Δs = (−J22 f + J12 g)/|J|, Δt = (J21 f − J11 g)/|J|
            let step = DVec2::new(-et.y * f.x + et.x * f.y, es.y * f.x - es.x * f.y) / det;
            let mut lambda = 1.0;
            let mut next = st + step;
            let (mut ne, mut nes, mut net) = self.eval_jacobian(next.x, next.y);
            let mut nres = (ne - target).length();
            while nres > res && lambda > 1e-8 {
                lambda *= 0.5;
                next = st + step * lambda;
                (ne, nes, net) = self.eval_jacobian(next.x, next.y);
                nres = (ne - target).length();
            }
            let moved2 = (next - st).length_squared();
            st = next;
            (e, es, et) = (ne, nes, net);
            res = nres;
            // eqn 16
            if moved2 < 1e-20 || res <= 1e-12 * size {
                converged = res <= 1e-9 * size;
                break;
            }
        }
        Inverse {
            st,
            iterations,
            residual: res,
            converged,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::param::BPoint;
    use glam::DVec3;

    fn line(a: DVec2, b: DVec2) -> Chain {
        let pts = (0..=8)
            .map(|k| {
                let uv = a.lerp(b, k as f64 / 8.0);
                BPoint {
                    uv,
                    p: DVec3::new(uv.x, uv.y, 0.0),
                    seg: None,
                }
            })
            .collect();
        Chain::new(pts)
    }

    fn quad(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Coons {
        Coons::new(line(a, b), line(d, c), line(a, d), line(b, c))
    }

    #[test]
    fn unit_square_is_identity() {
        let c = quad(
            DVec2::ZERO,
            DVec2::new(1.0, 0.0),
            DVec2::ONE,
            DVec2::new(0.0, 1.0),
        );
        let e = c.eval(0.3, 0.8);
        assert!((e - DVec2::new(0.3, 0.8)).length() < 1e-15);
    }

    #[test]
    fn inverse_recovers_bilinear_parameters() {
        let c = quad(
            DVec2::ZERO,
            DVec2::new(4.0, 0.5),
            DVec2::new(5.0, 3.0),
            DVec2::new(-0.5, 2.0),
        );
        for &(s, t) in &[(0.1, 0.2), (0.77, 0.31), (0.5, 0.99), (0.0, 0.0)] {
            let inv = c.inverse(c.eval(s, t));
            assert!(inv.converged, "{inv:?}");
            assert!((inv.st - DVec2::new(s, t)).length() < 1e-10, "{inv:?}");
        }
    }
}
