//! The shell plan: one element count and one set of node fractions per chain of opposite
//! sides, with every weld's soft point on it, so each face stays structured and neighbours
//! share their edge nodes. Counts are settled here, before any face is meshed; the face
//! mesher only consumes them (docs/method.md, "The shell plan").

use super::chains::{side_keys, ChainRef, Chains, SideKey};
use super::partial::{composite_sides, partial_sides, plan_links, Link, Links};
use crate::cad::welds::Weld;
use crate::face::washer;
use crate::face::welds::{near_sides, place_welds, Placed};
use crate::face::FacePlan;
use crate::geometry::model::Face;
use crate::geometry::param::Chain;
use crate::options::{MeshOptions, Method, Tolerances, END_MERGE, JOIN_TOL};
use crate::report::WeldSkips;
use crate::tfi::coons::Coons;
use crate::tfi::counts::{chain_member_count, least_counts, size_cap, COUNT_CAP};
use crate::tfi::seeding::{apportion, merge_with_solo, params_from_counts, SoftPoint, BOX_LINE};
use crate::tfi::sides::{analyse, Analysis, Sides};
use std::collections::{BTreeSet, HashMap};
use std::sync::Arc;

/// How a face's plan warning begins when a neighbour shares only part of one of its sides and
/// their counts were not planned together (the shell then fills the smaller if they do not
/// conform).
pub const PARTIAL_SIDE: &str = "shares only part of a side with";

/// Plan conforming counts for a shell. Faces that are not 4-sided, or whose sizes cannot be
/// set, get None and are meshed on their own.
pub fn plan_shell(
    faces: &[&Face],
    welds: &[Vec<Weld>],
    opts: &MeshOptions,
) -> Vec<Option<FacePlan>> {
    plan_shell_solo(faces, welds, opts, &Default::default())
}

/// [`plan_shell`], with the welds named in `solo` kept on soft points of their own (not merged
/// with neighbours'): a meshed face asks for this when a merged soft point would invert an
/// element next to the weld ([`crate::report::FaceReport::needs_solo`]).
pub fn plan_shell_solo(
    faces: &[&Face],
    welds: &[Vec<Weld>],
    opts: &MeshOptions,
    solo: &BTreeSet<String>,
) -> Vec<Option<FacePlan>> {
    // Step 1: every face's sides and welds' Coons (s, t)
    let infos = face_infos(faces, welds, opts, solo);
    // Step 2: chains through the sides faces share whole
    let keys: Vec<SideKey> = infos
        .iter()
        .enumerate()
        .filter_map(|(f, i)| Some(side_keys(f, &i.as_ref()?.coons)))
        .flatten()
        .collect();
    let scale = infos
        .iter()
        .flatten()
        .flat_map(|i| i.sides())
        .map(|c| c.length())
        .fold(0.0, f64::max);
    let tol = JOIN_TOL * scale.max(1e-300);
    let mut chains = Chains::join(faces.len(), &keys, tol);
    chains.join_groups(&keys, &opts.join_chains, tol);
    // Step 3: sides shared only in part, and the long sides that can dictate their pieces
    let side_chains: Vec<Vec<&Chain>> = infos
        .iter()
        .map(|i| i.as_ref().map(|i| i.sides().to_vec()).unwrap_or_default())
        .collect();
    let partial = partial_sides(&side_chains, tol);
    let links = plan_links(&composite_sides(&side_chains, &partial, tol), &mut chains);
    // Step 4: soft points and counts per chain; pieces' soft points move to their long chain
    let (mut seeds, owners) = chain_seeds(&infos, &mut chains, opts);
    for l in &links.links {
        absorb_piece(&mut seeds, l);
    }
    for ch in seeds.values_mut() {
        ch.snap_to_ends();
    }
    // Step 5: node fractions per chain, then each piece's from its long chain's
    let mut params: HashMap<usize, Vec<f64>> = HashMap::new();
    let mut weld_at: HashMap<usize, Vec<(usize, f64)>> = HashMap::new();
    for (&root, ch) in &seeds {
        if !chains.in_conflict(root) && !links.dictated.contains_key(&root) {
            let soft = ch.soft_points();
            params.insert(root, ch.node_params(&soft));
            weld_at.insert(root, ch.weld_at(&soft));
        }
    }

    for l in &links.links {
        let long = seeds.get(&l.long.root);
        let tol = long.map_or(JOIN_TOL, |s| s.end_tol());
        let reach = long.map_or(JOIN_TOL, |s| s.sliver_tol());
        if let Some(ys) = params
            .get(&l.long.root)
            .and_then(|p| piece_params(p, l, tol, reach))
        {
            params.insert(l.piece.root, ys);
            // the long chain's welds in the piece's coordinate (only the piece's own are used)
            let on_long = weld_at.get(&l.long.root).cloned().unwrap_or_default();
            let [a, b] = l.ends();
            let on_piece = on_long
                .into_iter()
                .filter(|&(_, u)| u >= a.min(b) - tol && u <= a.max(b) + tol)
                .map(|(w, u)| (w, l.long_to_piece(u)));
            weld_at.entry(l.piece.root).or_default().extend(on_piece);
        }
    }
    // Step 6: each face's plan, in its own sides' directions
    (0..faces.len())
        .map(|f| {
            let mut plan = face_plan(f, faces, &infos, &mut chains, &params, &partial, &links)?;
            decouple_beyond_cap(&mut plan, infos[f].as_ref()?, opts);
            plan.weld_at = face_weld_at(f, &owners, &weld_at, &mut chains);
            Some(plan)
        })
        .collect()
}

/// What the plan needs of one 4-sided face.
struct FaceInfo {
    analysis: Arc<Analysis>,
    coons: Coons,
    size: f64,
    /// Mean length of each pair.
    lens: [f64; 2],
    /// Longer side of each pair.
    longer: [f64; 2],
    /// Elements each pair needs for the surface's curvature, the other pair's taper and its
    /// sides' turning (`least_counts`).
    bend: [usize; 2],
    /// The face's welds placed (Coons s,t and which coordinate lies on a side), and whether each
    /// is solo.
    st: Vec<(Placed, bool)>,
    /// The lines of its holes' washer boxes along each pair (docs/method.md, "Washers").
    lines: [Vec<f64>; 2],
}

impl FaceInfo {
    fn sides(&self) -> [&Chain; 4] {
        [&self.coons.p, &self.coons.q, &self.coons.r, &self.coons.s]
    }
}

fn face_infos(
    faces: &[&Face],
    welds: &[Vec<Weld>],
    opts: &MeshOptions,
    solo: &BTreeSet<String>,
) -> Vec<Option<FaceInfo>> {
    use rayon::prelude::*;
    faces
        .par_iter()
        .zip(welds.par_iter())
        .map(|(face, fw)| face_info(face, fw, opts, solo))
        .collect()
}

fn face_info(
    face: &Face,
    fw: &[Weld],
    opts: &MeshOptions,
    solo: &BTreeSet<String>,
) -> Option<FaceInfo> {
    let an = analyse(face, opts.corners.as_deref());
    if an.folds.is_some() {
        return None;
    }
    let analysis = Arc::new(an.clone());
    // a face with holes is planned on its outer loop's sides when its holes get washers
    let sides = match an.sides {
        Ok(s) => s,
        Err(_) if an.holes > 0 => an.host.ok()?,
        Err(_) => return None,
    };
    let Sides::Four { p, q, r, s, .. } = sides else {
        return None;
    };
    let lens = [
        0.5 * (p.length() + q.length()),
        0.5 * (r.length() + s.length()),
    ];
    let longer = [p.length().max(q.length()), r.length().max(s.length())];
    let size = opts.element_size(&lens).ok()?;
    let coons = Coons::new(p, q, r, s);
    let lines = if an.inner.is_empty() {
        [vec![], vec![]]
    } else {
        let tol = Tolerances::for_size(size, opts);
        let boxes = washer::boxes(&an.inner, &coons, face.surface.as_ref(), tol.size).ok()?;
        washer::lines(&boxes)
    };
    let bend = least_counts(face.surface.as_ref(), &coons, size);
    let st = if opts.method == Method::Constrained {
        // bad welds are the face mesher's to report: here they are left out
        let mut skips = WeldSkips::new(face, true);
        let tol = Tolerances::for_size(size, opts);
        let mut placed = place_welds(face.surface.as_ref(), &coons, fw, tol.weld, &mut skips)
            .unwrap_or_default();
        near_sides(&mut placed, &coons, tol.edge, face.block.is_some());
        placed
            .into_iter()
            .map(|p| {
                let alone = solo.contains(&fw[p.weld].id);
                (p, alone)
            })
            .collect()
    } else {
        vec![]
    };
    Some(FaceInfo {
        analysis,
        coons,
        size,
        lens,
        longer,
        bend,
        st,
        lines,
    })
}

/// No element of a chain longer than this × the element size between two of its soft points.
const WIDEST: f64 = 1.3;

/// The soft points of one chain, in the chain's coordinate, and what sets its count.
struct ChainSeeds {
    /// (fraction, weld number) of welds whose soft points may merge.
    points: Vec<(f64, usize)>,
    /// Solo welds: they share a soft point only with welds at the very same spot.
    alone: Vec<(f64, usize)>,
    /// Welds whose soft points were on the chain's corner lines (dropped from `points`).
    cornered: Vec<(f64, usize)>,
    /// Ends of pieces lying along this chain's long side: fixed soft points, never moved.
    ends: Vec<f64>,
    /// Pieces along this chain's long side that need more elements than its spacing gives
    /// them (curved sides): the range (fractions) and the elements it must hold.
    mins: Vec<(f64, f64, usize)>,
    count: usize,
    /// Elements the curved sides of the chain's members need.
    bend: usize,
    longer: f64,
    merge_tol: f64,
    /// Largest element size of the chain's faces.
    size: f64,
    /// The count `MeshOptions::chain_counts` gives the chain.
    fixed: Option<usize>,
}

impl ChainSeeds {
    fn empty() -> ChainSeeds {
        ChainSeeds {
            points: vec![],
            alone: vec![],
            cornered: vec![],
            ends: vec![],
            mins: vec![],
            count: 1,
            bend: 1,
            longer: 0.0,
            merge_tol: 0.0,
            size: 0.0,
            fixed: None,
        }
    }

    /// Piece ends this close (a fraction of the chain) are one node ([`END_MERGE`]).
    fn end_tol(&self) -> f64 {
        (END_MERGE * self.size / self.longer.max(f64::MIN_POSITIVE)).max(JOIN_TOL)
    }

    /// Soft points this close (a fraction of the chain) are one node whatever they are
    /// ([`crate::tfi::seeding::SLIVER`] × the merge tolerance): two pieces' ends among them.
    fn sliver_tol(&self) -> f64 {
        let close = crate::tfi::seeding::SLIVER * self.merge_tol;
        (close / self.longer.max(f64::MIN_POSITIVE)).max(self.end_tol())
    }

    /// The pieces' ends, sorted; ends of different pieces this close are one (the CAD's vertex
    /// tolerance): one node.
    fn distinct_ends(&self) -> Vec<f64> {
        let mut ends = self.ends.clone();
        ends.sort_by(f64::total_cmp);
        let tol = self.end_tol();
        ends.dedup_by(|a, b| (*a - *b).abs() < tol);
        ends
    }

    /// A weld's soft point closer to a piece's end than the merge tolerance is on it, as it
    /// would merge with another weld's (a piece's end is a line the chain must have); farther
    /// ones keep lines of their own. A line kept 0.65 mm from an end left elements of aspect 17.
    fn snap_to_ends(&mut self) {
        // a soft point within half the merge tolerance of the chain's own ends is on the
        // corner line there, which every member has: it is dropped (a flange weld 2.2 mm from
        // its block's cut left a row 1.9 mm thin across the pan's bottom)
        let corner = 0.5 * self.merge_tol / self.longer.max(f64::MIN_POSITIVE);
        let (kept, cornered) = self
            .points
            .iter()
            .partition(|&&(at, _)| at > corner && at < 1.0 - corner);
        self.points = kept;
        self.cornered = cornered;
        if self.ends.is_empty() {
            return;
        }
        let reach = self.merge_tol / self.longer.max(f64::MIN_POSITIVE);
        // each end takes the soft points nearest it first, while they and it stay within the
        // merge tolerance of one another, as a merged group does: welds either side of an end
        // had both moved onto it, and the line between their nodes bent to 24°. A point left
        // out is on the other side from one taken, at least as far and the two more than the
        // tolerance apart: half the tolerance or more from the end, no sliver beside it
        let mut taken = vec![false; self.points.len()];
        let mut moved = vec![];
        for e in self.distinct_ends() {
            let mut near: Vec<usize> = (0..self.points.len())
                .filter(|&k| !taken[k] && (self.points[k].0 - e).abs() < reach)
                .collect();
            near.sort_by(|&a, &b| {
                let d = |k: usize| (self.points[k].0 - e).abs();
                d(a).total_cmp(&d(b))
            });
            let (mut lo, mut hi) = (e, e);
            for k in near {
                let (at, w) = self.points[k];
                if hi.max(at) - lo.min(at) < reach {
                    (lo, hi) = (lo.min(at), hi.max(at));
                    taken[k] = true;
                    moved.push((e, w));
                }
            }
        }
        let mut k = 0;
        self.points.retain(|_| {
            k += 1;
            !taken[k - 1]
        });
        self.alone.extend(moved);
    }

    /// The soft points of [`ChainSeeds::node_params`], piece ends among them.
    fn soft_points(&self) -> Vec<SoftPoint> {
        // a piece's end is a soft point of no weld
        use crate::tfi::seeding::PIECE_END as NO_WELD;
        let mut alone = self.alone.clone();
        alone.extend(self.distinct_ends().into_iter().map(|e| (e, NO_WELD)));
        merge_with_solo(&self.points, &alone, self.longer, self.merge_tol)
    }

    /// Each weld's fraction where its soft point is: its merged soft point, a piece's end it
    /// moved onto, or the corner line (0 or 1) it is on.
    fn weld_at(&self, soft: &[SoftPoint]) -> Vec<(usize, f64)> {
        let all = self.points.iter().chain(&self.alone).chain(&self.cornered);
        all.map(|&(at, w)| {
            let line = soft.iter().find(|s| s.welds.contains(&w));
            (w, line.map_or(at.round(), |s| s.at))
        })
        .collect()
    }

    /// The chain's node fractions: eqns 17-19 over its merged soft points and fixed ends
    /// ([`ChainSeeds::soft_points`]).
    fn node_params(&self, soft: &[SoftPoint]) -> Vec<f64> {
        let m = self.count.max(soft.len() + 1);
        let mut breaks = vec![0.0];
        breaks.extend(soft.iter().map(|s| s.at));
        breaks.push(1.0);
        let mut counts = apportion(m, &breaks);
        // between soft points no element longer than WIDEST × the size on the chain's longer
        // side (an 11.5 mm gap between two weld lines at size 8 kept one element), unless
        // the count is fixed
        if self.size > 0.0 && self.fixed.is_none() {
            let most = WIDEST * self.size / self.longer.max(f64::MIN_POSITIVE);
            for k in 0..counts.len() {
                let len = breaks[k + 1] - breaks[k];
                let need = (len / most).ceil() as usize;
                counts[k] = counts[k].max(need.min(4 * m));
            }
        }
        // a piece's range gets its minimum, and no element wider than 1.5 × its even share
        // (a weld's line inside the range would leave one chord the whole fillet): elements
        // go to its longest-spaced interval
        for &(x0, x1, need) in &self.mins {
            let inside: Vec<usize> = (0..counts.len())
                .filter(|&k| breaks[k] >= x0 - JOIN_TOL && breaks[k + 1] <= x1 + JOIN_TOL)
                .collect();
            let widest = 1.5 * (x1 - x0) / need as f64;
            let w = |k: usize, counts: &[usize]| (breaks[k + 1] - breaks[k]) / counts[k] as f64;
            for _ in 0..4 * need + inside.len() {
                let total: usize = inside.iter().map(|&k| counts[k]).sum();
                let Some(&k) = inside
                    .iter()
                    .max_by(|&&a, &&b| w(a, &counts).total_cmp(&w(b, &counts)))
                else {
                    break;
                };
                if total >= need && w(k, &counts) <= widest {
                    break;
                }
                counts[k] += 1;
            }
        }
        params_from_counts(&breaks, &counts)
    }
}

/// Whose a chain's weld number is: the face, its pair, and the weld's index in the face's welds.
#[derive(Clone, Copy)]
struct Owner {
    face: usize,
    pair: usize,
    weld: usize,
}

/// Every face's soft points gathered on the chains its two pairs belong to, and the owner of
/// each weld number they use.
fn chain_seeds(
    infos: &[Option<FaceInfo>],
    chains: &mut Chains,
    opts: &MeshOptions,
) -> (HashMap<usize, ChainSeeds>, Vec<Owner>) {
    let mut seeds: HashMap<usize, ChainSeeds> = HashMap::new();
    let mut owners = vec![];
    let mut weld_no = 0;
    for (f, info) in infos.iter().enumerate() {
        let Some(info) = info else { continue };
        for pair in 0..2 {
            let at = chains.of(f, pair);
            let ch = seeds.entry(at.root).or_insert_with(ChainSeeds::empty);
            let own = chain_member_count(opts, pair, info.lens[pair], info.size, info.bend[pair]);
            let tol = Tolerances::for_size(info.size, opts);
            ch.count = ch.count.max(own);
            ch.bend = ch.bend.max(info.bend[pair]);
            ch.longer = ch.longer.max(info.longer[pair]);
            ch.merge_tol = ch.merge_tol.max(tol.merge);
            ch.size = ch.size.max(info.size);
            if let Some(n) = fixed_count(info, pair, opts) {
                ch.fixed = Some(n);
            }
            for &x in &info.lines[pair] {
                ch.points.push((at.to_chain(x), BOX_LINE));
            }
            for (p, alone) in &info.st {
                // a weld on a side of this pair has no soft point here; one on a side of the
                // other pair keeps its foot's exact fraction (solo)
                owners.push(Owner {
                    face: f,
                    pair,
                    weld: p.weld,
                });
                if !p.on_side[pair] {
                    let point = (at.to_chain(p.st[pair]), weld_no);
                    if *alone || p.on_side[1 - pair] {
                        ch.alone.push(point);
                    } else {
                        ch.points.push(point);
                    }
                }
                weld_no += 1;
            }
        }
    }
    for ch in seeds.values_mut() {
        if let Some(n) = ch.fixed {
            ch.count = n;
        }
    }
    (seeds, owners)
}

/// Face `f`'s welds' fractions per pair, in the pair's own direction, from the fractions
/// `weld_at` gives them on each chain.
fn face_weld_at(
    f: usize,
    owners: &[Owner],
    weld_at: &HashMap<usize, Vec<(usize, f64)>>,
    chains: &mut Chains,
) -> [HashMap<usize, f64>; 2] {
    [0, 1].map(|pair| {
        let at = chains.of(f, pair);
        let on_chain = weld_at.get(&at.root).map_or(&[][..], |v| &v[..]);
        on_chain
            .iter()
            .filter_map(|&(w, x)| {
                let o = owners.get(w)?;
                (o.face == f && o.pair == pair).then(|| (o.weld, at.to_chain(x)))
            })
            .collect()
    })
}

/// The count `opts.chain_counts` fixes for a pair of a face's sides.
fn fixed_count(info: &FaceInfo, pair: usize, opts: &MeshOptions) -> Option<usize> {
    let sides = [&info.coons.p, &info.coons.q, &info.coons.r, &info.coons.s];
    let mids = [0, 1].map(|k| sides[2 * pair + k].point_at(0.5).p);
    let tol = 1e-9 * info.size;
    opts.chain_counts
        .iter()
        .find(|(m, _)| mids.iter().any(|x| x.distance(*m) <= tol))
        .map(|c| c.1)
}

/// A face its chains would give far more elements than its own rules allow (a small block in a
/// chain through long faces: [`DECOUPLE`] × `COUNT_CAP` × its longest side / size, along
/// either pair) is meshed on its own counts,
/// with a warning that it does not conform with its neighbours there: counts follow the size.
/// Not when welds, washer lines or `--counts` are on it (they may ask for more).
fn decouple_beyond_cap(plan: &mut FacePlan, info: &FaceInfo, opts: &MeshOptions) {
    let given = opts.counts.is_some() || (0..2).any(|k| fixed_count(info, k, opts).is_some());
    if given || !info.st.is_empty() || info.lines.iter().any(|l| !l.is_empty()) {
        return;
    }
    // count_cap without its floor of eight (a tiny face's quarter turns), DECOUPLE times
    let factor = DECOUPLE as f64 * COUNT_CAP;
    let cap = size_cap(&info.coons, info.size, factor);
    let planned = [plan.s.len(), plan.t.len()].map(|n| n.saturating_sub(1));
    if planned.iter().all(|&n| n <= cap) {
        return;
    }
    let own = [0, 1].map(|k| chain_member_count(opts, k, info.lens[k], info.size, info.bend[k]));
    [plan.s, plan.t] = own.map(|n| params_from_counts(&[0.0, 1.0], &[n]));
    plan.warnings.push(format!(
        "its chains ask for {} x {} elements, over {cap} ({factor} x its longest side / size): meshed on its own {} x {}, not conforming with its neighbours there",
        planned[0], planned[1], own[0], own[1]
    ));
}

/// How many times `count_cap` (without its floor) a chain may give a face before it is meshed on its own: a ring
/// block's corner takes a few times its cap from the straight blocks beside it and must stay
/// conforming (a decoupled one inverted an element).
const DECOUPLE: usize = 4;

/// The long chain of `l` takes the piece's ends as fixed soft points and the piece's soft
/// points as its own; the piece's chain is left with nothing (its nodes are dictated).
fn absorb_piece(seeds: &mut HashMap<usize, ChainSeeds>, l: &Link) {
    let piece = seeds
        .remove(&l.piece.root)
        .unwrap_or_else(ChainSeeds::empty);
    let long = seeds.entry(l.long.root).or_insert_with(ChainSeeds::empty);
    long.ends
        .extend(l.ends().into_iter().filter(|&x| x > 1e-9 && x < 1.0 - 1e-9));
    let moved = |pts: &[(f64, usize)]| {
        pts.iter()
            .map(|&(c, w)| (l.piece_to_long(c), w))
            .collect::<Vec<_>>()
    };
    if piece.bend > 1 {
        let [a, b] = l.ends();
        long.mins.push((a.min(b), a.max(b), piece.bend));
    }
    long.points.extend(moved(&piece.points));
    long.alone.extend(moved(&piece.alone));
    long.longer = long.longer.max(piece.longer);
    long.merge_tol = long.merge_tol.max(piece.merge_tol);
    long.size = long.size.max(piece.size);
    seeds.insert(l.piece.root, ChainSeeds::empty());
}

/// The long chain's nodes within the piece of `l`, in the piece chain's coordinate.
fn piece_params(long: &[f64], l: &Link, tol: f64, reach: f64) -> Option<Vec<f64>> {
    let (x0, x1) = (l.x0, l.x1);
    let xs: Vec<f64> = long.iter().map(|&u| l.long.to_chain(u)).collect();
    // an end with no node of the long chain on it lost it to another member's piece end
    // within the sliver distance (the seeding keeps one node of the two): the piece ends at
    // that node, which its face's vertex takes, and keeps every node between
    let end = |x: f64| {
        let near = xs
            .iter()
            .copied()
            .min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs()));
        near.filter(|n| (n - x).abs() > tol && (n - x).abs() <= reach)
            .unwrap_or(x)
    };
    let (lo, hi) = (end(x0.min(x1)), end(x0.max(x1)));
    let mut ys: Vec<f64> = xs
        .iter()
        .copied()
        .filter(|&x| x >= lo - tol && x <= hi + tol)
        .map(|x| l.piece.to_chain(((x - x0) / (x1 - x0)).clamp(0.0, 1.0)))
        .collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    if let Some(f) = ys.first_mut() {
        *f = 0.0;
    }
    if let Some(l) = ys.last_mut() {
        *l = 1.0;
    }
    (ys.len() >= 2).then_some(ys)
}

/// Node fractions along a pair in the pair's own direction.
fn pair_params(params: &HashMap<usize, Vec<f64>>, at: ChainRef) -> Option<Vec<f64>> {
    params.get(&at.root).map(|p| {
        if at.flipped {
            p.iter().rev().map(|x| 1.0 - x).collect()
        } else {
            p.clone()
        }
    })
}

fn face_plan(
    f: usize,
    faces: &[&Face],
    infos: &[Option<FaceInfo>],
    chains: &mut Chains,
    params: &HashMap<usize, Vec<f64>>,
    partial: &[Vec<usize>],
    links: &Links,
) -> Option<FacePlan> {
    let info = infos[f].as_ref()?;
    let s = pair_params(params, chains.of(f, 0))?;
    let t = pair_params(params, chains.of(f, 1))?;
    let warnings = partial[f]
        .iter()
        .filter(|&&g| !links.tiled.contains(&(f.min(g), f.max(g))))
        .map(|&g| {
            format!(
                "{PARTIAL_SIDE} {} (a side of one ends inside a side of the other): their counts cannot be planned together and the meshes do not conform there",
                faces[g].label()
            )
        })
        .collect();
    Some(FacePlan {
        s,
        t,
        analysis: info.analysis.clone(),
        weld_at: Default::default(),
        warnings,
    })
}
