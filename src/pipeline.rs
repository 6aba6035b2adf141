//! MeshOptions and mesh_face(): the only place that chains the stages.

use crate::coons::Coons;
use crate::error::{Error, Result};
use crate::geom::{project, FaceSurface};
use crate::grid::{tfi, Grid, SideParams};
use crate::mesh::{from_grids, QuadMesh, WeldNode};
use crate::model::Face;
use crate::param::Chain;
use crate::quality::{mesh_quality, quad_quality, summary, Limits, QualitySummary};
use crate::seeding::{merge_with_solo, node_params, pair_count, SoftPoint};
use crate::sides::{analyse, Sides};
use crate::snap::{snap_nearest, Taken};
use crate::welds::Weld;
use glam::{DVec2, DVec3};
use serde::Serialize;

/// How welds are honoured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// TFI, welds ignored.
    Plain,
    /// The paper's Fig. 5 baseline: plain TFI, then each weld takes its nearest free interior node.
    Snap,
    /// The paper's method: inverse Coons, soft points, re-seeded boundary, blended TFI, exact snap.
    Constrained,
}

/// Options of one meshing run. Lengths are in the model's units (mm for cadquery files).
#[derive(Clone, Debug)]
pub struct MeshOptions {
    /// Target element size.
    pub size: Option<f64>,
    /// Element counts (along P/Q, along R/S); overrides `size` for the counts.
    pub counts: Option<(usize, usize)>,
    /// Loop vertex indices of the corners (3 or 4).
    pub corners: Option<Vec<usize>>,
    pub method: Method,
    /// Soft points closer than this merge (default 0.5 × size).
    pub merge_tol: Option<f64>,
    /// Welds farther than this from the surface are refused (default 0.5 × size).
    pub weld_tol: Option<f64>,
    /// Skip (and report) bad welds instead of failing.
    pub skip_bad_welds: bool,
    /// Refuse meshes with more nodes than this.
    pub max_nodes: usize,
    /// Fill faces that cannot be mapped with triangles (`--fallback tri`) instead of leaving them out.
    pub fallback_tri: bool,
    /// Quality limits for the report.
    pub limits: Limits,
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions {
            size: None,
            counts: None,
            corners: None,
            method: Method::Plain,
            merge_tol: None,
            weld_tol: None,
            skip_bad_welds: false,
            max_nodes: 20_000_000,
            fallback_tri: false,
            limits: Limits::default(),
        }
    }
}

/// What happened to one weld.
#[derive(Clone, Debug, Serialize)]
pub struct WeldReport {
    pub id: String,
    /// Global 0-based node index (in the written OBJ's vertex order).
    pub node: usize,
    /// Distance from the weld to the surface.
    pub offset: f64,
    /// Coons (s, t) of the weld.
    pub st: [f64; 2],
    /// Newton iterations of the inverse Coons solve.
    pub iterations: usize,
    /// true when its soft point merged with another weld's.
    pub merged: bool,
    /// How far its node moved to take it (0 for an unmerged constrained weld).
    pub snap_distance: f64,
    /// Distance from the weld's surface point to its node in the final mesh.
    pub node_distance: f64,
    /// Another weld at the same spot shares this node.
    pub shared: bool,
}

/// A weld left out with `--skip-bad-welds`.
#[derive(Clone, Debug, Serialize)]
pub struct SkippedWeld {
    pub id: String,
    pub reason: String,
}

/// Per-face result, as in the JSON report.
#[derive(Clone, Debug, Serialize)]
pub struct FaceReport {
    pub face: usize,
    pub step_id: Option<u64>,
    pub status: String,
    pub sides: usize,
    pub nodes: usize,
    pub quads: usize,
    /// Triangles of a face filled by `--fallback tri` (0 for a mapped face).
    pub triangles: usize,
    /// Elements along P/Q and along R/S (for a 3-sided face: its three sides).
    pub counts: Vec<usize>,
    pub welds: Vec<WeldReport>,
    pub skipped_welds: Vec<SkippedWeld>,
    /// Weld ids whose soft points merged, one list per merged group.
    pub merged_groups: Vec<Vec<String>>,
    pub warnings: Vec<String>,
    /// Element quality against the limits (quads).
    pub quality: QualitySummary,
    /// Triangle quality of a face filled by `--fallback tri`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub triangle_quality: Option<crate::quality::TriSummary>,
    /// Wall time of the stages, milliseconds: analyse (boundary and sides), grid (seeding, TFI,
    /// snap and assembly), quality.
    pub timings_ms: std::collections::BTreeMap<String, f64>,
    /// Planned faces only: welds whose merged soft point inverts an element here, so the shell
    /// plan should keep them solo ([`plan_shell_solo`]) and mesh again.
    #[serde(skip)]
    pub needs_solo: Vec<String>,
}

impl FaceReport {
    /// The report of a face that could not be meshed.
    pub fn failed(face: &Face, e: &Error) -> FaceReport {
        FaceReport {
            face: face.index,
            step_id: face.step_id,
            status: match e {
                Error::Unmappable { .. } => "unmappable".into(),
                _ => "failed".into(),
            },
            sides: 0,
            nodes: 0,
            quads: 0,
            triangles: 0,
            counts: vec![],
            welds: vec![],
            skipped_welds: vec![],
            merged_groups: vec![],
            warnings: vec![e.to_string()],
            quality: QualitySummary::default(),
            triangle_quality: None,
            timings_ms: Default::default(),
            needs_solo: vec![],
        }
    }
}

/// A weld projected onto the face.
#[derive(Clone, Debug)]
struct Placed {
    weld: usize,
    uv: DVec2,
    point: DVec3,
    offset: f64,
    st: DVec2,
    iterations: usize,
}

impl MeshOptions {
    /// Triangle size for a face filled by `--fallback tri`: `size`, or with `counts` M,N the
    /// size that gives a 4-sided face of the same boundary length M,N elements.
    pub fn fill_size(&self, face: &Face) -> Result<f64> {
        match (self.size, self.counts) {
            (None, Some((m, n))) if m > 0 && n > 0 => {
                let perimeter: f64 = crate::param::sample_loops(face)
                    .iter()
                    .map(|l| {
                        let n = l.pts.len();
                        (0..n)
                            .map(|i| l.pts[i].p.distance(l.pts[(i + 1) % n].p))
                            .sum::<f64>()
                    })
                    .sum();
                Ok(perimeter / (2 * (m + n)) as f64)
            }
            _ => element_size(self, &[1.0, 1.0]),
        }
    }

    /// Refuse a size or counts that cannot mesh anything.
    pub fn validate(&self) -> Result<()> {
        element_size(self, &[1.0, 1.0]).map(|_| ())
    }
}

fn element_size(opts: &MeshOptions, lens: &[f64]) -> Result<f64> {
    if let Some(s) = opts.size {
        if !(s.is_finite() && s > 0.0) {
            return Err(Error::Options(format!(
                "--size must be a positive number, got {s}"
            )));
        }
        return Ok(s);
    }
    if let Some((m, n)) = opts.counts {
        if m == 0 || n == 0 {
            return Err(Error::Options(format!(
                "--counts must be positive, got {m},{n}"
            )));
        }
        let (a, b) = (lens[0] / m as f64, lens[1] / n as f64);
        return Ok(0.5 * (a + b));
    }
    Err(Error::Options("give --size S or --counts M,N".into()))
}

/// Mesh one face. Welds are in model units; only those that project onto this face are used.
pub fn mesh_face(
    face: &Face,
    welds: &[Weld],
    opts: &MeshOptions,
) -> Result<(QuadMesh, FaceReport)> {
    mesh_face_planned(face, welds, opts, None)
}

/// Node parameters decided for a face by [`plan_shell`], so that faces sharing edges conform.
#[derive(Clone, Debug)]
pub struct FacePlan {
    /// Node fractions along P and Q (m + 1).
    pub s: Vec<f64>,
    /// Node fractions along R and S (n + 1).
    pub t: Vec<f64>,
    /// The face's boundary analysis the plan was made from, so meshing need not redo it.
    pub analysis: std::sync::Arc<crate::sides::Analysis>,
    /// Neighbours that share only part of a side with this face (a vertex of one inside a
    /// side of the other): the plan cannot make the meshes conform there.
    pub warnings: Vec<String>,
}

/// Mesh one face, with its side node parameters given by a shell plan when `plan` is Some.
pub fn mesh_face_planned(
    face: &Face,
    welds: &[Weld],
    opts: &MeshOptions,
    plan: Option<&FacePlan>,
) -> Result<(QuadMesh, FaceReport)> {
    let t0 = std::time::Instant::now();
    let an = match plan {
        Some(p) => (*p.analysis).clone(),
        None => analyse(face, opts.corners.as_deref()),
    };
    let t_analyse = t0.elapsed().as_secs_f64() * 1e3;
    let sides = an.sides.map_err(|what| Error::Unmappable {
        face: face.label(),
        what,
    })?;
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let outward = if face.orientation { 1.0 } else { -1.0 };
    let merge_tol_face = 1e-7 * an.size;
    let (mesh, mut report) = match sides {
        Sides::Four { p, q, r, s, .. } => {
            let lens = [
                0.5 * (p.length() + q.length()),
                0.5 * (r.length() + s.length()),
            ];
            let size = element_size(opts, &lens)?;
            let coons = Coons::new(p, q, r, s);
            mesh_four(
                face,
                surf,
                coons,
                plan,
                welds,
                opts,
                size,
                an.size,
                outward,
                merge_tol_face,
            )
        }
        Sides::Three { sides, .. } => {
            let lens: Vec<f64> = sides.iter().map(|c| c.length()).collect();
            let size = element_size(opts, &[lens[0], 0.5 * (lens[1] + lens[2])])?;
            mesh_three(
                face,
                surf,
                sides,
                welds,
                opts,
                size,
                outward,
                merge_tol_face,
            )
        }
    }?;
    let t_grid = t0.elapsed().as_secs_f64() * 1e3 - t_analyse;
    if let Some(p) = plan {
        report.warnings.extend(p.warnings.iter().cloned());
    }
    let mut mesh = mesh;
    mesh.quality = mesh_quality(&mesh);
    report.quality = summary(&mesh.quality, &opts.limits);
    let t_quality = t0.elapsed().as_secs_f64() * 1e3 - t_analyse - t_grid;
    report.timings_ms = [
        ("analyse", t_analyse),
        ("grid", t_grid),
        ("quality", t_quality),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    Ok((mesh, report))
}

fn check_nodes(face: &Face, nodes: usize, opts: &MeshOptions) -> Result<()> {
    if nodes > opts.max_nodes {
        return Err(Error::Options(format!(
            "{}: the mesh would have {nodes} nodes, more than --max-nodes {} (use a larger --size)",
            face.label(),
            opts.max_nodes
        )));
    }
    Ok(())
}

/// Project welds onto the face and find their Coons (s, t); bad ones are errors or skipped.
#[allow(clippy::too_many_arguments)]
fn place_welds(
    face: &Face,
    surf: &dyn FaceSurface,
    coons: &Coons,
    welds: &[Weld],
    weld_tol: f64,
    skip: bool,
    skipped: &mut Vec<SkippedWeld>,
    warnings: &mut Vec<String>,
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
        let pr = project(surf, weld.point, best);
        let mut bad = |what: String| -> Result<()> {
            if skip {
                warnings.push(format!("weld {} skipped: {what}", weld.id));
                skipped.push(SkippedWeld {
                    id: weld.id.clone(),
                    reason: what,
                });
                Ok(())
            } else {
                Err(Error::Weld {
                    face: face.label(),
                    weld: weld.id.clone(),
                    what,
                })
            }
        };
        if !pr.converged && pr.distance > weld_tol {
            bad(format!(
                "point inversion did not converge (residual distance {:.3e})",
                pr.distance
            ))?;
            continue;
        }
        if pr.distance > weld_tol {
            bad(format!(
                "{:.4} from the surface, more than --weld-tol {:.4}",
                pr.distance, weld_tol
            ))?;
            continue;
        }
        let inv = coons.inverse(pr.uv);
        if !inv.converged {
            bad(format!(
                "inverse Coons did not converge (residual {:.3e} in (u,v) after {} iterations)",
                inv.residual, inv.iterations
            ))?;
            continue;
        }
        let eps = 1e-9;
        if inv.st.x < -eps || inv.st.y < -eps || inv.st.x > 1.0 + eps || inv.st.y > 1.0 + eps {
            bad(format!(
                "outside the face (Coons s = {:.4}, t = {:.4}; {:.4} from the surface)",
                inv.st.x, inv.st.y, pr.distance
            ))?;
            continue;
        }
        out.push(Placed {
            weld: w,
            uv: pr.uv,
            point: pr.point,
            offset: pr.distance,
            st: inv.st.clamp(DVec2::ZERO, DVec2::ONE),
            iterations: inv.iterations,
        });
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn mesh_four(
    face: &Face,
    surf: &dyn FaceSurface,
    coons: Coons,
    plan: Option<&FacePlan>,
    welds: &[Weld],
    opts: &MeshOptions,
    size: f64,
    face_size: f64,
    outward: f64,
    dedup_tol: f64,
) -> Result<(QuadMesh, FaceReport)> {
    let lp = coons.p.length().max(coons.q.length());
    let lr = coons.r.length().max(coons.s.length());
    let mean_s = 0.5 * (coons.p.length() + coons.q.length());
    let mean_t = 0.5 * (coons.r.length() + coons.s.length());
    let merge_tol = opts.merge_tol.unwrap_or(0.5 * size);
    let weld_tol = opts.weld_tol.unwrap_or(0.5 * size);
    let mut warnings = Vec::new();
    let mut skipped = Vec::new();
    let placed = if opts.method == Method::Plain {
        Vec::new()
    } else {
        place_welds(
            face,
            surf,
            &coons,
            welds,
            weld_tol,
            opts.skip_bad_welds,
            &mut skipped,
            &mut warnings,
        )?
    };

    // soft points (constrained only); welds within a twentieth of an element of a side sit on it
    let side_tol_s = 0.05 * size / lp.max(f64::MIN_POSITIVE);
    let side_tol_t = 0.05 * size / lr.max(f64::MIN_POSITIVE);
    let interior = |x: f64, tol: f64| x > tol && x < 1.0 - tol;
    // a weld next to a side takes, along that side, the exact fraction of its projection on it
    let mut placed = placed;
    if opts.method == Method::Constrained {
        for pl in &mut placed {
            if pl.st.x <= side_tol_s {
                pl.st.y = coons.r.nearest_fraction(pl.point);
            } else if pl.st.x >= 1.0 - side_tol_s {
                pl.st.y = coons.s.nearest_fraction(pl.point);
            }
            if pl.st.y <= side_tol_t {
                pl.st.x = coons.p.nearest_fraction(pl.point);
            } else if pl.st.y >= 1.0 - side_tol_t {
                pl.st.x = coons.q.nearest_fraction(pl.point);
            }
        }
    }
    // Welds whose merged node would invert an element get soft points of their own: a thin
    // element is better than an inverted one. Each pass splits at least one weld off, so the
    // loop ends within placed.len() + 1 passes.
    let mut solo: std::collections::BTreeSet<usize> = Default::default();
    let mut warnings_base = std::mem::take(&mut warnings);
    let (grid, assigned, soft_s, soft_t) = loop {
        let mut warnings_pass = warnings_base.clone();
        let warnings = &mut warnings_pass;
        let soft_points = |coord: fn(&Placed) -> f64, tol: f64, longer: f64| {
            let pts: Vec<(f64, usize)> = placed
                .iter()
                .enumerate()
                .filter(|(_, p)| interior(coord(p), tol))
                .map(|(k, p)| (coord(p), k))
                .collect();
            let (alone, rest): (Vec<_>, Vec<_>) =
                pts.into_iter().partition(|(_, k)| solo.contains(k));
            merge_with_solo(&rest, &alone, longer, merge_tol)
        };
        let (soft_s, soft_t) = if opts.method == Method::Constrained {
            (
                soft_points(|p| p.st.x, side_tol_s, lp),
                soft_points(|p| p.st.y, side_tol_t, lr),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        let count =
            |mean: f64, given: Option<usize>, soft: &[SoftPoint], warnings: &mut Vec<String>| {
                let need = soft.len() + 1;
                match given {
                    Some(c) if c < need => {
                        warnings.push(format!(
                            "count {c} raised to {need} to give {} soft points their own nodes",
                            soft.len()
                        ));
                        need
                    }
                    Some(c) => c,
                    None => pair_count(mean, size, soft.len()),
                }
            };
        let ((ps, idx_s), (pt, idx_t)) = match plan {
            // the shell's plan: soft points of every face on the chain are in it already
            Some(plan) => ((plan.s.clone(), vec![]), (plan.t.clone(), vec![])),
            None => {
                let m = count(mean_s, opts.counts.map(|c| c.0), &soft_s, warnings);
                let n = count(mean_t, opts.counts.map(|c| c.1), &soft_t, warnings);
                (node_params(m, &soft_s), node_params(n, &soft_t))
            }
        };
        let (m, n) = (ps.len() - 1, pt.len() - 1);
        check_nodes(face, (m + 1).saturating_mul(n + 1), opts)?;
        let sp = SideParams {
            p: ps.clone(),
            q: ps.clone(),
            r: pt.clone(),
            s: pt.clone(),
        };
        let mut grid = tfi(&coons, &sp, surf, Some(face));

        // weld → grid node
        let mut assigned: Vec<(usize, usize, f64)> = Vec::new(); // (placed index, grid node, moved)
        match opts.method {
            Method::Plain => {}
            Method::Constrained => {
                let index_of = |soft: &[SoftPoint],
                                idx: &[usize],
                                params: &[f64],
                                k: usize,
                                x: f64,
                                side_tol: f64,
                                last: usize| {
                    if plan.is_some() {
                        // planned: the weld's soft point is the nearest node parameter, an
                        // interior one unless the weld sits on a side (its merged soft point
                        // may lie nearer the side than to any interior line)
                        let on_side = !interior(x, side_tol) || params.len() < 3;
                        let range = if on_side {
                            0..params.len()
                        } else {
                            1..params.len() - 1
                        };
                        return range
                            .min_by(|&a, &b| {
                                (params[a] - x).abs().total_cmp(&(params[b] - x).abs())
                            })
                            .unwrap_or(0);
                    }
                    soft.iter()
                        .position(|g| g.welds.contains(&k))
                        .map(|gi| idx[gi + 1])
                        .unwrap_or(if x < 0.5 { 0 } else { last })
                };
                let mut taken: std::collections::HashMap<usize, usize> = Default::default();
                for (k, pl) in placed.iter().enumerate() {
                    let i = index_of(&soft_s, &idx_s, &ps, k, pl.st.x, side_tol_s, m);
                    let j = index_of(&soft_t, &idx_t, &pt, k, pl.st.y, side_tol_t, n);
                    let node = grid.idx(i, j);
                    let on_boundary = i == 0 || j == 0 || i == m || j == n;
                    let moved = grid.xyz[node].distance(pl.point);
                    if let Some(&other) = taken.get(&node) {
                        // two welds on one node: fine when they are at one spot, else unmet
                        let d = placed[other].point.distance(pl.point);
                        if d > 1e-6 * face_size {
                            warnings.push(format!(
                            "weld {} shares a node with weld {} ({:.4} apart): its soft points merged in both directions",
                            welds[pl.weld].id, welds[placed[other].weld].id, d
                        ));
                        }
                        assigned.push((k, node, moved));
                        continue;
                    }
                    taken.insert(node, k);
                    if !on_boundary {
                        grid.xyz[node] = pl.point;
                        grid.uv[node] = pl.uv;
                        grid.nrm[node] = surf.normal(pl.uv);
                    }
                    assigned.push((k, node, moved));
                }
            }
            Method::Snap => {
                let targets: Vec<DVec3> = placed.iter().map(|p| p.point).collect();
                let interior: Vec<usize> = (1..n)
                    .flat_map(|j| (1..m).map(move |i| (i, j)))
                    .map(|(i, j)| grid.idx(i, j))
                    .collect();
                for Taken {
                    target,
                    node,
                    distance,
                } in snap_nearest(&grid.xyz, &interior, &targets)
                {
                    grid.xyz[node] = placed[target].point;
                    grid.uv[node] = placed[target].uv;
                    grid.nrm[node] = surf.normal(placed[target].uv);
                    assigned.push((target, node, distance));
                }
            }
        }
        // nearly inverted quads around a weld node that moved: split those welds off
        let mut split = false;
        if opts.method == Method::Constrained {
            for &(k, node, moved) in &assigned {
                let (i, j) = (node % (m + 1), node / (m + 1));
                if moved <= 1e-9 * face_size
                    || solo.contains(&k)
                    || i == 0
                    || j == 0
                    || i == m
                    || j == n
                {
                    continue;
                }
                let up = surf.normal(grid.uv[node]) * outward;
                let bad = [(i - 1, j - 1), (i, j - 1), (i, j), (i - 1, j)]
                    .iter()
                    .any(|&(a, b)| {
                        let q = [
                            grid.idx(a, b),
                            grid.idx(a + 1, b),
                            grid.idx(a + 1, b + 1),
                            grid.idx(a, b + 1),
                        ]
                        .map(|x| grid.xyz[x]);
                        quad_quality(&q, Some(up)).scaled_jacobian < 0.1
                    });
                if bad {
                    solo.insert(k);
                    split = true;
                }
            }
        }
        if !split || plan.is_some() {
            warnings_base = warnings_pass;
            break (grid, assigned, soft_s, soft_t);
        }
    };
    let mut warnings = warnings_base;
    let solo_ids: Vec<String> = solo
        .iter()
        .map(|&k| welds[placed[k].weld].id.clone())
        .collect();
    if !solo_ids.is_empty() && plan.is_none() {
        warnings.push(format!(
            "welds {} kept their own grid lines: merging them would have inverted elements",
            solo_ids.join(", ")
        ));
    }
    let mut merged_flags = vec![false; placed.len()];
    let mut merged_groups = Vec::new();
    for soft in [&soft_s, &soft_t] {
        for g in soft.iter().filter(|g| g.welds.len() > 1) {
            for &k in &g.welds {
                merged_flags[k] = true;
            }
            let mut members: Vec<usize> = g.welds.iter().map(|&k| placed[k].weld).collect();
            members.sort_unstable();
            merged_groups.push(members.into_iter().map(|w| welds[w].id.clone()).collect());
        }
    }
    let counts = vec![grid.m, grid.n];
    let (mut mesh, maps) = from_grids(face.index, &face_name(face), vec![grid], outward, dedup_tol);
    let report = finish(
        face,
        welds,
        &placed,
        &assigned,
        &maps[0],
        &mut mesh,
        merged_flags,
        merged_groups,
        skipped,
        warnings,
        counts,
        4,
    );
    let mut report = report;
    if plan.is_some() {
        // the shell plan merged them: it must be made again with these welds solo
        report.needs_solo = solo_ids;
    }
    Ok((mesh, report))
}

pub(crate) fn face_name(face: &Face) -> String {
    match face.step_id {
        Some(id) => format!("face{}_step{}", face.index, id),
        None => format!("face{}", face.index),
    }
}

#[allow(clippy::too_many_arguments)]
fn finish(
    face: &Face,
    welds: &[Weld],
    placed: &[Placed],
    assigned: &[(usize, usize, f64)],
    map: &[usize],
    mesh: &mut QuadMesh,
    merged_flags: Vec<bool>,
    merged_groups: Vec<Vec<String>>,
    skipped: Vec<SkippedWeld>,
    warnings: Vec<String>,
    counts: Vec<usize>,
    sides: usize,
) -> FaceReport {
    let mut per_node: std::collections::HashMap<usize, usize> = Default::default();
    for &(_, node, _) in assigned {
        *per_node.entry(map[node]).or_default() += 1;
    }
    let mut reports = Vec::new();
    for &(k, node, moved) in assigned {
        let pl = &placed[k];
        let gnode = map[node];
        let id = welds[pl.weld].id.clone();
        mesh.welds.push(WeldNode {
            id: id.clone(),
            node: gnode,
            position: pl.point,
        });
        reports.push(WeldReport {
            id,
            node: gnode,
            offset: pl.offset,
            st: [pl.st.x, pl.st.y],
            iterations: pl.iterations,
            merged: merged_flags.get(k).copied().unwrap_or(false),
            snap_distance: moved,
            node_distance: mesh.nodes[gnode].distance(pl.point),
            shared: per_node.get(&gnode).copied().unwrap_or(0) > 1,
        });
    }
    FaceReport {
        face: face.index,
        step_id: face.step_id,
        status: "ok".into(),
        sides,
        nodes: mesh.nodes.len(),
        quads: mesh.quads.len(),
        triangles: 0,
        counts,
        welds: reports,
        skipped_welds: skipped,
        merged_groups,
        warnings,
        quality: QualitySummary::default(),
        triangle_quality: None,
        timings_ms: Default::default(),
        needs_solo: vec![],
    }
}

/// Even element counts for the three sides of a tri-primitive, satisfying the split's
/// triangle inequality (each side's count below the sum of the other two).
pub fn tri_counts(lens: [f64; 3], size: f64) -> [usize; 3] {
    let mut c = lens.map(|l| {
        let k = (l / size).round();
        let k = if k.is_finite() && k >= 2.0 {
            k as usize
        } else {
            2
        };
        k + (k % 2)
    });
    for _ in 0..1000 {
        let mut ok = true;
        for k in 0..3 {
            let (a, b) = ((k + 1) % 3, (k + 2) % 3);
            if c[k] + 2 > c[a] + c[b] {
                ok = false;
                if c[a] <= c[b] {
                    c[a] += 2;
                } else {
                    c[b] += 2;
                }
            }
        }
        if ok {
            break;
        }
    }
    c
}

#[allow(clippy::too_many_arguments)]
fn mesh_three(
    face: &Face,
    surf: &dyn FaceSurface,
    sides: [Chain; 3],
    welds: &[Weld],
    opts: &MeshOptions,
    size: f64,
    outward: f64,
    dedup_tol: f64,
) -> Result<(QuadMesh, FaceReport)> {
    let mut warnings = Vec::new();
    let lens = [sides[0].length(), sides[1].length(), sides[2].length()];
    let mut nc = tri_counts(lens, size);
    if let Some((a, b)) = opts.counts {
        // --counts M,N on a 3-sided face: M for the first side, N for the other two
        nc = tri_counts([a as f64, b as f64, b as f64], 1.0);
    }
    // spoke counts: c_k = (n_{k-1} + n_{k+1} − n_k) / 2; side k splits at c_{k-1}/n_k
    let spoke: [usize; 3] =
        std::array::from_fn(|k| (nc[(k + 2) % 3] + nc[(k + 1) % 3] - nc[k]) / 2);
    let frac: [f64; 3] = std::array::from_fn(|k| spoke[(k + 2) % 3] as f64 / nc[k] as f64);
    let total: usize = (0..3)
        .map(|k| (spoke[(k + 2) % 3] + 1) * (spoke[k] + 1))
        .sum();
    check_nodes(face, total, opts)?;
    let split: [(DVec2, DVec3); 3] =
        std::array::from_fn(|k| sides[k].exact_at(frac[k], surf, Some(face)));
    let center = (split[0].0 + split[1].0 + split[2].0) / 3.0;
    let spokes: [Chain; 3] = std::array::from_fn(|k| Chain::uv_line(surf, split[k].0, center, 64));
    let mut grids: Vec<Grid> = Vec::with_capacity(3);
    for k in 0..3 {
        let km1 = (k + 2) % 3;
        let p = sides[k].sub(0.0, frac[k], surf, Some(face));
        let r = sides[km1].sub(frac[km1], 1.0, surf, Some(face)).reversed();
        let q = spokes[km1].clone();
        let s = spokes[k].clone();
        let (mk, nk) = (spoke[km1], spoke[k]);
        let even = |c: usize| (0..=c).map(|i| i as f64 / c as f64).collect::<Vec<_>>();
        let sp = SideParams {
            p: even(mk),
            q: even(mk),
            r: even(nk),
            s: even(nk),
        };
        let coons = Coons::new(p, q, r, s);
        grids.push(tfi(&coons, &sp, surf, Some(face)));
    }
    let (mut mesh, _) = from_grids(
        face.index,
        &face_name(face),
        grids,
        outward,
        dedup_tol.max(1e-9),
    );
    // welds on a 3-sided face: the soft-point method needs one Coons patch, so they are snapped
    let mut assigned_global = Vec::new();
    let mut placed_all = Vec::new();
    let mut skipped = Vec::new();
    if opts.method != Method::Plain && !welds.is_empty() {
        if opts.method == Method::Constrained {
            warnings.push(
                "3-sided face: welds snapped to their nearest interior nodes (tri-primitive split)"
                    .into(),
            );
        }
        let weld_tol = opts.weld_tol.unwrap_or(0.5 * size);
        // project each weld onto the whole face via the patch whose seed is nearest
        let mut per_patch: Vec<Vec<Placed>> = vec![Vec::new(); 3];
        for (w, weld) in welds.iter().enumerate() {
            let mut best: Option<(usize, DVec2, f64)> = None;
            for (i, x) in mesh.nodes.iter().enumerate() {
                let d = x.distance_squared(weld.point);
                if best.is_none_or(|b| d < b.2) {
                    best = Some((0, mesh.uv[i], d));
                }
            }
            let Some((g, uv0, _)) = best else { continue };
            let pr = project(surf, weld.point, uv0);
            if pr.distance > weld_tol {
                let what = format!(
                    "{:.4} from the surface, more than --weld-tol {:.4}",
                    pr.distance, weld_tol
                );
                if opts.skip_bad_welds {
                    skipped.push(SkippedWeld {
                        id: weld.id.clone(),
                        reason: what,
                    });
                    continue;
                }
                return Err(Error::Weld {
                    face: face.label(),
                    weld: weld.id.clone(),
                    what,
                });
            }
            per_patch[g].push(Placed {
                weld: w,
                uv: pr.uv,
                point: pr.point,
                offset: pr.distance,
                st: DVec2::ZERO,
                iterations: 0,
            });
        }
        // nearest free interior node over the merged mesh
        let interior: Vec<usize> = boundary_free_nodes(&mesh);
        let all: Vec<Placed> = per_patch.into_iter().flatten().collect();
        let targets: Vec<DVec3> = all.iter().map(|p| p.point).collect();
        for t in snap_nearest(&mesh.nodes, &interior, &targets) {
            mesh.nodes[t.node] = all[t.target].point;
            mesh.uv[t.node] = all[t.target].uv;
            mesh.normals[t.node] = surf.normal(all[t.target].uv) * outward;
            assigned_global.push((t.target, t.node, t.distance));
        }
        placed_all = all;
    }
    let identity: Vec<usize> = (0..mesh.nodes.len()).collect();
    let counts = nc.to_vec();
    let nplaced = placed_all.len();
    let report = finish(
        face,
        welds,
        &placed_all,
        &assigned_global,
        &identity,
        &mut mesh,
        vec![false; nplaced],
        vec![],
        skipped,
        warnings,
        counts,
        3,
    );
    Ok((mesh, report))
}

/// Nodes not on the boundary of the mesh (edges used by one quad only).
pub fn boundary_free_nodes(mesh: &QuadMesh) -> Vec<usize> {
    let mut edge_use: std::collections::HashMap<(usize, usize), u32> = Default::default();
    for q in &mesh.quads {
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            *edge_use.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut on_boundary = vec![false; mesh.nodes.len()];
    for (&(a, b), &c) in &edge_use {
        if c == 1 {
            on_boundary[a] = true;
            on_boundary[b] = true;
        }
    }
    (0..mesh.nodes.len()).filter(|&i| !on_boundary[i]).collect()
}

/// Is `uv` inside the closed polygon `poly` (even-odd rule)?
fn inside_polygon(poly: &[DVec2], uv: DVec2) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > uv.y) != (b.y > uv.y) {
            let x = a.x + (uv.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if uv.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// A face's outer loop in (u,v) and in 3D, sampled once for locating many welds.
struct Outline {
    uv: Vec<DVec2>,
    xyz: Vec<DVec3>,
}

impl Outline {
    fn of(face: &Face) -> Option<Outline> {
        let lp = crate::param::sample_loops(face)
            .into_iter()
            .max_by(|a, b| a.area.abs().total_cmp(&b.area.abs()))?;
        Some(Outline {
            uv: lp.pts.iter().map(|b| b.uv).collect(),
            xyz: lp.pts.iter().map(|b| b.p).collect(),
        })
    }

    /// Distance from `p` to the face: its projection onto the surface if that falls inside the
    /// outer loop in (u,v), else None.
    fn offset(&self, face: &Face, p: DVec3) -> Option<f64> {
        let poly = &self.uv;
        let surf = face.surface.as_ref();
        // seed from the boundary samples and the inside of the loop's (u,v) box
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for q in poly {
            lo = lo.min(*q);
            hi = hi.max(*q);
        }
        let n = 12;
        let seed = (0..=n)
            .flat_map(|i| (0..=n).map(move |j| (i, j)))
            .map(|(i, j)| lo + (hi - lo) * DVec2::new(i as f64 / n as f64, j as f64 / n as f64))
            .filter(|uv| inside_polygon(poly, *uv))
            .chain(poly.iter().copied())
            .min_by(|a, b| {
                surf.eval(*a)
                    .distance_squared(p)
                    .total_cmp(&surf.eval(*b).distance_squared(p))
            })?;
        let pr = project(surf, p, seed);
        let uv = crate::param::unwrap_near(surf, pr.uv, seed);
        inside_polygon(poly, uv).then_some(pr.distance)
    }
}

/// Give each weld to the face it projects onto (inside) with the smallest offset; a weld on
/// none goes to the face whose boundary it is nearest to, which then reports it. Each face's
/// outline is sampled once, however many welds there are.
pub fn assign_welds(faces: &[&Face], welds: &[Weld]) -> Vec<Vec<Weld>> {
    let mut out = vec![Vec::new(); faces.len()];
    if faces.len() == 1 {
        out[0] = welds.to_vec();
        return out;
    }
    if welds.is_empty() {
        return out;
    }
    let outlines: Vec<Option<Outline>> = {
        use rayon::prelude::*;
        faces.par_iter().map(|f| Outline::of(f)).collect()
    };
    for w in welds {
        let inside = faces
            .iter()
            .zip(&outlines)
            .enumerate()
            .filter_map(|(k, (f, o))| o.as_ref()?.offset(f, w.point).map(|d| (k, d)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let nearest = || {
            outlines
                .iter()
                .enumerate()
                .filter_map(|(k, o)| {
                    let d = o
                        .as_ref()?
                        .xyz
                        .iter()
                        .map(|q| q.distance(w.point))
                        .fold(f64::INFINITY, f64::min);
                    Some((k, d))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
        };
        if let Some((k, _)) = inside.or_else(nearest) {
            out[k].push(w.clone());
        }
    }
    out
}

/// Plan conforming counts for a shell (gmsh and SMESH call the chains "propagation"): the pairs
/// of opposite sides of 4-sided faces form chains through the sides faces share; each chain
/// gets one element count and one set of node fractions, with every weld's soft point on it,
/// so each face stays structured and neighbours share their edge nodes. Faces that are not
/// 4-sided, or whose sizes cannot be set, get None and are meshed on their own.
pub fn plan_shell(
    faces: &[&Face],
    welds: &[Vec<Weld>],
    opts: &MeshOptions,
) -> Vec<Option<FacePlan>> {
    plan_shell_solo(faces, welds, opts, &Default::default())
}

/// [`plan_shell`], with the welds named in `solo` kept on soft points of their own (not merged
/// with neighbours'): a meshed face asks for this when a merged soft point would invert an
/// element next to the weld ([`FaceReport::needs_solo`]).
pub fn plan_shell_solo(
    faces: &[&Face],
    welds: &[Vec<Weld>],
    opts: &MeshOptions,
    solo: &std::collections::BTreeSet<String>,
) -> Vec<Option<FacePlan>> {
    struct Info {
        analysis: std::sync::Arc<crate::sides::Analysis>,
        coons: Coons,
        size: f64,
        lens: [f64; 2],
        longer: [f64; 2],
        st: Vec<DVec2>,
        /// Whether each of `st` is a solo weld.
        alone: Vec<bool>,
    }
    use rayon::prelude::*;
    let infos: Vec<Option<Info>> = faces
        .par_iter()
        .zip(welds.par_iter())
        .map(|(face, fw)| {
            let an = analyse(face, opts.corners.as_deref());
            let analysis = std::sync::Arc::new(an.clone());
            let Ok(Sides::Four { p, q, r, s, .. }) = an.sides else {
                return None;
            };
            let lens = [
                0.5 * (p.length() + q.length()),
                0.5 * (r.length() + s.length()),
            ];
            let longer = [p.length().max(q.length()), r.length().max(s.length())];
            let size = element_size(opts, &lens).ok()?;
            let coons = Coons::new(p, q, r, s);
            let placed: Vec<Placed> = if opts.method == Method::Constrained {
                let (mut sk, mut wn) = (Vec::new(), Vec::new());
                let weld_tol = opts.weld_tol.unwrap_or(0.5 * size);
                place_welds(
                    face,
                    face.surface.as_ref(),
                    &coons,
                    fw,
                    weld_tol,
                    true,
                    &mut sk,
                    &mut wn,
                )
                .unwrap_or_default()
            } else {
                vec![]
            };
            let st = placed.iter().map(|p| p.st).collect();
            let alone = placed
                .iter()
                .map(|p| solo.contains(&fw[p.weld].id))
                .collect();
            Some(Info {
                analysis,
                coons,
                size,
                lens,
                longer,
                st,
                alone,
            })
        })
        .collect();
    // sides: (face, pair, start, end, middle); P and Q run along s (pair 0), R and S along t
    let mut sides: Vec<(usize, usize, DVec3, DVec3, DVec3)> = Vec::new();
    let mut scale: f64 = 0.0;
    for (f, info) in infos.iter().enumerate() {
        let Some(info) = info else { continue };
        for (pair, ch) in [
            (0, &info.coons.p),
            (0, &info.coons.q),
            (1, &info.coons.r),
            (1, &info.coons.s),
        ] {
            let (a, b) = (ch.pts[0].p, ch.pts[ch.pts.len() - 1].p);
            scale = scale.max(ch.length());
            sides.push((f, pair, a, b, ch.point_at(0.5).p));
        }
    }
    let tol = 1e-6 * scale.max(1e-300);
    // union-find with parity: chain coordinate = fraction, or 1 − fraction when parity is 1
    let nn = 2 * faces.len();
    let mut parent: Vec<usize> = (0..nn).collect();
    let mut parity = vec![0u8; nn];
    fn find(parent: &mut [usize], parity: &mut [u8], x: usize) -> (usize, u8) {
        let mut path = vec![];
        let mut r = x;
        while parent[r] != r {
            path.push(r);
            r = parent[r];
        }
        // compress, accumulating parity from the node up to the root
        for &node in path.iter().rev() {
            let up = parent[node];
            if up != r {
                parity[node] ^= parity[up];
            }
            parent[node] = r;
        }
        (r, if x == r { 0 } else { parity[x] })
    }
    let mut order: Vec<usize> = (0..sides.len()).collect();
    order.sort_by(|&a, &b| sides[a].4.x.total_cmp(&sides[b].4.x));
    let mut conflicts = vec![false; nn];
    for ia in 0..order.len() {
        let a = sides[order[ia]];
        let mut ib = ia;
        while ib > 0 {
            ib -= 1;
            let b = sides[order[ib]];
            if a.4.x - b.4.x > tol {
                break;
            }
            if a.0 == b.0 || a.4.distance(b.4) > tol {
                continue;
            }
            let same = a.2.distance(b.2) <= tol && a.3.distance(b.3) <= tol;
            let flipped = a.2.distance(b.3) <= tol && a.3.distance(b.2) <= tol;
            if !same && !flipped {
                continue;
            }
            let (na, nb) = (2 * a.0 + a.1, 2 * b.0 + b.1);
            let rel = u8::from(flipped);
            let (ra, pa) = find(&mut parent, &mut parity, na);
            let (rb, pb) = find(&mut parent, &mut parity, nb);
            if ra == rb {
                if pa ^ pb != rel {
                    conflicts[ra] = true;
                }
                continue;
            }
            parent[rb] = ra;
            parity[rb] = pa ^ pb ^ rel;
        }
    }
    // sides shared only in part: an end of one side inside another face's side
    let side_chains: Vec<Vec<&crate::param::Chain>> = infos
        .iter()
        .map(|i| {
            i.as_ref()
                .map(|i| vec![&i.coons.p, &i.coons.q, &i.coons.r, &i.coons.s])
                .unwrap_or_default()
        })
        .collect();
    let partial = partial_sides(&side_chains, tol);
    // per chain: soft points in chain coordinates, the count, the node fractions
    struct Chain {
        points: Vec<(f64, usize)>,
        alone: Vec<(f64, usize)>,
        count: usize,
        longer: f64,
        merge_tol: f64,
    }
    let empty_chain = || Chain {
        points: vec![],
        alone: vec![],
        count: 1,
        longer: 0.0,
        merge_tol: 0.0,
    };
    let mut chains: std::collections::HashMap<usize, Chain> = Default::default();
    let mut weld_no = 0;
    for (f, info) in infos.iter().enumerate() {
        let Some(info) = info else { continue };
        for pair in 0..2 {
            let (root, par) = find(&mut parent, &mut parity, 2 * f + pair);
            let given = opts.counts.map(|c| if pair == 0 { c.0 } else { c.1 });
            let ch = chains.entry(root).or_insert_with(empty_chain);
            let own = given.unwrap_or_else(|| pair_count(info.lens[pair], info.size, 0));
            ch.count = ch.count.max(own);
            ch.longer = ch.longer.max(info.longer[pair]);
            ch.merge_tol = ch.merge_tol.max(opts.merge_tol.unwrap_or(0.5 * info.size));
            let side_tol = 0.05 * info.size / info.longer[pair].max(f64::MIN_POSITIVE);
            for (st, &alone) in info.st.iter().zip(&info.alone) {
                let x = if pair == 0 { st.x } else { st.y };
                if x > side_tol && x < 1.0 - side_tol {
                    let at = (if par == 1 { 1.0 - x } else { x }, weld_no);
                    if alone {
                        ch.alone.push(at);
                    } else {
                        ch.points.push(at);
                    }
                }
                weld_no += 1;
            }
        }
    }
    // Sides along which other faces' shorter sides lie end to end (a side made of several
    // neighbours', with stretches no one else has): the long side's chain takes the pieces'
    // ends as fixed soft points and the pieces' soft points as its own, then dictates each
    // piece's chain its nodes within the piece. Both sides of every pair keep one node list, so
    // weld lines run straight through and shared stretches share their nodes.
    let composites = composite_sides(&side_chains, &partial, tol);
    // (long chain root, its parity at the side, piece chain root, piece parity, x0, x1)
    let mut links: Vec<(usize, u8, usize, u8, f64, f64)> = vec![];
    let mut tiled: std::collections::HashSet<(usize, usize)> = Default::default();
    let mut dictated: std::collections::HashMap<usize, usize> = Default::default();
    'composite: for c in &composites {
        let (rx, px) = find(&mut parent, &mut parity, 2 * c.side.0 + c.side.1 / 2);
        let mut mine = vec![];
        for pc in &c.pieces {
            let (rp, pp) = find(&mut parent, &mut parity, 2 * pc.face + pc.side / 2);
            // a piece that is the long side's own chain, is dictated by another long side, or
            // dictates pieces of its own cannot be planned this way: left to the warning
            if rp == rx
                || dictated.get(&rp).is_some_and(|&o| o != rx)
                || links.iter().any(|l| l.0 == rp)
                || dictated.contains_key(&rx)
            {
                continue 'composite;
            }
            mine.push((rx, px, rp, pp, pc.x0, pc.x1));
        }
        for l in &mine {
            dictated.insert(l.2, rx);
        }
        links.extend(mine);
        for pc in &c.pieces {
            tiled.insert((c.side.0.min(pc.face), c.side.0.max(pc.face)));
        }
    }
    for &(rx, px, rp, pp, x0, x1) in &links {
        let to_x = |y: f64| {
            let x = x0 + (x1 - x0) * y;
            if px == 1 {
                1.0 - x
            } else {
                x
            }
        };
        let piece = chains.remove(&rp).unwrap_or_else(empty_chain);
        let long = chains.entry(rx).or_insert_with(empty_chain);
        // the piece's ends: fixed soft points, never moved by merging
        for y in [0.0, 1.0] {
            let x = to_x(y);
            if x > 1e-9 && x < 1.0 - 1e-9 {
                long.alone.push((x, usize::MAX));
            }
        }
        let from_piece = |c: f64| to_x(if pp == 1 { 1.0 - c } else { c });
        long.points
            .extend(piece.points.iter().map(|&(c, w)| (from_piece(c), w)));
        long.alone
            .extend(piece.alone.iter().map(|&(c, w)| (from_piece(c), w)));
        long.longer = long.longer.max(piece.longer);
        long.merge_tol = long.merge_tol.max(piece.merge_tol);
        chains.insert(rp, empty_chain());
    }
    // a weld's soft point within a twentieth of an element of a piece's end is on it (as a
    // weld that near a side is on the side); farther ones keep lines of their own
    for ch in chains.values_mut() {
        let ends: Vec<f64> = ch
            .alone
            .iter()
            .filter(|a| a.1 == usize::MAX)
            .map(|a| a.0)
            .collect();
        if ends.is_empty() {
            continue;
        }
        let reach = 0.1 * ch.merge_tol / ch.longer.max(f64::MIN_POSITIVE);
        let mut moved = vec![];
        ch.points.retain(
            |&(at, w)| match ends.iter().find(|&&e| (e - at).abs() < reach) {
                Some(&e) => {
                    moved.push((e, w));
                    false
                }
                None => true,
            },
        );
        ch.alone.extend(moved);
    }
    let mut params: std::collections::HashMap<usize, Vec<f64>> = Default::default();
    for (root, ch) in &chains {
        if conflicts[*root] || dictated.contains_key(root) {
            continue;
        }
        let soft = merge_with_solo(&ch.points, &ch.alone, ch.longer, ch.merge_tol);
        let m = ch.count.max(soft.len() + 1);
        params.insert(*root, node_params(m, &soft).0);
    }
    // each piece: the long side's nodes within it, in the piece chain's coordinate
    for &(rx, px, rp, pp, x0, x1) in &links {
        let Some(long) = params.get(&rx) else {
            continue;
        };
        let (lo, hi) = (x0.min(x1), x0.max(x1));
        let mut ys: Vec<f64> = long
            .iter()
            .map(|&u| if px == 1 { 1.0 - u } else { u })
            .filter(|&x| x >= lo - 1e-9 && x <= hi + 1e-9)
            .map(|x| {
                let y = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
                if pp == 1 {
                    1.0 - y
                } else {
                    y
                }
            })
            .collect();
        ys.sort_by(f64::total_cmp);
        ys.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        if let Some(f) = ys.first_mut() {
            *f = 0.0;
        }
        if let Some(l) = ys.last_mut() {
            *l = 1.0;
        }
        if ys.len() >= 2 {
            params.insert(rp, ys);
        }
    }
    // node fractions along side k of face f, in the side's own direction
    let side_params = |parent: &mut Vec<usize>, parity: &mut Vec<u8>, f: usize, k: usize| {
        let (root, par) = find(parent, parity, 2 * f + k / 2);
        params.get(&root).map(|p| {
            if par == 1 {
                p.iter().rev().map(|x| 1.0 - x).collect::<Vec<f64>>()
            } else {
                p.clone()
            }
        })
    };
    (0..faces.len())
        .map(|f| {
            infos[f].as_ref()?;
            let mut st = [vec![], vec![]];
            for (pair, slot) in st.iter_mut().enumerate() {
                *slot = side_params(&mut parent, &mut parity, f, 2 * pair)?;
            }
            let [s, t] = st;
            let analysis = infos[f].as_ref()?.analysis.clone();
            let warnings = partial[f]
                .iter()
                .filter(|&&g| !tiled.contains(&(f.min(g), f.max(g))))
                .map(|&g| {
                    format!(
                        "shares only part of a side with {} (a side of one ends inside a side of the other): their counts cannot be planned together and the meshes do not conform there",
                        faces[g].label()
                    )
                })
                .collect();
            Some(FacePlan {
                s,
                t,
                analysis,
                warnings,
            })
        })
        .collect()
}

/// For each face, the other faces one of whose side ends lies inside one of its sides (not at
/// an end): sides shared in part, which the chains cannot join. Sides are found through a grid
/// of cells over their bounding boxes, so this stays near linear in the number of faces.
fn partial_sides(chains: &[Vec<&Chain>], tol: f64) -> Vec<Vec<usize>> {
    let n = chains.len();
    let sides: Vec<(usize, &Chain)> = chains
        .iter()
        .enumerate()
        .flat_map(|(f, cs)| cs.iter().map(move |c| (f, *c)))
        .collect();
    let mut out = vec![vec![]; n];
    if sides.is_empty() {
        return out;
    }
    let bbox = |c: &Chain| {
        c.pts.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), b| (lo.min(b.p), hi.max(b.p)),
        )
    };
    let boxes: Vec<(DVec3, DVec3)> = sides.iter().map(|(_, c)| bbox(c)).collect();
    let mut lens: Vec<f64> = sides.iter().map(|(_, c)| c.length()).collect();
    lens.sort_by(f64::total_cmp);
    let h = lens[lens.len() / 2].max(tol * 1e3).max(f64::MIN_POSITIVE);
    let cell = |p: DVec3| ((p / h).floor()).as_ivec3();
    let mut grid: std::collections::HashMap<glam::IVec3, Vec<usize>> = Default::default();
    let mut big = vec![];
    for (k, &(lo, hi)) in boxes.iter().enumerate() {
        let (a, b) = (cell(lo - DVec3::splat(tol)), cell(hi + DVec3::splat(tol)));
        let d = b - a + glam::IVec3::ONE;
        if (d.x as i64) * (d.y as i64) * (d.z as i64) > 64 {
            big.push(k);
            continue;
        }
        for x in a.x..=b.x {
            for y in a.y..=b.y {
                for z in a.z..=b.z {
                    grid.entry(glam::IVec3::new(x, y, z)).or_default().push(k);
                }
            }
        }
    }
    let empty = vec![];
    for (f, c) in &sides {
        for end in [c.pts[0].p, c.pts[c.pts.len() - 1].p] {
            let near = grid.get(&cell(end)).unwrap_or(&empty);
            for &k in near.iter().chain(&big) {
                let (g, other) = sides[k];
                if g == *f || out[g].contains(f) {
                    continue;
                }
                let (lo, hi) = boxes[k];
                if end.cmplt(lo - DVec3::splat(tol)).any()
                    || end.cmpgt(hi + DVec3::splat(tol)).any()
                {
                    continue;
                }
                let (a, b) = (other.pts[0].p, other.pts[other.pts.len() - 1].p);
                if end.distance(a) <= tol || end.distance(b) <= tol {
                    continue;
                }
                let x = other.nearest_fraction(end);
                if other.point_at(x).p.distance(end) <= tol.max(1e-4 * other.length()) {
                    out[g].push(*f);
                    out[*f].push(g);
                }
            }
        }
    }
    for o in &mut out {
        o.sort_unstable();
        o.dedup();
    }
    out
}

/// One neighbour's side lying along a part of a longer side.
struct Piece {
    face: usize,
    /// Side index 0..4 (P, Q, R, S) within its face.
    side: usize,
    /// Where the piece starts and ends along the longer side (arc fractions); x1 < x0 when it
    /// runs the other way.
    x0: f64,
    x1: f64,
}

/// A side along which lie one or more shorter sides of other faces, end to end, perhaps with
/// stretches between them that are nobody else's.
struct Composite {
    /// (face, side index 0..4)
    side: (usize, usize),
    pieces: Vec<Piece>,
}

/// The sides along which neighbours' shorter sides lie (found among the face pairs `partial`
/// names), with the gaps between them; overlapping pieces are not a composite.
fn composite_sides(
    chains: &[Vec<&crate::param::Chain>],
    partial: &[Vec<usize>],
    tol: f64,
) -> Vec<Composite> {
    let mut out = vec![];
    for (f, sides) in chains.iter().enumerate() {
        for (k, x) in sides.iter().enumerate() {
            let len = x.length().max(f64::MIN_POSITIVE);
            let on = |p: DVec3| {
                let fr = x.nearest_fraction(p);
                (x.point_at(fr).p.distance(p) <= tol.max(1e-4 * len)).then_some(fr)
            };
            let mut pieces = vec![];
            for &g in &partial[f] {
                for (kk, y) in chains[g].iter().enumerate() {
                    if y.length() >= len * (1.0 - 1e-9) {
                        continue;
                    }
                    let (a, b, mid) = (y.pts[0].p, y.pts[y.pts.len() - 1].p, y.point_at(0.5).p);
                    if let (Some(x0), Some(x1), Some(_)) = (on(a), on(b), on(mid)) {
                        pieces.push(Piece {
                            face: g,
                            side: kk,
                            x0,
                            x1,
                        });
                    }
                }
            }
            if pieces.is_empty() {
                continue;
            }
            pieces.sort_by(|a, b| a.x0.min(a.x1).total_cmp(&b.x0.min(b.x1)));
            let gap = 10.0 * tol / len + 1e-9;
            let mut at = 0.0;
            let mut gaps = vec![];
            let mut overlaps = false;
            for p in &pieces {
                let (lo, hi) = (p.x0.min(p.x1), p.x0.max(p.x1));
                if lo < at - gap {
                    overlaps = true;
                } else if lo > at + gap {
                    gaps.push((at, lo));
                }
                at = at.max(hi);
            }
            if at < 1.0 - gap {
                gaps.push((at, 1.0));
            }
            if !overlaps && pieces.len() + gaps.len() >= 2 {
                out.push(Composite {
                    side: (f, k),
                    pieces,
                });
            }
        }
    }
    out
}
