//! The nearest-node baseline (paper Fig. 5): each weld takes its nearest free node.

use glam::DVec3;

/// A weld target that took a node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Taken {
    pub target: usize,
    pub node: usize,
    /// Distance the node moves to reach its target.
    pub distance: f64,
}

/// Assign every target a distinct node among `candidates`, nearest pairs first (greedy).
/// Targets beyond the number of candidates get none.
pub fn snap_nearest(nodes: &[DVec3], candidates: &[usize], targets: &[DVec3]) -> Vec<Taken> {
    // the K nearest candidates of every target; widened for a target whose K are all taken
    let mut k = 8usize.min(candidates.len());
    let mut taken_nodes = std::collections::HashSet::new();
    let mut done = vec![false; targets.len()];
    let mut out = Vec::new();
    while k > 0 {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (t, p) in targets.iter().enumerate() {
            if done[t] {
                continue;
            }
            let mut near: Vec<(f64, usize)> = candidates
                .iter()
                .filter(|c| !taken_nodes.contains(*c))
                .map(|&c| (nodes[c].distance(*p), c))
                .collect();
            let kk = k.min(near.len());
            if kk == 0 {
                continue;
            }
            near.select_nth_unstable_by(kk - 1, |a, b| a.0.total_cmp(&b.0));
            pairs.extend(near[..kk].iter().map(|&(d, c)| (d, t, c)));
        }
        if pairs.is_empty() {
            break;
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (d, t, c) in pairs {
            if done[t] || taken_nodes.contains(&c) {
                continue;
            }
            done[t] = true;
            taken_nodes.insert(c);
            out.push(Taken {
                target: t,
                node: c,
                distance: d,
            });
        }
        if done.iter().all(|&d| d) {
            break;
        }
        k = (k * 4).min(candidates.len());
    }
    out.sort_by_key(|t| t.target);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_pairs_first_and_no_node_twice() {
        let nodes = vec![DVec3::ZERO, DVec3::X, DVec3::new(2.0, 0.0, 0.0)];
        let targets = vec![DVec3::new(0.9, 0.0, 0.0), DVec3::new(1.05, 0.0, 0.0)];
        let t = snap_nearest(&nodes, &[0, 1, 2], &targets);
        assert_eq!(t.len(), 2);
        // target 1 is nearer to node 1 (0.05) than target 0 is (0.1): it wins node 1
        assert_eq!(t[1].node, 1);
        assert_eq!(t[0].node, 0);
    }
}
