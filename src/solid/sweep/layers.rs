//! The interior nodes of a sweep's layers (docs/method.md, "Sweeps"): each layer's boundary is
//! the walls' row there; its inside is the source's (and the target's) inside carried by the
//! least-squares affine map between the two boundaries, plus the boundary residuals spread by
//! inverse-distance weights, blended from both ends by the layer's place along the sweep.

use glam::{DMat3, DVec3};
use rayon::prelude::*;

/// The least-squares affine map x ↦ c' + M (x − c) taking one loop of points to another, the
/// direction normal to the loops (their area vectors) held by a penalty so that flat loops
/// fix it (method.md, "Sweeps", the layer map).
#[derive(Clone, Copy, Debug)]
pub struct Affine {
    from: DVec3,
    to: DVec3,
    m: DMat3,
}

/// Centroid and area vector (½ Σ p_a × p_b over the oriented segments) of a set of loops.
fn centroid_area(p: &[DVec3], segments: &[[usize; 2]]) -> (DVec3, DVec3) {
    let c = p.iter().sum::<DVec3>() / p.len().max(1) as f64;
    let a = segments
        .iter()
        .map(|&[i, j]| (p[i] - c).cross(p[j] - c))
        .sum::<DVec3>()
        * 0.5;
    (c, a)
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

impl Affine {
    /// The map taking `from[b]` nearest to `to[b]` over all `b` (least squares), loops given
    /// by their oriented `segments`.
    pub fn fit(from: &[DVec3], to: &[DVec3], segments: &[[usize; 2]]) -> Affine {
        let (cf, af) = centroid_area(from, segments);
        let (ct, at) = centroid_area(to, segments);
        let mut g = DMat3::ZERO;
        let mut r = DMat3::ZERO;
        let mut spread = 0.0;
        for (p, q) in from.iter().zip(to) {
            let (a, d) = (*p - cf, *q - ct);
            g += outer(a, a);
            r += outer(d, a);
            spread += a.length_squared();
        }
        let (lf, lt) = (af.length(), at.length());
        if lf > 0.0 && lt > 0.0 {
            let (nf, nt) = (af / lf, at / lt);
            let scale = (lt / lf).sqrt();
            g += outer(nf, nf) * spread;
            r += outer(nt, nf) * (spread * scale);
        }
        let m = if g.determinant().abs() > 1e-300 {
            r * g.inverse()
        } else {
            DMat3::IDENTITY
        };
        Affine {
            from: cf,
            to: ct,
            m,
        }
    }

    pub fn apply(&self, p: DVec3) -> DVec3 {
        self.to + self.m * (p - self.from)
    }
}

/// One end's maps to every layer: the affine fit from that end's boundary to layer k's and
/// the residuals it leaves at the boundary nodes.
struct End {
    fits: Vec<Affine>,
    residuals: Vec<Vec<DVec3>>,
}

impl End {
    fn new(end: &[DVec3], rows: &[Vec<DVec3>], segments: &[[usize; 2]]) -> End {
        let fits: Vec<Affine> = rows.iter().map(|r| Affine::fit(end, r, segments)).collect();
        let residuals = rows
            .iter()
            .zip(&fits)
            .map(|(r, f)| r.iter().zip(end).map(|(q, p)| *q - f.apply(*p)).collect())
            .collect();
        End { fits, residuals }
    }

    /// Node `p` of this end carried to layer `k`, with the inverse-distance `weights` of the
    /// end's boundary nodes (summing to 1).
    fn carry(&self, k: usize, p: DVec3, weights: &[f64]) -> DVec3 {
        let r: DVec3 = self.residuals[k]
            .iter()
            .zip(weights)
            .map(|(r, w)| *r * *w)
            .sum();
        self.fits[k].apply(p) + r
    }
}

/// Weights 1/d² of the boundary nodes `b` seen from `p`, normalised.
fn weights(p: DVec3, b: &[DVec3], out: &mut Vec<f64>) {
    out.clear();
    out.extend(b.iter().map(|q| 1.0 / q.distance_squared(p).max(1e-300)));
    let s: f64 = out.iter().sum();
    out.iter_mut().for_each(|w| *w /= s);
}

/// The layers' boundaries and the source's inside, swept: `rows[k]` the walls' nodes of layer
/// k (k = 0 the source's boundary, the last the target's), `inside` the source's interior
/// nodes, `segments` the boundary's edges. `onto_target` puts a point on the target's surface.
/// Returns, per layer 1..=N, the interior nodes' positions (the last on the target).
pub fn sweep_inside(
    rows: &[Vec<DVec3>],
    inside: &[DVec3],
    segments: &[[usize; 2]],
    onto_target: &(dyn Fn(DVec3) -> DVec3 + Sync),
) -> Vec<Vec<DVec3>> {
    let n = rows.len() - 1;
    let (source, target) = (&rows[0], &rows[n]);
    let from_source = End::new(source, rows, segments);
    let at_target: Vec<DVec3> = inside
        .par_iter()
        .map_init(Vec::new, |w, &p| {
            weights(p, source, w);
            onto_target(from_source.carry(n, p, w))
        })
        .collect();
    let from_target = End::new(target, rows, segments);
    // each layer's place along the sweep: the mean of the columns' arc-length fractions
    let lengths: Vec<Vec<f64>> = (0..source.len())
        .map(|c| {
            let mut acc = vec![0.0; n + 1];
            for k in 1..=n {
                acc[k] = acc[k - 1] + rows[k][c].distance(rows[k - 1][c]);
            }
            acc
        })
        .collect();
    let t: Vec<f64> = (0..=n)
        .map(|k| {
            lengths
                .iter()
                .map(|a| {
                    if a[n] > 0.0 {
                        a[k] / a[n]
                    } else {
                        k as f64 / n as f64
                    }
                })
                .sum::<f64>()
                / lengths.len() as f64
        })
        .collect();
    let per_node: Vec<Vec<DVec3>> = inside
        .par_iter()
        .zip(&at_target)
        .map_init(
            || (Vec::new(), Vec::new()),
            |(ws, wt), (&p, &q)| {
                weights(p, source, ws);
                weights(q, target, wt);
                (1..n)
                    .map(|k| {
                        let a = from_source.carry(k, p, ws);
                        let b = from_target.carry(k, q, wt);
                        a * (1.0 - t[k]) + b * t[k]
                    })
                    .chain(std::iter::once(q))
                    .collect()
            },
        )
        .collect();
    (0..n)
        .map(|k| per_node.iter().map(|v| v[k]).collect())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(z: f64, turn: f64, scale: f64) -> Vec<DVec3> {
        let (c, s) = (turn.cos(), turn.sin());
        [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|&(x, y)| DVec3::new(scale * (c * x - s * y), scale * (s * x + c * y), z))
            .collect()
    }

    /// A turned, scaled and lifted copy of a loop is an affine image: the fit finds it, and
    /// carries a point inside exactly.
    #[test]
    fn the_fit_recovers_a_similarity() {
        let segs = [[0, 1], [1, 2], [2, 3], [3, 0]];
        let (a, b) = (square(0.0, 0.0, 1.0), square(5.0, 0.4, 1.5));
        let f = Affine::fit(&a, &b, &segs);
        for (p, q) in a.iter().zip(&b) {
            assert!(f.apply(*p).distance(*q) < 1e-12);
        }
        let inside = DVec3::new(0.5, 0.25, 0.0);
        let (c, s) = (0.4f64.cos(), 0.4f64.sin());
        let want = DVec3::new(1.5 * (c * 0.5 - s * 0.25), 1.5 * (s * 0.5 + c * 0.25), 5.0);
        assert!(f.apply(inside).distance(want) < 1e-12);
        // the out-of-plane direction goes to the target's normal, scaled alike
        let up = f.apply(DVec3::new(0.0, 0.0, 1.0)) - f.apply(DVec3::ZERO);
        assert!(up.distance(DVec3::new(0.0, 0.0, 1.5)) < 1e-12, "{up}");
    }

    /// A straight sweep of a square with one inner node: every layer's inner node where the
    /// translation puts it.
    #[test]
    fn a_straight_sweep_translates_the_inside() {
        let segs = [[0, 1], [1, 2], [2, 3], [3, 0]];
        let rows: Vec<Vec<DVec3>> = (0..=4).map(|k| square(k as f64, 0.0, 1.0)).collect();
        let inside = [DVec3::new(0.7, 0.4, 0.0)];
        let out = sweep_inside(&rows, &inside, &segs, &|p| p);
        assert_eq!(out.len(), 4);
        for (k, layer) in out.iter().enumerate() {
            let want = DVec3::new(0.7, 0.4, (k + 1) as f64);
            assert!(layer[0].distance(want) < 1e-12, "{k}: {}", layer[0]);
        }
    }
}
