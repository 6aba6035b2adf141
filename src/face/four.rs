//! A 4-sided face: welds placed and reflected onto the sides as soft points (paper eqns 11-16),
//! the sides re-seeded (eqns 17-19), boundary-blended TFI (eqns 20-21), welds snapped onto their
//! nodes. Welds whose merged soft point would invert an element get soft points of their own.

use super::washer::{self, HoleBox};
use super::welds::{near_sides, place_welds, Placed};
use super::{finish, Assigned, FaceContext, FacePlan, Outcome};
use crate::error::Result;
use crate::geometry::geom::FaceSurface;
use crate::mesh::quality::quad_quality;
use crate::mesh::{from_grids, QuadMesh};
use crate::options::{Method, Tolerances};
use crate::report::{FaceLayout, FaceReport, WasherReport, WeldSkips};
use crate::tfi::coons::Coons;
use crate::tfi::counts::{least_counts, pair_count_or_given};
use crate::tfi::grid::{tfi, Grid, SideParams};
use crate::tfi::seeding::{merge_with_solo, node_params, with_lines, SoftPoint};
use crate::tfi::smooth::{SmoothStats, Smoother};
use crate::tfi::snap::{snap_nearest, Taken};
use glam::DVec3;
use std::collections::{BTreeSet, HashMap};

/// One 4-sided face being meshed: its Coons patch and what is derived from it once.
struct Four<'a, 'c> {
    ctx: &'c FaceContext<'a>,
    surf: &'a dyn FaceSurface,
    coons: Coons,
    plan: Option<&'c FacePlan>,
    tol: Tolerances,
    /// Longer side of each pair (P/Q, R/S): soft points merge and snap measured on it.
    longer: [f64; 2],
    /// Elements each pair needs for the surface's curvature, the other pair's taper and its
    /// sides' turning (`least_counts`).
    bend: [usize; 2],
    /// Mean length of each pair, for eqn 17.
    mean: [f64; 2],
    /// The holes' washer boxes (docs/method.md, "Washers") and their lines along each pair.
    boxes: Vec<HoleBox>,
    lines: [Vec<f64>; 2],
}

/// How far round a dragged weld node the smoothing reaches, in grid rings.
const SMOOTH_RINGS: usize = 3;
/// How far round a washer's box its smoothing reaches into the grid, in rows, and its sweeps.
const WASHER_REACH: usize = 2;
const WASHER_SWEEPS: usize = 30;

/// One meshing attempt with a given set of solo welds.
struct Attempt {
    grid: Grid,
    /// Node fractions along P/Q and R/S.
    params: [Vec<f64>; 2],
    assigned: Vec<Assigned>,
    soft: [Vec<SoftPoint>; 2],
    warnings: Vec<String>,
}

/// Mesh a 4-sided face at element size `size` (node parameters from `plan` when given).
pub(crate) fn mesh_four(
    ctx: &FaceContext,
    coons: Coons,
    plan: Option<&FacePlan>,
    size: f64,
) -> Result<(QuadMesh, FaceReport)> {
    let mut four = Four::new(ctx, coons, plan, size);
    if !ctx.inner.is_empty() {
        four.boxes =
            washer::boxes(ctx.inner, &four.coons, four.surf, four.tol.size).map_err(|why| {
                crate::error::Error::Unmappable {
                    face: ctx.face.label(),
                    what: format!("{} hole(s), no washer layout: {why}", ctx.inner.len()),
                }
            })?;
        four.lines = washer::lines(&four.boxes);
    }
    let tol = four.tol;
    let mut skips = WeldSkips::new(ctx.face, ctx.opts.skip_bad_welds);
    let mut placed = match ctx.opts.method {
        Method::Plain => vec![],
        _ => place_welds(four.surf, &four.coons, ctx.welds, tol.weld, &mut skips)?,
    };
    if ctx.opts.method == Method::Constrained {
        near_sides(&mut placed, &four.coons, tol.edge, ctx.face.block.is_some());
    }
    // Welds whose merged node would invert an element get soft points of their own: a thin
    // element is better than an inverted one. Each pass splits at least one weld off, so the
    // loop ends within placed.len() + 1 passes. A planned face only reports them.
    let mut solo: BTreeSet<usize> = Default::default();
    let attempt = loop {
        let attempt = four.attempt(&placed, &solo)?;
        let split = four.welds_to_split(&attempt, &placed, &solo);
        if split.is_empty() || plan.is_some() {
            solo.extend(split);
            break attempt;
        }
        solo.extend(split);
    };
    four.assemble(placed, attempt, skips, &solo)
}

/// The side parameters of a face meshed with no welds and no plan: what the grid of
/// [`mesh_four`] is made from, for a writer that makes its rows itself (`face::deferred`).
pub(crate) fn plain_side_params(
    ctx: &FaceContext,
    coons: Coons,
    size: f64,
) -> Result<(Coons, SideParams, Vec<String>)> {
    let four = Four::new(ctx, coons, None, size);
    let mut warnings = vec![];
    let (sp, _) = four.side_params(&[vec![], vec![]], &mut warnings)?;
    Ok((four.coons, sp, warnings))
}

impl<'a, 'c> Four<'a, 'c> {
    fn new(ctx: &'c FaceContext<'a>, coons: Coons, plan: Option<&'c FacePlan>, size: f64) -> Self {
        let tol = Tolerances::for_size(size, ctx.opts);
        let longer = [
            coons.p.length().max(coons.q.length()),
            coons.r.length().max(coons.s.length()),
        ];
        let mean = [
            0.5 * (coons.p.length() + coons.q.length()),
            0.5 * (coons.r.length() + coons.s.length()),
        ];
        Four {
            ctx,
            surf: ctx.face.surface.as_ref(),
            mean,
            longer,
            bend: least_counts(ctx.face.surface.as_ref(), &coons, tol.size),
            coons,
            plan,
            tol,
            boxes: vec![],
            lines: [vec![], vec![]],
        }
    }
}

impl Four<'_, '_> {
    /// Soft points, node parameters, TFI and the welds' nodes, with the welds in `solo` kept
    /// on soft points of their own.
    fn attempt(&self, placed: &[Placed], solo: &BTreeSet<usize>) -> Result<Attempt> {
        let mut warnings = vec![];
        let soft = match self.ctx.opts.method {
            Method::Constrained => [0, 1].map(|k| self.soft_points(placed, solo, k)),
            _ => [vec![], vec![]],
        };
        // the washers' box lines are lines of every method's grid
        let soft = if self.boxes.is_empty() {
            soft
        } else {
            let [a, b] = soft;
            let with = |k: usize, v| with_lines(v, &self.lines[k], self.longer[k], self.tol.merge);
            [with(0, a), with(1, b)]
        };
        let (sp, [idx_s, idx_t]) = self.side_params(&soft, &mut warnings)?;
        let mut grid = tfi(&self.coons, &sp, self.surf, Some(self.ctx.face));
        let assigned = match self.ctx.opts.method {
            Method::Plain => vec![],
            Method::Constrained => {
                let along = [(&sp.p[..], &idx_s[..]), (&sp.r[..], &idx_t[..])];
                self.assign_constrained(&mut grid, placed, &soft, along, &mut warnings)
            }
            Method::Snap => self.assign_snap(&mut grid, placed),
        };
        Ok(Attempt {
            grid,
            params: [sp.p, sp.r],
            assigned,
            soft,
            warnings,
        })
    }

    /// The sides' node parameters (the plan's, or from the counts and the soft points) and
    /// each soft point's node index along its pair; refused beyond `max_nodes`.
    fn side_params(
        &self,
        soft: &[Vec<SoftPoint>; 2],
        warnings: &mut Vec<String>,
    ) -> Result<(SideParams, [Vec<usize>; 2])> {
        let params: [(Vec<f64>, Vec<usize>); 2] = match self.plan {
            // the shell's plan: soft points of every face on the chain are in it already
            Some(plan) => [(plan.s.clone(), vec![]), (plan.t.clone(), vec![])],
            None => [0, 1].map(|k| {
                let given = self.ctx.opts.counts.map(|c| [c.0, c.1][k]);
                let n = soft[k].len();
                let m = pair_count_or_given(self.mean[k], self.tol.size, n, given, warnings);
                let m = if given.is_some() {
                    m
                } else {
                    m.max(self.bend[k])
                };
                node_params(m, &soft[k])
            }),
        };
        let [(ps, idx_s), (pt, idx_t)] = params;
        self.ctx.check_nodes(ps.len().saturating_mul(pt.len()))?;
        let sp = SideParams {
            p: ps.clone(),
            q: ps,
            r: pt.clone(),
            s: pt,
        };
        Ok((sp, [idx_s, idx_t]))
    }

    /// Soft points along pair `k` (0: s on P/Q, 1: t on R/S), merged but for the solo welds
    /// and the welds on a side of the other pair (their node is at their foot exactly).
    fn soft_points(&self, placed: &[Placed], solo: &BTreeSet<usize>, k: usize) -> Vec<SoftPoint> {
        let pts: Vec<(f64, usize)> = placed
            .iter()
            .enumerate()
            .filter(|(_, p)| !p.on_side[k])
            .map(|(i, p)| (p.st[k], i))
            .collect();
        let (alone, rest): (Vec<_>, Vec<_>) = pts
            .into_iter()
            .partition(|&(_, i)| solo.contains(&i) || placed[i].on_side[1 - k]);
        merge_with_solo(&rest, &alone, self.longer[k], self.tol.merge)
    }

    /// Grid index along pair `k` of the weld `placed` at parameter `x`: its soft point's node,
    /// or on a planned face the node at the fraction the plan gave its soft point (a line
    /// nearer the weld may be another's), else the nearest node parameter (an interior one
    /// unless the weld sits on a side: its merged soft point may lie nearer the side than to
    /// any interior line).
    fn index_along(
        &self,
        (params, idx): (&[f64], &[usize]),
        soft: &[SoftPoint],
        (k, on_side): (usize, bool),
        (placed, weld): (usize, usize),
        x: f64,
    ) -> usize {
        if let Some(plan) = self.plan {
            let nearest = |x: f64, range: std::ops::Range<usize>| {
                range
                    .min_by(|&a, &b| (params[a] - x).abs().total_cmp(&(params[b] - x).abs()))
                    .unwrap_or(0)
            };
            // the plan's line, unless it is farther from the weld than a merge would move it
            // (a chain's fractions need not be this face's: a weld near the end of a piece
            // of a long chain)
            let planned = plan.weld_at[k].get(&weld).copied();
            if let Some(at) =
                planned.filter(|at| !on_side && (at - x).abs() * self.longer[k] <= self.tol.merge)
            {
                return nearest(at, 0..params.len());
            }
            let on_side = on_side || params.len() < 3;
            let range = if on_side {
                0..params.len()
            } else {
                1..params.len() - 1
            };
            return nearest(x, range);
        }
        let last = params.len() - 1;
        soft.iter()
            .position(|g| g.welds.contains(&placed))
            .map(|gi| idx[gi + 1])
            .unwrap_or(if x < 0.5 { 0 } else { last })
    }

    /// Each weld on the node at its soft points' indices, which moves exactly onto it (interior
    /// nodes only; a node never takes two welds unless they are at one spot).
    fn assign_constrained(
        &self,
        grid: &mut Grid,
        placed: &[Placed],
        soft: &[Vec<SoftPoint>; 2],
        along: [(&[f64], &[usize]); 2],
        warnings: &mut Vec<String>,
    ) -> Vec<Assigned> {
        let (m, n) = (grid.m, grid.n);
        let mut taken: HashMap<usize, usize> = Default::default();
        let mut assigned = Vec::with_capacity(placed.len());
        for (k, pl) in placed.iter().enumerate() {
            let [i, j] = [0, 1].map(|d| {
                let on_side = (d, pl.on_side[d]);
                self.index_along(along[d], &soft[d], on_side, (k, pl.weld), pl.st[d])
            });
            let node = grid.idx(i, j);
            let moved = grid.xyz[node].distance(pl.point);
            assigned.push(Assigned {
                placed: k,
                node,
                moved,
            });
            if let Some(&other) = taken.get(&node) {
                // two welds on one node: fine when they are at one spot, else unmet
                let d = placed[other].point.distance(pl.point);
                if d > 1e-6 * self.ctx.face_size {
                    let id = |p: &Placed| &self.ctx.welds[p.weld].id;
                    warnings.push(format!(
                        "weld {} shares a node with weld {} ({:.4} apart): its soft points merged in both directions",
                        id(pl), id(&placed[other]), d
                    ));
                }
                continue;
            }
            taken.insert(node, k);
            if !(i == 0 || j == 0 || i == m || j == n) {
                self.move_node(grid, node, pl);
            }
        }
        self.average_shared_nodes(grid, placed, &assigned);
        assigned
    }

    /// An interior node shared by several welds sits at their average location (the mean of
    /// their (u,v) on the surface), so none of a pair is farther from it than half their spread.
    fn average_shared_nodes(&self, grid: &mut Grid, placed: &[Placed], assigned: &[Assigned]) {
        let (m, n) = (grid.m, grid.n);
        for (node, members) in shared_nodes(assigned) {
            let (i, j) = (node % (m + 1), node / (m + 1));
            if i == 0 || j == 0 || i == m || j == n {
                continue;
            }
            let uv =
                members.iter().map(|&k| placed[k].uv).sum::<glam::DVec2>() / members.len() as f64;
            grid.uv[node] = uv;
            grid.xyz[node] = self.surf.eval(uv);
            grid.nrm[node] = self.surf.normal(uv);
        }
    }

    /// The paper's Fig. 5 baseline: each weld takes its nearest free interior node.
    fn assign_snap(&self, grid: &mut Grid, placed: &[Placed]) -> Vec<Assigned> {
        let (m, n) = (grid.m, grid.n);
        let targets: Vec<DVec3> = placed.iter().map(|p| p.point).collect();
        let interior: Vec<usize> = (1..n)
            .flat_map(|j| (1..m).map(move |i| (i, j)))
            .map(|(i, j)| grid.idx(i, j))
            .collect();
        let taken = snap_nearest(&grid.xyz, &interior, &targets);
        taken
            .into_iter()
            .map(
                |Taken {
                     target,
                     node,
                     distance,
                 }| {
                    self.move_node(grid, node, &placed[target]);
                    Assigned {
                        placed: target,
                        node,
                        moved: distance,
                    }
                },
            )
            .collect()
    }

    fn move_node(&self, grid: &mut Grid, node: usize, pl: &Placed) {
        grid.xyz[node] = pl.point;
        grid.uv[node] = pl.uv;
        grid.nrm[node] = self.surf.normal(pl.uv);
    }

    /// Welds (not yet solo) to give soft points of their own: those whose node moved and left a
    /// nearly inverted quad beside it, and those sharing a node that is farther from them than
    /// 0.55 × their distance to the nearest other weld (docs/method.md, "Snap").
    fn welds_to_split(
        &self,
        at: &Attempt,
        placed: &[Placed],
        solo: &BTreeSet<usize>,
    ) -> Vec<usize> {
        if self.ctx.opts.method != Method::Constrained {
            return vec![];
        }
        let grid = &at.grid;
        let (m, n) = (grid.m, grid.n);
        let mut out = vec![];
        for (node, members) in shared_nodes(&at.assigned) {
            for &k in &members {
                let nearest = (0..placed.len())
                    .filter(|&o| o != k)
                    .map(|o| placed[o].point.distance(placed[k].point))
                    .fold(f64::INFINITY, f64::min);
                let off = grid.xyz[node].distance(placed[k].point);
                if off > 0.55 * nearest + 1e-9 * self.ctx.face_size && !solo.contains(&k) {
                    out.push(k);
                }
            }
        }
        for a in &at.assigned {
            let (i, j) = (a.node % (m + 1), a.node / (m + 1));
            let on_boundary = i == 0 || j == 0 || i == m || j == n;
            if a.moved <= 1e-9 * self.ctx.face_size || solo.contains(&a.placed) || on_boundary {
                continue;
            }
            let up = self.surf.normal(grid.uv[a.node]) * self.ctx.outward;
            let bad = [(i - 1, j - 1), (i, j - 1), (i, j), (i - 1, j)]
                .iter()
                .any(|&(a, b)| {
                    let q = [(a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1)]
                        .map(|(x, y)| grid.xyz[grid.idx(x, y)]);
                    quad_quality(&q, Some(up)).scaled_jacobian < 0.1
                });
            if bad && !out.contains(&a.placed) {
                out.push(a.placed);
            }
        }
        out
    }

    /// Constrained smoothing round the weld nodes that were dragged onto their welds, weld
    /// nodes and the boundary fixed.
    fn smooth(&self, grid: &mut Grid, assigned: &[Assigned]) -> Option<SmoothStats> {
        if self.ctx.opts.method != Method::Constrained || self.ctx.opts.smooth == 0 {
            return None;
        }
        let seeds: Vec<usize> = assigned
            .iter()
            .filter(|a| a.moved > 1e-9 * self.ctx.face_size)
            .map(|a| a.node)
            .collect();
        if seeds.is_empty() {
            return None;
        }
        let mut fixed = vec![false; grid.xyz.len()];
        for a in assigned {
            fixed[a.node] = true;
        }
        let mut s = Smoother {
            grid,
            surf: self.surf,
            outward: self.ctx.outward,
            fixed: &fixed,
        };
        Some(s.smooth_near(&seeds, SMOOTH_RINGS, self.ctx.opts.smooth))
    }

    /// The washers round the holes on `grid`: the boxes on the grid, a ring each, and per
    /// assigned weld the washer node it takes when its grid node is inside a box.
    #[allow(clippy::type_complexity)]
    fn washers(
        &self,
        grid: &Grid,
        params: &[Vec<f64>; 2],
        placed: &[Placed],
        assigned: &[Assigned],
    ) -> Result<(
        Vec<washer::OnGrid>,
        Vec<washer::Ring>,
        Vec<Option<(usize, usize, usize, f64, bool)>>,
    )> {
        let ctx = self.ctx;
        let refuse = |why: String| crate::error::Error::Unmappable {
            face: ctx.face.label(),
            what: format!("{} hole(s), no washer layout: {why}", ctx.inner.len()),
        };
        let (ps, pt) = (&params[0], &params[1]);
        let on = washer::on_grid(&self.boxes, ps, pt, self.tol.size).map_err(refuse)?;
        let mut rings = Vec::with_capacity(on.len());
        for (b, g) in self.boxes.iter().zip(&on) {
            let hole = &ctx.inner[b.hole];
            let ring = washer::ring(ctx.face, grid, g, hole, ctx.outward)
                .ok_or_else(|| refuse(format!("hole {}'s washer would fold", b.hole + 1)))?;
            rings.push(ring);
        }
        let mut taken: Vec<Vec<usize>> = vec![vec![]; on.len()];
        let mut in_washer = Vec::with_capacity(assigned.len());
        for a in assigned {
            let (i, j) = (a.node % (grid.m + 1), a.node / (grid.m + 1));
            let Some(b) = on.iter().position(|g| g.holds(i, j)) else {
                in_washer.push(None);
                continue;
            };
            let pl = &placed[a.placed];
            let (row, col, moved, on_hole) = washer::take_node(
                &mut rings[b],
                grid,
                &mut taken[b],
                (pl.uv, pl.point),
                self.surf,
                self.tol.size,
            )
            .ok_or_else(|| refuse("too many welds in one washer".into()))?;
            in_washer.push(Some((b, row, col, moved, on_hole)));
        }
        Ok((on, rings, in_washer))
    }

    /// The mesh and report from the last attempt.
    fn assemble(
        &self,
        mut placed: Vec<Placed>,
        at: Attempt,
        skips: WeldSkips,
        solo: &BTreeSet<usize>,
    ) -> Result<(QuadMesh, FaceReport)> {
        let ctx = self.ctx;
        let mut warnings = skips.warnings;
        warnings.extend(at.warnings);
        let solo_ids: Vec<String> = solo
            .iter()
            .map(|&k| ctx.welds[placed[k].weld].id.clone())
            .collect();
        if !solo_ids.is_empty() && self.plan.is_none() {
            warnings.push(format!(
                "welds {} kept their own grid lines: merging them would have inverted elements",
                solo_ids.join(", ")
            ));
        }
        let (merged, merged_groups) = merged_groups(&at.soft, &placed, ctx);
        let counts = vec![at.grid.m, at.grid.n];
        let mut grid = at.grid;
        let smoothing = self.smooth(&mut grid, &at.assigned);
        let cut = if self.boxes.is_empty() {
            None
        } else {
            Some(self.washers(&grid, &at.params, &placed, &at.assigned)?)
        };
        let (m, n, nodes) = (grid.m, grid.n, grid.xyz.len());
        let (mut mesh, maps) = from_grids(
            ctx.face.index,
            &super::face_name(ctx.face),
            vec![grid],
            ctx.outward,
            ctx.dedup_tol,
        );
        let map: Vec<usize> = match maps.into_iter().next() {
            Some(map) if !map.is_empty() => map,
            _ => (0..nodes).collect(),
        };
        let mut assigned = at.assigned;
        let mut washers = vec![];
        match cut {
            None => {
                for a in &mut assigned {
                    a.node = map[a.node];
                }
            }
            Some((on, rings, in_washer)) => {
                washers = self
                    .boxes
                    .iter()
                    .zip(&rings)
                    .map(|(b, w)| WasherReport {
                        hole: b.hole + 1,
                        rings: w.rings,
                        hole_nodes: w.box_nodes.len(),
                    })
                    .collect();
                let (new, starts) = washer::insert(&mut mesh, m, &map, &on, &rings, ctx.outward);
                for (a, w) in assigned.iter_mut().zip(in_washer) {
                    match w {
                        Some((b, row, col, moved, on_hole)) => {
                            a.node = new[starts[b] + rings[b].at(row, col)];
                            a.moved = moved;
                            if on_hole {
                                // reported on-boundary
                                placed[a.placed].on_side = [true; 2];
                            }
                        }
                        None => a.node = new[map[a.node]],
                    }
                }
                let ends = (&new[..], &starts[..]);
                let mut free = washer::movable((m, n), &map, &on, &rings, ends, WASHER_REACH);
                free.retain(|k| assigned.iter().all(|a| a.node != *k));
                crate::mesh::relax::relax(&mut mesh, &free, self.surf, WASHER_SWEEPS);
            }
        }
        let outcome = Outcome {
            placed,
            assigned,
            merged,
            merged_groups,
            skipped: skips.skipped,
            warnings,
            counts,
            sides: 4,
            node_tol: self.tol.node,
        };
        let mut report = finish(ctx, outcome, &[], &mut mesh);
        report.smoothing = smoothing;
        report.washers = washers;
        report.layout = Some(if report.washers.is_empty() {
            FaceLayout::Map
        } else {
            FaceLayout::Washers
        });
        if self.plan.is_some() {
            // the shell plan merged them: it must be made again with these welds solo
            report.needs_solo = solo_ids;
        }
        Ok((mesh, report))
    }
}

/// The nodes that several welds share, with the placed welds on each.
fn shared_nodes(assigned: &[Assigned]) -> Vec<(usize, Vec<usize>)> {
    let mut by_node: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for a in assigned {
        by_node.entry(a.node).or_default().push(a.placed);
    }
    by_node.into_iter().filter(|(_, m)| m.len() > 1).collect()
}

/// Per placed weld whether its soft point merged, and the merged groups by weld id.
fn merged_groups(
    soft: &[Vec<SoftPoint>; 2],
    placed: &[Placed],
    ctx: &FaceContext,
) -> (Vec<bool>, Vec<Vec<String>>) {
    let mut flags = vec![false; placed.len()];
    let mut groups = Vec::new();
    for g in soft.iter().flatten().filter(|g| g.welds.len() > 1) {
        for &k in &g.welds {
            flags[k] = true;
        }
        let mut members: Vec<usize> = g.welds.iter().map(|&k| placed[k].weld).collect();
        members.sort_unstable();
        groups.push(
            members
                .into_iter()
                .map(|w| ctx.welds[w].id.clone())
                .collect(),
        );
    }
    (flags, groups)
}
