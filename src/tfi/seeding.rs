//! Soft points, merging, and node parameters per side (eqns 18-19); counts are in `counts`.

/// A group of soft points on one pair of opposite sides, merged into their mean.
#[derive(Clone, Debug, PartialEq)]
pub struct SoftPoint {
    /// Coons parameter (normalised arc length) shared by both sides of the pair.
    pub at: f64,
    /// Indices of the welds reflected here.
    pub welds: Vec<usize>,
}

/// Merge soft points closer than `tol` (3D, measured on the longer side of length `longer`)
/// into their mean.
pub fn merge_soft_points(points: &[(f64, usize)], longer: f64, tol: f64) -> Vec<SoftPoint> {
    let mut pts: Vec<(f64, usize)> = points.to_vec();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut groups: Vec<Vec<(f64, usize)>> = Vec::new();
    for &(at, w) in &pts {
        // a group grows while each new point is within tol of the group's first point, so a
        // long chain of close points does not merge into one line
        match groups.last_mut() {
            Some(g) if (at - g[0].0) * longer < tol => g.push((at, w)),
            _ => groups.push(vec![(at, w)]),
        }
    }
    let mean = |g: &[(f64, usize)]| g.iter().map(|x| x.0).sum::<f64>() / g.len() as f64;
    groups
        .into_iter()
        .map(|g| SoftPoint {
            at: mean(&g),
            welds: g.iter().map(|x| x.1).collect(),
        })
        .collect()
}

/// Soft points closer than this × the merge tolerance are one, whatever their kind: a solo
/// weld's exact fraction beside another soft point would leave an element that thin (a weld on
/// a side 0.01 mm off a weld line's fraction gave aspect ratios of 10⁵).
pub const SLIVER: f64 = 0.05;

/// The weld number of a soft point that is a piece's end (a fixed node of no weld).
pub const PIECE_END: usize = usize::MAX;

/// The weld number of a soft point that is a line of a washer's box (docs/method.md,
/// "Washers"): a line of no weld, which merges as a weld's soft point does.
pub const BOX_LINE: usize = usize::MAX - 1;

/// Soft points of `points` merged within `tol`, and of the solo welds `alone`, which share a
/// soft point only with welds at the very same spot (of either kind), or within [`SLIVER`] ×
/// `tol` of another (it takes the solo welds' mean fraction, and a piece's end, weld number
/// [`PIECE_END`], keeps its own: a block's side ends there); a merged point within half `tol`
/// of such a fixed one moves onto it. Sorted, none twice, none within the sliver distance of
/// the side's ends (their welds are on the corner line).
pub fn merge_with_solo(
    points: &[(f64, usize)],
    alone: &[(f64, usize)],
    longer: f64,
    tol: f64,
) -> Vec<SoftPoint> {
    let soft = merge_soft_points(points, longer, tol);
    let solo = merge_soft_points(alone, longer, 1e-9 * longer);
    let mut all: Vec<(SoftPoint, bool)> = soft
        .into_iter()
        .map(|s| (s, false))
        .chain(solo.into_iter().map(|s| (s, true)))
        .collect();
    all.sort_by(|a, b| a.0.at.total_cmp(&b.0.at));
    let close = (SLIVER * tol).max(1e-9 * longer);
    // (soft point, fixed, the fixed members' fractions summed and counted)
    let mut out: Vec<(SoftPoint, bool, f64, usize)> = Vec::with_capacity(all.len());
    let end = |s: &SoftPoint| s.welds.contains(&PIECE_END);
    for (sp, fixed) in all {
        match out.last_mut() {
            Some((last, last_fixed, sum, n)) if (sp.at - last.at) * longer <= close => {
                if end(&sp) && !end(last) {
                    last.at = sp.at;
                } else if fixed && !end(last) {
                    // solo welds this close share the middle of their fractions
                    *sum += sp.at;
                    *n += 1;
                    last.at = *sum / *n as f64;
                }
                *last_fixed |= fixed;
                last.welds.extend(sp.welds);
            }
            _ => {
                let (sum, n) = if fixed { (sp.at, 1) } else { (0.0, 0) };
                out.push((sp, fixed, sum, n))
            }
        }
    }
    // a soft point of merged welds within half the merge tolerance of a fixed one (solo welds'
    // exact fraction, a piece's end) moves onto it, as one that near a side's end moves onto
    // the corner line: beside it, it would leave a row that thin (a weld 0.12 mm across from a
    // weld on a side had a row of its own there, and a 23° corner)
    let mut k = 0;
    while k < out.len() {
        let gap = |j: usize| (out[j].0.at - out[k].0.at).abs() * longer;
        let onto = [k.checked_sub(1), (k + 1 < out.len()).then_some(k + 1)]
            .into_iter()
            .flatten()
            .filter(|&j| !out[k].1 && out[j].1 && gap(j) < 0.5 * tol)
            .min_by(|&a, &b| gap(a).total_cmp(&gap(b)));
        match onto {
            Some(j) => {
                let (sp, ..) = out.remove(k);
                out[if j > k { j - 1 } else { j }].0.welds.extend(sp.welds);
            }
            None => k += 1,
        }
    }
    // the side's ends are soft points already (its corners): one this close to an end is on
    // the corner line, not a sliver row beside it (a weld projected onto a corner gave a row of
    // width zero); its welds take the corner's node
    out.into_iter()
        .map(|(s, ..)| s)
        .filter(|s| end(s) || (s.at * longer > close && (1.0 - s.at) * longer > close))
        .collect()
}

/// `soft` with the fixed lines `lines` (fractions of no weld: a washer's box, docs/method.md,
/// "Washers") among them: a weld's soft point within half `tol` of a line moves onto it (its
/// welds are then on the line), one within the sliver distance too; the others keep theirs.
/// Sorted.
pub fn with_lines(soft: Vec<SoftPoint>, lines: &[f64], longer: f64, tol: f64) -> Vec<SoftPoint> {
    let mut out: Vec<SoftPoint> = lines
        .iter()
        .map(|&at| SoftPoint { at, welds: vec![] })
        .collect();
    for sp in soft {
        let near = (0..lines.len()).min_by(|&a, &b| {
            (lines[a] - sp.at)
                .abs()
                .total_cmp(&(lines[b] - sp.at).abs())
        });
        match near {
            Some(k) if (lines[k] - sp.at).abs() * longer < 0.5 * tol => {
                out[k].welds.extend(sp.welds)
            }
            _ => out.push(sp),
        }
    }
    out.sort_by(|a, b| a.at.total_cmp(&b.at));
    out
}

pub fn apportion(m: usize, breaks: &[f64]) -> Vec<usize> {
    let k = breaks.len().saturating_sub(1);
    if k == 0 {
        return vec![];
    }
    let m = m.max(k);
    let lens: Vec<f64> = breaks.windows(2).map(|w| (w[1] - w[0]).max(0.0)).collect();
    let total: f64 = lens.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    // one each first, the rest by largest remainder of the ideal share
    let spare = (m - k) as f64;
    let ideal: Vec<f64> = lens
        .iter()
        .map(|l| (l / total * m as f64 - 1.0).max(0.0))
        .collect();
    let ideal_sum: f64 = ideal.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let scaled: Vec<f64> = ideal.iter().map(|x| x / ideal_sum * spare).collect();
    let mut counts: Vec<usize> = scaled.iter().map(|x| 1 + x.floor() as usize).collect();
    let mut left = m - counts.iter().sum::<usize>();
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| {
        let ra = scaled[a] - scaled[a].floor();
        let rb = scaled[b] - scaled[b].floor();
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    for &i in order.iter().cycle() {
        if left == 0 {
            break;
        }
        counts[i] += 1;
        left -= 1;
    }
    counts
}

/// Node parameters on a pair of sides: the m+1 arc fractions, and the node index of each
/// breakpoint. Nodes are even by arc length within each sub-interval (eqns 18-19); since both
/// sides are parameterised by normalised arc length, the fractions serve both.
pub fn node_params(m: usize, soft: &[SoftPoint]) -> (Vec<f64>, Vec<usize>) {
    let mut breaks = vec![0.0];
    breaks.extend(soft.iter().map(|s| s.at));
    breaks.push(1.0);
    let counts = apportion(m, &breaks);
    let params = params_from_counts(&breaks, &counts);
    let mut index_of_break = vec![0];
    let mut at = 0;
    for &c in &counts {
        at += c;
        index_of_break.push(at);
    }
    (params, index_of_break)
}

/// Node fractions with `counts[k]` even intervals between `breaks[k]` and `breaks[k + 1]`.
pub fn params_from_counts(breaks: &[f64], counts: &[usize]) -> Vec<f64> {
    let m: usize = counts.iter().sum();
    let mut params = Vec::with_capacity(m + 1);
    params.push(0.0);
    for (k, &c) in counts.iter().enumerate() {
        let (a, b) = (breaks[k], breaks[k + 1]);
        for j in 1..=c {
            params.push(if j == c {
                b
            } else {
                a + (b - a) * j as f64 / c as f64
            });
        }
    }
    params
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_weld_on_a_corner_adds_no_row_of_width_zero() {
        // welds at the side's ends (a weld projected onto a corner), or a sliver from them
        let close = SLIVER * 2.0 / 100.0;
        let soft = merge_with_solo(
            &[],
            &[(0.0, 0), (0.5 * close, 1), (0.4, 2), (1.0, 3)],
            100.0,
            2.0,
        );
        assert_eq!(
            soft,
            vec![SoftPoint {
                at: 0.4,
                welds: vec![2]
            }]
        );
        // just beyond the sliver distance, a weld keeps its own line
        let soft = merge_with_solo(&[], &[(2.0 * close, 0)], 100.0, 2.0);
        assert_eq!(soft.len(), 1);
        let (params, _) = node_params(10, &soft);
        assert!(params.windows(2).all(|w| w[1] > w[0]), "{params:?}");
    }

    #[test]
    fn a_solo_weld_at_a_merged_welds_spot_shares_its_soft_point() {
        // welds 0 and 1 merge (their mean 0.305); solo weld 2 at 0.3, 0.5 mm off, within half
        // the merge tolerance: the pair moves onto the solo weld's fraction, one soft point
        let soft = merge_with_solo(&[(0.3, 0), (0.31, 1)], &[(0.3, 2), (0.7, 3)], 100.0, 2.0);
        assert_eq!(soft.len(), 2, "{soft:?}");
        assert_eq!(soft[0].at, 0.3);
        assert_eq!(soft[0].welds, vec![2, 0, 1]);
        assert_eq!(soft[1].welds, vec![3]);
        // a pair 1.5 mm off (beyond half the tolerance) keeps its own line at its mean
        let apart = merge_with_solo(&[(0.31, 0), (0.32, 1)], &[(0.3, 2)], 100.0, 2.0);
        assert_eq!(apart.len(), 2, "{apart:?}");
        assert_eq!(apart[0].welds, vec![2]);
        assert!((apart[1].at - 0.315).abs() < 1e-12 && apart[1].welds == vec![0, 1]);
        let same = merge_with_solo(&[(0.3, 0)], &[(0.3, 2)], 100.0, 2.0);
        assert_eq!(same.len(), 1);
        assert_eq!(same[0].welds, vec![0, 2]);
    }

    #[test]
    fn apportion_gives_at_least_one_each_and_sums() {
        let c = apportion(6, &[0.0, 0.05, 0.1, 0.5, 1.0]);
        assert_eq!(c.iter().sum::<usize>(), 6);
        assert!(c.iter().all(|&x| x >= 1));
        assert_eq!(apportion(4, &[0.0, 0.25, 0.5, 0.75, 1.0]), vec![1, 1, 1, 1]);
        assert_eq!(apportion(10, &[0.0, 0.5, 1.0]), vec![5, 5]);
    }

    #[test]
    fn soft_points_get_nodes() {
        let soft = merge_soft_points(&[(0.3, 0), (0.71, 1), (0.72, 2)], 100.0, 2.5);
        assert_eq!(soft.len(), 2);
        assert_eq!(soft[1].welds, vec![1, 2]);
        let (params, idx) = node_params(10, &soft);
        assert_eq!(params.len(), 11);
        assert_eq!(params[idx[1]], soft[0].at);
        assert_eq!(params[idx[2]], soft[1].at);
        assert!(params.windows(2).all(|w| w[1] > w[0]));
    }
}
