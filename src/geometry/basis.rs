//! One direction's B-spline basis (Piegl & Tiller, A2.1–A2.3), and the same functions as
//! polynomials on each knot span, made once per surface, for the mesher's evaluations.
//!
//! A trimmed face's nodes share no (u,v) rows, so each node needs both directions' bases:
//! A2.2 spends p(p+1)/2 + p divisions on each. On a span [k_s, k_s+1) every basis function is
//! a polynomial of degree p; in t = (u − k_s) / h it is a few Horner steps, without division.

// The loops follow the textbook's index notation (A2.3), which is easier to check against it.
#![allow(clippy::needless_range_loop)]

/// Highest degree handled on the stack; higher-degree surfaces keep truck's evaluator.
pub const MAX_DEGREE: usize = 11;
/// Room for the p + 1 non-zero functions of a span.
pub const W: usize = MAX_DEGREE + 1;
/// Highest degree whose spans are kept as polynomials: the power form of a higher degree
/// loses digits to cancellation, and those surfaces keep A2.3.
const POLY_DEGREE: usize = 7;

/// Knot span index of `u` (A2.1), clamped to the valid spans.
#[inline]
pub fn find_span(p: usize, knots: &[f64], u: f64) -> usize {
    let n = knots.len() - p - 2; // last control point index
    if u >= knots[n + 1] {
        return n;
    }
    if u <= knots[p] {
        return p;
    }
    // knots[span] <= u < knots[span + 1], span in [p, n]
    let s = knots[p..=n + 1].partition_point(|&k| k <= u);
    (p + s - 1).clamp(p, n)
}

/// Non-zero basis functions and their derivatives up to `order` (at most 2) at `u` in `span`
/// (A2.3; with `order` 0 it is A2.2).
pub fn ders_basis(span: usize, u: f64, p: usize, knots: &[f64], order: usize) -> [[f64; W]; 3] {
    let mut ndu = [[0.0f64; W]; W];
    let mut left = [0.0f64; W];
    let mut right = [0.0f64; W];
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = if ndu[j][r] != 0.0 {
                ndu[r][j - 1] / ndu[j][r]
            } else {
                0.0
            };
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut ders = [[0.0f64; W]; 3];
    for j in 0..=p {
        ders[0][j] = ndu[j][p];
    }
    let nd = p.min(order).min(2);
    if nd == 0 {
        return ders;
    }
    let mut a = [[0.0f64; W]; 2];
    for r in 0..=p {
        let (mut s1, mut s2) = (0usize, 1usize);
        a[0] = [0.0; W];
        a[0][0] = 1.0;
        for k in 1..=nd {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = p - k;
            if r >= k {
                let rk = rk as usize;
                let den = ndu[pk + 1][rk];
                a[s2][0] = if den != 0.0 { a[s1][0] / den } else { 0.0 };
                d = a[s2][0] * ndu[rk][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r as isize - 1 <= pk as isize {
                k - 1
            } else {
                p - r
            };
            for j in j1..=j2 {
                let idx = (rk + j as isize) as usize;
                let den = ndu[pk + 1][idx];
                a[s2][j] = if den != 0.0 {
                    (a[s1][j] - a[s1][j - 1]) / den
                } else {
                    0.0
                };
                d += a[s2][j] * ndu[idx][pk];
            }
            if r <= pk {
                let den = ndu[pk + 1][r];
                a[s2][k] = if den != 0.0 { -a[s1][k - 1] / den } else { 0.0 };
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut f = p as f64;
    for k in 1..=nd {
        for j in 0..=p {
            ders[k][j] *= f;
        }
        f *= (p - k) as f64;
    }
    ders
}

/// One direction of a tensor-product surface: degree, knots and, for degrees up to
/// [`POLY_DEGREE`], each non-empty span's basis functions as polynomials in t.
pub struct Basis {
    pub p: usize,
    pub knots: Vec<f64>,
    /// Span s's p + 1 functions' coefficients, (p + 1)² from `offset[s]` (none when empty).
    coeffs: Vec<f64>,
    offset: Vec<Option<usize>>,
    /// 1 / (k_s+1 − k_s) per span (0 when the span is empty).
    inv_h: Vec<f64>,
}

impl Basis {
    pub fn new(p: usize, knots: Vec<f64>) -> Basis {
        let m = p + 1;
        let (mut coeffs, mut offset, mut inv_h) =
            (vec![], vec![None; knots.len()], vec![0.0; knots.len()]);
        if p <= POLY_DEGREE && knots.len() >= 2 * m {
            for s in p..knots.len() - m {
                let h = knots[s + 1] - knots[s];
                if h > 0.0 {
                    offset[s] = Some(coeffs.len());
                    inv_h[s] = 1.0 / h;
                    coeffs.extend(span_polys(p, &knots, s, h).iter().flat_map(|c| &c[..m]));
                }
            }
        }
        Basis {
            p,
            knots,
            coeffs,
            offset,
            inv_h,
        }
    }

    /// The span of `u` (A2.1).
    #[inline(always)]
    pub fn span(&self, u: f64) -> usize {
        find_span(self.p, &self.knots, u)
    }

    /// The non-zero functions at `u` in `span` into `n`, and their first derivatives into
    /// `d` when `order` is 1: Horner on the span's polynomials where there are some, else A2.3.
    #[inline(always)]
    pub fn first(&self, span: usize, u: f64, order: usize, n: &mut [f64; W], d: &mut [f64; W]) {
        let p = self.p;
        let Some(&Some(c)) = self.offset.get(span) else {
            let b = ders_basis(span, u, p, &self.knots, order);
            n[..=p].copy_from_slice(&b[0][..=p]);
            d[..=p].copy_from_slice(&b[1][..=p]);
            return;
        };
        let m = p + 1;
        let ih = self.inv_h[span];
        let t = (u - self.knots[span]) * ih;
        let c = &self.coeffs[c..c + m * m];
        for r in 0..m {
            let k = &c[r * m..r * m + m];
            let mut v = k[p];
            for i in (0..p).rev() {
                v = v * t + k[i];
            }
            n[r] = v;
            if order > 0 {
                let mut dv = k[p] * p as f64;
                for i in (1..p).rev() {
                    dv = dv * t + k[i] * i as f64;
                }
                d[r] = dv * ih;
            }
        }
    }

    /// [`ders_basis`] to `order`: the functions and first derivatives by [`Basis::first`], the
    /// second by Horner on the span's polynomials too (A2.3 where there are none).
    #[inline]
    pub fn ders(&self, span: usize, u: f64, order: usize) -> [[f64; W]; 3] {
        let p = self.p;
        let poly = self.offset.get(span).copied().flatten();
        if order >= 2 && poly.is_none() {
            return ders_basis(span, u, p, &self.knots, order);
        }
        let mut out = [[0.0; W]; 3];
        let [n, d, dd] = &mut out;
        self.first(span, u, order.min(1), n, d);
        if let (Some(c), true) = (poly, order >= 2) {
            let m = p + 1;
            let ih = self.inv_h[span];
            let t = (u - self.knots[span]) * ih;
            let c = &self.coeffs[c..c + m * m];
            for r in 0..m {
                let k = &c[r * m..r * m + m];
                // the sum of i (i − 1) k_i t^(i − 2)
                let mut v = 0.0;
                for i in (2..=p).rev() {
                    v = v * t + k[i] * (i * (i - 1)) as f64;
                }
                dd[r] = v * ih * ih;
            }
        }
        out
    }
}

/// The p + 1 functions non-zero on span s as polynomials in t = (u − k_s) / h, coefficients
/// of t⁰..tᵖ: the Cox–de Boor recursion on polynomials, u − k_i = (k_s − k_i) + h t.
fn span_polys(p: usize, knots: &[f64], s: usize, h: f64) -> [[f64; W]; W] {
    // level j: cur[r] is N_{s−j+r, j}
    let mut cur = [[0.0f64; W]; W];
    cur[0][0] = 1.0;
    for j in 1..=p {
        let mut next = [[0.0f64; W]; W];
        for r in 0..=j {
            let i = s + r - j; // the function N_{i,j}
                               // (u − k_i) / (k_{i+j} − k_i) · N_{i,j−1}: N_{i,j−1} is cur[r − 1]
            if r >= 1 {
                let den = knots[i + j] - knots[i];
                if den > 0.0 {
                    let (a, b) = ((knots[s] - knots[i]) / den, h / den);
                    add_linear(&mut next[r], &cur[r - 1], a, b, j);
                }
            }
            // (k_{i+j+1} − u) / (k_{i+j+1} − k_{i+1}) · N_{i+1,j−1}: that is cur[r]
            if r < j {
                let den = knots[i + j + 1] - knots[i + 1];
                if den > 0.0 {
                    let (a, b) = ((knots[i + j + 1] - knots[s]) / den, -h / den);
                    add_linear(&mut next[r], &cur[r], a, b, j);
                }
            }
        }
        cur = next;
    }
    cur
}

/// out += (a + b t) · poly, poly of degree below `deg`.
fn add_linear(out: &mut [f64; W], poly: &[f64; W], a: f64, b: f64, deg: usize) {
    for k in 0..deg {
        out[k] += a * poly[k];
        out[k + 1] += b * poly[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// The span polynomials are A2.3's functions and two derivatives on any clamped knot
        /// vector (repeated knots, uneven spans) and at any parameter, knots and ends included.
        #[test]
        fn the_span_polynomials_are_the_textbook_basis(
            p in 1usize..=MAX_DEGREE,
            gaps in proptest::collection::vec(0u8..6, 1..9),
            t in 0.0f64..=1.0,
            on_knot in proptest::prelude::any::<bool>(),
        ) {
            let mut knots = vec![0.0; p + 1];
            let mut k = 0.0;
            for (i, g) in gaps.iter().enumerate() {
                // a zero gap repeats a knot (not the first: the end knot has p + 1 copies);
                // the others are uneven, 0.01 to 1
                let g = if i == 0 { (*g).max(1) } else { *g };
                k += if g == 0 { 0.0 } else { 0.01 * 10f64.powf(f64::from(g) / 2.5) };
                knots.push(k);
            }
            let end = k + 1.0;
            knots.extend(std::iter::repeat_n(end, p + 1));
            let u = if on_knot { knots[p + gaps.len() / 2] } else { t * end };
            let basis = Basis::new(p, knots.clone());
            let span = basis.span(u);
            let h = knots[span + 1] - knots[span];
            let (a, b) = (basis.ders(span, u, 2), ders_basis(span, u, p, &knots, 2));
            let sum: f64 = a[0][..=p].iter().sum();
            proptest::prop_assert!((sum - 1.0).abs() < 1e-12, "partition of unity: {}", sum);
            for j in 0..=p {
                proptest::prop_assert!((a[0][j] - b[0][j]).abs() < 1e-12, "N[{}] at {}: {} vs {}", j, u, a[0][j], b[0][j]);
                let scale = p as f64 / h;
                proptest::prop_assert!((a[1][j] - b[1][j]).abs() < 1e-11 * scale, "N'[{}] at {}: {} vs {}", j, u, a[1][j], b[1][j]);
                proptest::prop_assert!((a[2][j] - b[2][j]).abs() < 1e-10 * scale * scale, "N''[{}] at {}: {} vs {}", j, u, a[2][j], b[2][j]);
            }
        }
    }
}
