//! Is a solid's shell a sheet? Two skins facing each other at a thickness t, joined by faces
//! narrower than about 2 t (docs/method.md, "Sheet solids").
//!
//! Each face is sampled inside its trim; a sample's *opposite* is the nearest point of another
//! face, inside that face's trim, straight along the inward normal and facing back. A face
//! most of whose samples have an opposite is a skin; the others must be strips. The skins fall
//! into two sides by a union-find with parity: opposite faces on different sides, skins that
//! share an edge on one. Every face's boundary must lie on another's (a closed shell), or two
//! surface sheets facing each other would read as one solid.

use crate::geometry::geom::{project, FaceSurface, Lattice};
use crate::geometry::model::Face;
use crate::geometry::param::{inside_polygon, sample_loops, unwrap_near};
use crate::util::unionfind::UnionFind;
use glam::{DVec2, DVec3};
use rustc_hash::FxHashMap;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// Interior samples per direction of a face's (u,v) box.
const LATTICE: usize = 24;
/// At most this many interior samples of a face look for their opposite.
const PROBES: usize = 24;
/// A skin: at least this share of its samples has an opposite.
const SKIN_SHARE: f64 = 0.6;
/// An opposite lies within this angle (its cosine) of the inward normal, and faces back.
const ALIGN: f64 = 0.985;
/// A strip is at most this many thicknesses wide (twice its area over its perimeter).
const STRIP_WIDTH: f64 = 2.5;
/// Opposites farther than this many times the sheet's median thickness are across it.
const THROUGH: f64 = 1.6;
/// The thickness is at most this share of the skin's extent (the square root of its area).
const THIN: f64 = 0.1;

/// A sheet solid: the two sides' faces (indices into the faces given), the strips, each
/// skin's opposite faces and the thickness measured at the samples.
#[derive(Clone, Debug)]
pub struct Sheet {
    /// The larger side (by area), then the smaller.
    pub sides: [Vec<usize>; 2],
    pub strips: Vec<usize>,
    /// Per face: the faces its samples found opposite (empty for strips).
    pub opposite: Vec<Vec<usize>>,
    /// Smallest, mean and largest thickness over the samples.
    pub thickness: [f64; 3],
}

/// One face as the recognition sees it.
pub(super) struct Look<'a> {
    pub face: &'a Face,
    outer: Vec<DVec2>,
    holes: Vec<Vec<DVec2>>,
    /// The outer loop's (u,v) box: least and greatest corner.
    uv: (DVec2, DVec2),
    /// Each loop's samples in 3D (closed from the last back to the first).
    loops: Vec<Vec<DVec3>>,
    /// Each loop's arc length at each sample, and the whole loop's last.
    arcs: Vec<Vec<f64>>,
    lo: DVec3,
    hi: DVec3,
    /// Interior points and their outward normals.
    probes: Vec<(DVec3, DVec3)>,
    area: f64,
    perimeter: f64,
    lattice: OnceLock<Lattice>,
}

/// The face's outward normal at `uv`.
pub(super) fn outward(face: &Face, uv: DVec2) -> DVec3 {
    let n = face.surface.normal(uv);
    if face.orientation {
        n
    } else {
        -n
    }
}

impl<'a> Look<'a> {
    pub(super) fn of(face: &'a Face) -> Option<Look<'a>> {
        let loops = sample_loops(face);
        let outer_k = (0..loops.len())
            .max_by(|&a, &b| loops[a].area.abs().total_cmp(&loops[b].area.abs()))?;
        let uv = |k: usize| -> Vec<DVec2> { loops[k].pts.iter().map(|b| b.uv).collect() };
        let outer = uv(outer_k);
        let holes: Vec<Vec<DVec2>> = (0..loops.len()).filter(|&k| k != outer_k).map(uv).collect();
        let loops3: Vec<Vec<DVec3>> = loops
            .iter()
            .map(|l| l.pts.iter().map(|b| b.p).collect())
            .collect();
        let arcs: Vec<Vec<f64>> = loops3
            .iter()
            .map(|l| {
                let mut acc = 0.0;
                let mut a: Vec<f64> = (0..l.len())
                    .map(|i| {
                        let here = acc;
                        acc += l[i].distance(l[(i + 1) % l.len()]);
                        here
                    })
                    .collect();
                a.push(acc);
                a
            })
            .collect();
        let perimeter = arcs.iter().map(|a| a[a.len() - 1]).sum();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in loops3.iter().flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let uv_box = outer.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), q| (lo.min(*q), hi.max(*q)),
        );
        let mut look = Look {
            face,
            outer,
            holes,
            uv: uv_box,
            loops: loops3,
            arcs,
            lo,
            hi,
            probes: vec![],
            area: 0.0,
            perimeter,
            lattice: OnceLock::new(),
        };
        look.sample_inside();
        Some(look)
    }

    fn uv_box(&self) -> (DVec2, DVec2) {
        self.uv
    }

    /// Is `uv` inside the trim (the outer loop, no hole)?
    fn inside(&self, uv: DVec2) -> bool {
        inside_polygon(&self.outer, uv) && !self.holes.iter().any(|h| inside_polygon(h, uv))
    }

    /// The cell centres of a lattice over the (u,v) box inside the trim: the area, the box
    /// widened by the interior, and up to [`PROBES`] of them as probes.
    fn sample_inside(&mut self) {
        let (lo, hi) = self.uv_box();
        let d = (hi - lo) / LATTICE as f64;
        let surf = self.face.surface.as_ref();
        let mut inside: Vec<(usize, usize)> = vec![];
        // row by row: each loop's crossings of the row once, then each cell by their parity
        // (as `inside`, which casts a ray towards +u)
        for j in 0..LATTICE {
            let v = lo.y + d.y * (j as f64 + 0.5);
            let outer = crossings(&self.outer, v);
            let holes: Vec<Vec<f64>> = self.holes.iter().map(|h| crossings(h, v)).collect();
            let odd = |xs: &[f64], u: f64| (xs.len() - xs.partition_point(|&x| x <= u)) % 2 == 1;
            for i in 0..LATTICE {
                let u = lo.x + d.x * (i as f64 + 0.5);
                if odd(&outer, u) && !holes.iter().any(|h| odd(h, u)) {
                    inside.push((i, j));
                }
            }
        }
        inside.sort_unstable();
        // each inside cell's area from its corners' points (one evaluation a corner, shared
        // by the cells round it)
        let mut corners: Vec<Option<DVec3>> = vec![None; (LATTICE + 1) * (LATTICE + 1)];
        let mut at = |i: usize, j: usize| -> DVec3 {
            *corners[i * (LATTICE + 1) + j]
                .get_or_insert_with(|| surf.eval(lo + d * DVec2::new(i as f64, j as f64)))
        };
        let step = inside.len().div_ceil(PROBES).max(1);
        for (k, &(i, j)) in inside.iter().enumerate() {
            let [a, b, c, e] = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            self.area += 0.5 * (c - a).cross(e - b).length();
            for q in [a, b, c, e] {
                self.lo = self.lo.min(q);
                self.hi = self.hi.max(q);
            }
            if k % step == step / 2 {
                let uv = lo + d * DVec2::new(i as f64 + 0.5, j as f64 + 0.5);
                self.probes.push((surf.eval(uv), outward(self.face, uv)));
            }
        }
    }

    pub(super) fn lattice(&self) -> &Lattice {
        self.lattice.get_or_init(|| {
            let (lo, hi) = self.uv_box();
            let n = 16;
            let at = |a: f64, b: f64| -> Vec<f64> {
                (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
            };
            Lattice::new(self.face.surface.as_ref(), &at(lo.x, hi.x), &at(lo.y, hi.y))
        })
    }

    /// The nearest point of the face's surface to `p` (from its lattice), when it lies
    /// inside the trim: its (u,v) and point.
    pub(super) fn foot(&self, p: DVec3) -> Option<(DVec2, DVec3)> {
        self.foot_near(p, None, 0.0)
    }

    /// [`Look::foot`], by Newton from `hint` (the foot of a point nearby) when that converges
    /// inside the trim within `within` of `p` (Newton from far off can end on the far side of
    /// a curved face), else from the lattice.
    pub(super) fn foot_near(
        &self,
        p: DVec3,
        hint: Option<DVec2>,
        within: f64,
    ) -> Option<(DVec2, DVec3)> {
        let surf: &dyn FaceSurface = self.face.surface.as_ref();
        let (lo, hi) = self.uv_box();
        if let Some(h) = hint {
            let pr = project(surf, p, h);
            let uv = unwrap_near(surf, pr.uv, 0.5 * (lo + hi));
            if pr.converged && pr.distance <= within && self.inside(uv) {
                return Some((uv, surf.eval(uv)));
            }
        }
        let uv = self.lattice().nearest(surf, p)?;
        let uv = unwrap_near(surf, uv, 0.5 * (lo + hi));
        self.inside(uv).then(|| (uv, surf.eval(uv)))
    }

    /// Does the segment from `a` to `b` pass through the face's box widened by `pad`?
    pub(super) fn box_meets(&self, a: DVec3, b: DVec3, pad: f64) -> bool {
        let (lo, hi) = (self.lo - pad, self.hi + pad);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let d = b - a;
        for k in 0..3 {
            if d[k].abs() < 1e-300 {
                if a[k] < lo[k] || a[k] > hi[k] {
                    return false;
                }
                continue;
            }
            let (mut s0, mut s1) = ((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]);
            if s0 > s1 {
                std::mem::swap(&mut s0, &mut s1);
            }
            t0 = t0.max(s0);
            t1 = t1.min(s1);
            if t0 > t1 {
                return false;
            }
        }
        true
    }
}

/// The thickness across from `p` (outward normal `n`) on one of the `candidates`: the nearest
/// opposite within `reach`, and the face it is on. With `hints`, `hints[g]` is the last foot
/// found on face g, for a point near `p` (updated).
pub(super) fn opposite_of(
    looks: &[Look],
    candidates: impl Iterator<Item = usize>,
    (p, n): (DVec3, DVec3),
    reach: f64,
    pad: f64,
    mut hints: Option<&mut [Option<DVec2>]>,
) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for g in candidates {
        let look = &looks[g];
        if !look.box_meets(p, p - n * reach, pad) {
            continue;
        }
        let hint = hints.as_ref().and_then(|h| h[g]);
        let Some((uv, q)) = look.foot_near(p, hint, reach) else {
            continue;
        };
        if let Some(h) = hints.as_mut() {
            h[g] = Some(uv);
        }
        let d = q.distance(p);
        if d <= pad || d > reach || (p - q).dot(n) < ALIGN * d {
            continue;
        }
        if outward(look.face, uv).dot(n) > -ALIGN {
            continue;
        }
        if best.is_none_or(|b| d < b.0) {
            best = Some((d, g));
        }
    }
    best
}

/// Segments of every face's loops hashed on a grid, to find which faces' boundaries a point
/// lies on.
struct Boundaries {
    cell: f64,
    /// Per cell: the segments through it, each with its face, loop and place in the loop.
    grid: FxHashMap<[i64; 3], Vec<(Seg, DVec3, DVec3)>>,
}

/// Where a boundary segment is: its face, its loop, its index in the loop.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Seg {
    face: usize,
    lp: usize,
    i: usize,
}

impl Boundaries {
    fn new(looks: &[Look], cell: f64) -> Boundaries {
        let mut grid: FxHashMap<[i64; 3], Vec<(Seg, DVec3, DVec3)>> = FxHashMap::default();
        let key = |p: DVec3| (p / cell).floor().as_i64vec3().to_array();
        for (face, look) in looks.iter().enumerate() {
            for (lp, l) in look.loops.iter().enumerate() {
                for i in 0..l.len() {
                    let (a, b) = (l[i], l[(i + 1) % l.len()]);
                    // in pieces no longer than a cell: each in the (at most 2 × 2 × 2) cells
                    // of its box
                    let pieces = (a.distance(b) / cell).ceil().max(1.0) as usize;
                    for k in 0..pieces {
                        let (pa, pb) = (
                            a.lerp(b, k as f64 / pieces as f64),
                            a.lerp(b, (k + 1) as f64 / pieces as f64),
                        );
                        let (ka, kb) = (key(pa.min(pb)), key(pa.max(pb)));
                        for x in ka[0]..=kb[0] {
                            for y in ka[1]..=kb[1] {
                                for z in ka[2]..=kb[2] {
                                    grid.entry([x, y, z]).or_default().push((
                                        Seg { face, lp, i },
                                        pa,
                                        pb,
                                    ));
                                }
                            }
                        }
                    }
                }
            }
        }
        Boundaries { cell, grid }
    }

    /// The faces whose boundary passes within `tol` (≤ the cell) of `p`, the sample `own` of
    /// `looks`: other faces, or its own face elsewhere along its loops (a seam's two sides).
    fn faces_near(&self, looks: &[Look], p: DVec3, tol: f64, own: Seg, out: &mut Vec<usize>) {
        out.clear();
        let k = (p / self.cell).floor().as_i64vec3();
        // along its own loop, within a few tolerances of arc length of the sample
        let arc = &looks[own.face].arcs[own.lp];
        let total = *arc.last().unwrap_or(&0.0);
        let beside = |s: &Seg| {
            s.face == own.face && s.lp == own.lp && {
                let d = (arc[s.i] - arc[own.i]).abs();
                d.min(total - d) <= 4.0 * tol
            }
        };
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [k.x + dx, k.y + dy, k.z + dz];
                    for (s, a, b) in self.grid.get(&key).into_iter().flatten() {
                        if !beside(s)
                            && !out.contains(&s.face)
                            && segment_distance(p, *a, *b) <= tol
                        {
                            out.push(s.face);
                        }
                    }
                }
            }
        }
    }
}

/// Where the closed polygon crosses the line v = `v`, sorted: the edges `inside_polygon`
/// counts, at the same u.
fn crossings(poly: &[DVec2], v: f64) -> Vec<f64> {
    let n = poly.len();
    let mut xs: Vec<f64> = (0..n)
        .filter_map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            ((a.y > v) != (b.y > v)).then(|| a.x + (v - a.y) / (b.y - a.y) * (b.x - a.x))
        })
        .collect();
    xs.sort_by(f64::total_cmp);
    xs
}

fn segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared().max(1e-300)).clamp(0.0, 1.0);
    p.distance(a + d * t)
}

/// The sheet `faces` make, or why they make none.
pub fn recognise(faces: &[&Face]) -> Result<Sheet, String> {
    looked(faces).map(|x| x.0)
}

/// [`recognise`], with each face's [`Look`] (in the order of `faces`).
pub(super) fn looked<'a>(faces: &[&'a Face]) -> Result<(Sheet, Vec<Look<'a>>), String> {
    if faces.len() < 3 {
        return Err("fewer than three faces".into());
    }
    let looks: Vec<Look> = {
        use rayon::prelude::*;
        faces.par_iter().filter_map(|f| Look::of(f)).collect()
    };
    if looks.len() != faces.len() {
        return Err("a face has no boundary".into());
    }
    let (lo, hi) = looks.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), l| (lo.min(l.lo), hi.max(l.hi)),
    );
    let diag = (hi - lo).length();
    let (reach, pad) = (0.25 * diag, 1e-7 * diag);
    // each face's probes and their opposites
    // each face's probes and their opposites: a few per face first, within a quarter of the
    // diagonal, then all of them within four times the median of those (an opposite farther
    // than the thickness rule allows is dropped by `across` anyway)
    let probe = |step: usize, reach: f64| -> Vec<Vec<(f64, usize)>> {
        use rayon::prelude::*;
        (0..looks.len())
            .into_par_iter()
            .map(|f| {
                // no hints: a face's probes are too far apart for Newton from one another's
                let others = || (0..looks.len()).filter(move |&g| g != f);
                looks[f]
                    .probes
                    .iter()
                    .step_by(step)
                    .filter_map(|&pn| opposite_of(&looks, others(), pn, reach, pad, None))
                    .collect()
            })
            .collect()
    };
    let mut first: Vec<f64> = probe(PROBES / 4, reach)
        .into_iter()
        .flatten()
        .map(|x| x.0)
        .collect();
    first.sort_by(f64::total_cmp);
    let reach = first
        .get(first.len() / 2)
        .map_or(reach, |&m| reach.min(4.0 * m));
    let found = probe(1, reach);
    let found = across(&looks, found)?;
    let skin: Vec<bool> = (0..looks.len())
        .map(|f| {
            let probes = looks[f].probes.len();
            probes > 0 && found[f].len() as f64 >= SKIN_SHARE * probes as f64
        })
        .collect();
    let ts: Vec<f64> = (0..looks.len())
        .filter(|&f| skin[f])
        .flat_map(|f| found[f].iter().map(|x| x.0))
        .collect();
    if ts.is_empty() {
        return Err("no two faces face each other across it".into());
    }
    let t_min = ts.iter().copied().fold(f64::INFINITY, f64::min);
    let t_max = ts.iter().copied().fold(0.0, f64::max);
    let t_mean = ts.iter().sum::<f64>() / ts.len() as f64;
    let skin_area: f64 = (0..looks.len())
        .filter(|&f| skin[f])
        .map(|f| looks[f].area)
        .sum();
    if t_max > THIN * (0.5 * skin_area).sqrt() {
        return Err(format!(
            "its faces {t_max:.3} apart are not thin beside their extent"
        ));
    }
    for f in (0..looks.len()).filter(|&f| !skin[f]) {
        let width = 2.0 * looks[f].area / looks[f].perimeter.max(1e-300);
        if width > STRIP_WIDTH * t_max {
            return Err(format!(
                "{} is neither a skin nor a strip (about {width:.3} wide, thickness {t_max:.3})",
                faces[f].label()
            ));
        }
    }
    let tol = (0.2 * t_min).max(pad);
    let near = touching(&looks, tol)?;
    let sides = sides_of(&looks, &skin, &found, &near)?;
    unstepped(&looks, &sides, &near)?;
    let opposite = (0..looks.len())
        .map(|f| {
            let mut o: Vec<usize> = found[f].iter().map(|x| x.1).filter(|&g| skin[g]).collect();
            o.sort_unstable();
            o.dedup();
            o
        })
        .collect();
    let sheet = Sheet {
        sides,
        strips: (0..looks.len()).filter(|&f| !skin[f]).collect(),
        opposite,
        thickness: [t_min, t_mean, t_max],
    };
    Ok((sheet, looks))
}

/// The opposites through the sheet, not across it: a narrow solid's side faces face each
/// other too, across its width. The thickness is the area-weighted median of the faces'
/// median distances (over faces most of whose probes found one); opposites beyond
/// [`THROUGH`] times it are dropped.
fn across(looks: &[Look], found: Vec<Vec<(f64, usize)>>) -> Result<Vec<Vec<(f64, usize)>>, String> {
    let mut medians: Vec<(f64, f64)> = vec![];
    for (f, hits) in found.iter().enumerate() {
        let probes = looks[f].probes.len();
        if probes == 0 || (hits.len() as f64) < SKIN_SHARE * probes as f64 {
            continue;
        }
        let mut d: Vec<f64> = hits.iter().map(|h| h.0).collect();
        d.sort_unstable_by(f64::total_cmp);
        medians.push((d[d.len() / 2], looks[f].area));
    }
    if medians.is_empty() {
        return Err("no two faces face each other across it".into());
    }
    medians.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let half = 0.5 * medians.iter().map(|m| m.1).sum::<f64>();
    let mut acc = 0.0;
    let t_ref = medians
        .iter()
        .find(|m| {
            acc += m.1;
            acc >= half
        })
        .map_or(medians[0].0, |m| m.0);
    Ok(found
        .into_iter()
        .map(|hits| {
            hits.into_iter()
                .filter(|h| h.0 <= THROUGH * t_ref)
                .collect()
        })
        .collect())
}

/// Which faces each face's boundary touches (within `tol`); an error when some stretch of a
/// boundary touches no other face (the faces are no closed shell).
fn touching(looks: &[Look], tol: f64) -> Result<Vec<Vec<usize>>, String> {
    use rayon::prelude::*;
    // cells of about the samples' mean spacing (never below the tolerance)
    let (length, count) = looks
        .iter()
        .flat_map(|l| &l.loops)
        .flat_map(|l| (0..l.len()).map(move |i| l[i].distance(l[(i + 1) % l.len()])))
        .fold((0.0, 0usize), |(s, n), d| (s + d, n + 1));
    let bounds = Boundaries::new(looks, tol.max(length / count.max(1) as f64));
    // per face, in order: the faces it touches, or why the faces are no closed shell
    let per_face: Vec<Result<Vec<usize>, String>> = looks
        .par_iter()
        .enumerate()
        .map(|(f, look)| {
            let (mut open, mut crowded, mut seen) = (0, 0, 0);
            let (mut near, mut hits) = (vec![], vec![]);
            for (lp, l) in look.loops.iter().enumerate() {
                for i in (0..l.len()).step_by(4) {
                    let p = l[i];
                    seen += 1;
                    bounds.faces_near(looks, p, tol, Seg { face: f, lp, i }, &mut hits);
                    // away from its vertices, an edge of a closed shell has two faces
                    let at_vertex = look
                        .face
                        .vertices
                        .iter()
                        .any(|v| v.distance(p) <= 2.0 * tol);
                    let others = hits.iter().filter(|&&g| g != f).count();
                    open += usize::from(hits.is_empty());
                    crowded += usize::from(others > 1 && !at_vertex);
                    for &g in hits.iter().filter(|&&g| g != f) {
                        if !near.contains(&g) {
                            near.push(g);
                        }
                    }
                }
            }
            if open as f64 > 0.02 * seen as f64 {
                return Err(format!(
                    "{}'s boundary is on no other face: not a closed shell",
                    look.face.label()
                ));
            }
            if crowded as f64 > 0.02 * seen as f64 {
                return Err(format!(
                    "{} meets two faces along one edge: not one solid's shell",
                    look.face.label()
                ));
            }
            Ok(near)
        })
        .collect();
    per_face.into_iter().collect()
}

/// Each side's skin in as many pieces (faces joined where their boundaries touch) as the
/// other's: a plate whose top steps between two levels over one flat bottom has two mid-surface
/// pieces a step apart, not one sheet.
fn unstepped(looks: &[Look], sides: &[Vec<usize>; 2], near: &[Vec<usize>]) -> Result<(), String> {
    let pieces = |side: &[usize]| -> Vec<usize> {
        let mut uf = UnionFind::new(looks.len());
        for &f in side {
            for &g in near[f].iter().filter(|g| side.contains(g)) {
                uf.union(f, g, false);
            }
        }
        let mut roots: Vec<usize> = side.iter().map(|&f| uf.find(f).0).collect();
        roots.sort_unstable();
        roots.dedup();
        roots
    };
    let (a, b) = (pieces(&sides[0]), pieces(&sides[1]));
    if a.len() != b.len() {
        let (many, side) = if a.len() > b.len() {
            (&a, "outer")
        } else {
            (&b, "inner")
        };
        let names: Vec<String> = many.iter().map(|&f| looks[f].face.label()).collect();
        return Err(format!(
            "its {side} skin is {} pieces ({}) where the other is {}: the sheet steps",
            many.len(),
            names.join(", "),
            a.len().min(b.len())
        ));
    }
    Ok(())
}

/// The skins in two sides: opposite faces apart, touching skins together; the side of the
/// larger area first.
fn sides_of(
    looks: &[Look],
    skin: &[bool],
    found: &[Vec<(f64, usize)>],
    near: &[Vec<usize>],
) -> Result<[Vec<usize>; 2], String> {
    let mut uf = UnionFind::new(looks.len());
    for f in (0..looks.len()).filter(|&f| skin[f]) {
        for &(_, g) in &found[f] {
            if skin[g] {
                uf.union(f, g, true);
            }
        }
        for &g in &near[f] {
            if skin[g] {
                uf.union(f, g, false);
            }
        }
    }
    // per group: each parity's faces and area
    let mut groups: BTreeMap<usize, ([Vec<usize>; 2], [f64; 2])> = BTreeMap::new();
    for f in (0..looks.len()).filter(|&f| skin[f]) {
        let (root, flipped) = uf.find(f);
        if uf.in_conflict(root) {
            return Err(format!(
                "{} faces a face of its own side (no two skins)",
                looks[f].face.label()
            ));
        }
        let g = groups.entry(root).or_default();
        g.0[flipped as usize].push(f);
        g.1[flipped as usize] += looks[f].area;
    }
    let mut sides: [Vec<usize>; 2] = [vec![], vec![]];
    for (_, (mut faces, area)) in groups {
        if faces[0].is_empty() || faces[1].is_empty() {
            return Err("a skin faces no other skin".into());
        }
        // the larger side first; of two alike (a plate), the one with the first face
        let alike = (area[1] - area[0]).abs() <= 1e-6 * area[0].max(area[1]);
        if (alike && faces[1][0] < faces[0][0]) || (!alike && area[1] > area[0]) {
            faces.swap(0, 1);
        }
        let [a, b] = faces;
        sides[0].extend(a);
        sides[1].extend(b);
    }
    sides[0].sort_unstable();
    sides[1].sort_unstable();
    Ok(sides)
}
