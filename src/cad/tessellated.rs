//! Tessellated shapes as the faces they stand for (docs/ARCHITECTURE.md, "STEP import"). AP242
//! writes a part as TRIANGULATED_FACEs and COMPLEX_TRIANGULATED_FACEs (triangles, strips and
//! fans on a COORDINATES_LIST) in a TESSELLATED_SOLID or TESSELLATED_SHELL, each face linked,
//! as a rule, to the exact surface it approximates; OpenCASCADE reads each as a face of
//! triangles. Here each becomes the ADVANCED_FACE it stands for: on its linked surface (or the
//! plane of a flat face with no link), bounded by its triangles' free edges, one POLYLINE edge
//! wherever the face across stays the same, that edge shared with the face across. The face
//! and the shell keep their entity ids, so the product tree, the names and the messages read
//! them as they read a B-rep.

use crate::cad::params::{args, flag, ints, name, r, reals, reference, references, simple, Maker};
use crate::geometry::model::Face;
use glam::DVec3;
use ruststep::ast::{EntityInstance, Parameter, Record};
use std::collections::{BTreeMap, HashMap};

/// Segments in one POLYLINE edge at most: the loop sampling takes a fixed number of samples an
/// edge, so that a long run of segments is cut into edges it samples closely.
const MAX_SEGMENTS: usize = 64;

/// A turn between two segments of a run that makes a vertex (radians): CAD edges are smooth
/// between their vertices, and a circle in six chords turns by 60° a chord.
const SHARP: f64 = std::f64::consts::FRAC_PI_3 + 1e-9;

/// What the faces made of triangles need once converted: for each face (by id), a point of its
/// largest triangle and that triangle's normal (the side the face looks to, its surface
/// orientation being unknown until the surface is read).
pub struct Tessellated {
    pub hints: HashMap<u64, (DVec3, DVec3)>,
    pub warnings: Vec<String>,
}

/// Every point of the file's coordinate lists, one index per distinct position (a seam written
/// twice closes up).
#[derive(Default)]
struct Points {
    at: HashMap<[u64; 3], usize>,
    pos: Vec<DVec3>,
}

impl Points {
    fn index(&mut self, p: DVec3) -> usize {
        // -0.0 and 0.0 are one position
        let key = (p + DVec3::ZERO).to_array().map(f64::to_bits);
        *self.at.entry(key).or_insert_with(|| {
            self.pos.push(p);
            self.pos.len() - 1
        })
    }
}

/// One tessellated face read: its triangles in point indices and its link.
struct TriFace {
    id: u64,
    name: Parameter,
    link: Option<u64>,
    tris: Vec<[usize; 3]>,
}

fn int_lists(p: Option<&Parameter>) -> Vec<Vec<i64>> {
    match p {
        Some(Parameter::List(v)) => v.iter().map(|x| ints(Some(x))).collect(),
        _ => vec![],
    }
}

/// A COORDINATES_LIST's points.
fn coordinates(rec: &Record) -> Option<Vec<DVec3>> {
    let Some(Parameter::List(rows)) = args(rec).get(2) else {
        return None;
    };
    rows.iter()
        .map(|row| {
            let x = reals(Some(row));
            (x.len() == 3 && x.iter().all(|c| c.is_finite())).then(|| DVec3::new(x[0], x[1], x[2]))
        })
        .collect()
}

/// A face's triangles in point indices: TRIANGULATED_FACE's triangles, COMPLEX_TRIANGULATED_FACE's
/// strips (every other triangle turned so that all wind alike) and fans. Its indices count
/// from one in its `pnindex` when it has one, else in its coordinate list.
fn triangles(rec: &Record, list: &[usize]) -> Result<Vec<[usize; 3]>, String> {
    let a = args(rec);
    let pnindex = ints(a.get(5));
    let point = |i: i64| -> Result<usize, String> {
        let j = match pnindex.is_empty() {
            true => i,
            false => *pnindex
                .get((i - 1).max(0) as usize)
                .filter(|_| i >= 1)
                .ok_or(format!("index {i} past its pnindex"))?,
        };
        list.get((j - 1).max(0) as usize)
            .filter(|_| j >= 1)
            .copied()
            .ok_or(format!("point {j} past its coordinate list"))
    };
    let mut out = vec![];
    let mut push = |t: [i64; 3]| -> Result<(), String> {
        let t = [point(t[0])?, point(t[1])?, point(t[2])?];
        if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
            out.push(t);
        }
        Ok(())
    };
    if rec.name == "TRIANGULATED_FACE" {
        for t in int_lists(a.get(6)) {
            if t.len() != 3 {
                return Err(format!("a triangle of {} points", t.len()));
            }
            push([t[0], t[1], t[2]])?;
        }
    } else {
        for s in int_lists(a.get(6)) {
            for k in 2..s.len() {
                push(match k % 2 {
                    0 => [s[k - 2], s[k - 1], s[k]],
                    _ => [s[k - 1], s[k - 2], s[k]],
                })?;
            }
        }
        for f in int_lists(a.get(7)) {
            for k in 2..f.len() {
                push([f[0], f[k - 1], f[k]])?;
            }
        }
    }
    if out.is_empty() {
        return Err("no triangle".into());
    }
    Ok(out)
}

/// The closed loops of a face's free edges (edges of one of its triangles only), each as its
/// points in the triangles' winding, from its smallest point index.
fn boundary_loops(tris: &[[usize; 3]]) -> Result<Vec<Vec<usize>>, String> {
    let mut uses: HashMap<(usize, usize), u32> = HashMap::new();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut next: BTreeMap<usize, usize> = BTreeMap::new();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if uses[&(a.min(b), a.max(b))] == 1 && next.insert(a, b).is_some() {
                return Err("its triangles' boundary touches itself at a point".into());
            }
        }
    }
    let mut loops = vec![];
    while let Some((&start, _)) = next.iter().next() {
        let mut lp = vec![start];
        let mut at = next.remove(&start).unwrap_or(start);
        while at != start {
            lp.push(at);
            at = next
                .remove(&at)
                .ok_or("its triangles' boundary does not close")?;
        }
        loops.push(lp);
    }
    if loops.is_empty() {
        return Err("its triangles have no free edge (a closed surface of one face)".into());
    }
    Ok(loops)
}

/// Where a loop's edges change the face across them, or turn by more than [`SHARP`] (a
/// corner of a free boundary), as indices into `lp`; a loop with neither gets its smallest
/// point, so that both faces on it pick the same.
fn breaks(lp: &[usize], pos: &[DVec3], across: impl Fn(usize, usize) -> usize) -> Vec<usize> {
    let n = lp.len();
    let nb: Vec<usize> = (0..n).map(|i| across(lp[i], lp[(i + 1) % n])).collect();
    let sharp = |i: usize| {
        let (a, b, c) = (pos[lp[(i + n - 1) % n]], pos[lp[i]], pos[lp[(i + 1) % n]]);
        (b - a).angle_between(c - b) > SHARP
    };
    let at: Vec<usize> = (0..n)
        .filter(|&i| nb[(i + n - 1) % n] != nb[i] || sharp(i))
        .collect();
    match at.is_empty() {
        true => vec![(0..n).min_by_key(|&i| lp[i]).unwrap_or(0)],
        false => at,
    }
}

/// A plane through flat triangles: (centroid, unit normal along their winding), or None when
/// they are not flat within 1e-5 of their extent.
fn flat_plane(tris: &[[usize; 3]], pos: &[DVec3]) -> Option<(DVec3, DVec3)> {
    let mut n = DVec3::ZERO;
    let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
    let mut sum = DVec3::ZERO;
    for t in tris {
        let [a, b, c] = t.map(|i| pos[i]);
        n += (b - a).cross(c - a);
        for p in [a, b, c] {
            (lo, hi, sum) = (lo.min(p), hi.max(p), sum + p);
        }
    }
    let n = n.try_normalize()?;
    let c = sum / (3 * tris.len()) as f64;
    let tol = 1e-5 * (hi - lo).length();
    tris.iter()
        .flatten()
        .all(|&i| (pos[i] - c).dot(n).abs() <= tol)
        .then_some((c, n))
}

/// The new entities: one CARTESIAN_POINT per point and VERTEX_POINT per vertex used, and each
/// run of free edges between two vertices as POLYLINE edges, made once for both faces on it.
struct Edges<'p> {
    pos: &'p [DVec3],
    m: Maker,
    points: HashMap<usize, u64>,
    vertices: HashMap<usize, u64>,
    /// A run by (first, second, last point) in its stored direction: its EDGE_CURVEs in order.
    runs: HashMap<(usize, usize, usize), Vec<u64>>,
}

impl Edges<'_> {
    fn point(&mut self, i: usize) -> u64 {
        if let Some(&id) = self.points.get(&i) {
            return id;
        }
        let id = self.m.point(self.pos[i]);
        self.points.insert(i, id);
        id
    }

    fn vertex(&mut self, i: usize) -> u64 {
        if let Some(&id) = self.vertices.get(&i) {
            return id;
        }
        let p = self.point(i);
        let id = self.m.add("VERTEX_POINT", vec![name(), r(p)]);
        self.vertices.insert(i, id);
        id
    }

    /// A plane through `c` with normal `n`.
    fn plane(&mut self, c: DVec3, n: DVec3) -> u64 {
        let x = n.any_orthonormal_vector();
        let pc = self.m.point(c);
        let (pn, px) = (self.m.direction(n), self.m.direction(x));
        let axis = self
            .m
            .add("AXIS2_PLACEMENT_3D", vec![name(), r(pc), r(pn), r(px)]);
        self.m.add("PLANE", vec![name(), r(axis)])
    }

    /// A face's bounds: each loop cut into runs where the face across changes (`other`), the
    /// longest loop the outer one.
    fn bounds(
        &mut self,
        lps: &[Vec<usize>],
        other: impl Fn(usize, usize) -> usize,
    ) -> Vec<Parameter> {
        // the longest loop is the outer one
        let length = |lp: &Vec<usize>| -> f64 {
            (0..lp.len())
                .map(|i| self.pos[lp[i]].distance(self.pos[lp[(i + 1) % lp.len()]]))
                .sum()
        };
        let outer = (0..lps.len())
            .max_by(|&a, &b| length(&lps[a]).total_cmp(&length(&lps[b])))
            .unwrap_or(0);
        let mut bounds = vec![];
        for (j, lp) in lps.iter().enumerate() {
            let at = breaks(lp, self.pos, &other);
            let mut oriented = vec![];
            for (q, &s) in at.iter().enumerate() {
                let e = at[(q + 1) % at.len()];
                let len = (e + lp.len() - s - 1) % lp.len() + 1;
                let run: Vec<usize> = (0..=len).map(|i| lp[(s + i) % lp.len()]).collect();
                oriented.extend(self.run(&run));
            }
            let lp_id = self
                .m
                .add("EDGE_LOOP", vec![name(), Parameter::List(oriented)]);
            let kind = if j == outer {
                "FACE_OUTER_BOUND"
            } else {
                "FACE_BOUND"
            };
            bounds.push(r(self.m.add(kind, vec![name(), r(lp_id), flag(true)])));
        }
        bounds
    }

    /// The oriented edges of one run of points, in the run's direction.
    fn run(&mut self, run: &[usize]) -> Vec<Parameter> {
        let k = run.len();
        let forward = (run[0], run[1]) <= (run[k - 1], run[k - 2]);
        let stored: Vec<usize> = match forward {
            true => run.to_vec(),
            false => run.iter().rev().copied().collect(),
        };
        let key = (stored[0], stored[1], stored[k - 1]);
        if !self.runs.contains_key(&key) {
            let pieces = (k - 1).div_ceil(MAX_SEGMENTS);
            let mut edges = Vec::with_capacity(pieces);
            for p in 0..pieces {
                let (a, b) = (p * (k - 1) / pieces, (p + 1) * (k - 1) / pieces);
                let pts: Vec<Parameter> = (a..=b).map(|i| r(self.point(stored[i]))).collect();
                let line = self.m.add("POLYLINE", vec![name(), Parameter::List(pts)]);
                let (va, vb) = (self.vertex(stored[a]), self.vertex(stored[b]));
                edges.push(self.m.add(
                    "EDGE_CURVE",
                    vec![name(), r(va), r(vb), r(line), flag(true)],
                ));
            }
            self.runs.insert(key, edges);
        }
        let mut list = self.runs[&key].clone();
        if !forward {
            list.reverse();
        }
        list.into_iter()
            .map(|e| r(self.m.oriented_edge(e, forward)))
            .collect()
    }
}

/// A face of triangles (AP242's tessellated faces).
fn is_tri_face(name: &str) -> bool {
    name == "TRIANGULATED_FACE" || name == "COMPLEX_TRIANGULATED_FACE"
}

/// Every point of the coordinate lists, and the tessellated faces (a face linked to a B-rep
/// face is that face's picture: the B-rep is read), a warning for each left out.
fn read_faces(
    entities: &[EntityInstance],
    kind: &HashMap<u64, String>,
    warnings: &mut Vec<String>,
) -> (Points, Vec<TriFace>) {
    // the points of each coordinate list
    let mut points = Points::default();
    let mut lists: HashMap<u64, Vec<usize>> = HashMap::new();
    for (id, rec) in entities.iter().filter_map(simple) {
        if rec.name == "COORDINATES_LIST" {
            if let Some(c) = coordinates(rec) {
                lists.insert(id, c.into_iter().map(|p| points.index(p)).collect());
            }
        }
    }
    // the faces (a face linked to a B-rep face is that face's picture: the B-rep is read)
    let brep = |id: Option<u64>| {
        id.and_then(|i| kind.get(&i)).is_some_and(|k| {
            matches!(
                k.as_str(),
                "ADVANCED_FACE" | "FACE_SURFACE" | "ORIENTED_FACE"
            )
        })
    };
    let mut faces: Vec<TriFace> = vec![];
    for (id, rec) in entities.iter().filter_map(simple) {
        if !is_tri_face(&rec.name) {
            continue;
        }
        let a = args(rec);
        let link = reference(a.get(4));
        if brep(link) {
            continue;
        }
        let list = reference(a.get(1)).and_then(|l| lists.get(&l));
        match list
            .ok_or("no coordinate list".to_string())
            .and_then(|l| triangles(rec, l))
        {
            Ok(tris) => faces.push(TriFace {
                id,
                name: a.first().cloned().unwrap_or_else(name),
                link,
                tris,
            }),
            Err(why) => warnings.push(format!("{} #{id} left out: {why}", rec.name)),
        }
    }
    (points, faces)
}

/// Each face's loops of free edges (None when they cannot be traced, with a warning), and the
/// faces on each free edge.
#[allow(clippy::type_complexity)]
fn free_edges(
    faces: &[TriFace],
    warnings: &mut Vec<String>,
) -> (
    Vec<Option<Vec<Vec<usize>>>>,
    HashMap<(usize, usize), Vec<usize>>,
) {
    // which faces lie across each free edge
    let mut loops_of: Vec<Option<Vec<Vec<usize>>>> = Vec::with_capacity(faces.len());
    let mut across: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (k, f) in faces.iter().enumerate() {
        match boundary_loops(&f.tris) {
            Ok(lps) => {
                for lp in &lps {
                    for i in 0..lp.len() {
                        let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
                        across.entry((a.min(b), a.max(b))).or_default().push(k);
                    }
                }
                loops_of.push(Some(lps));
            }
            Err(why) => {
                warnings.push(format!("triangulated face #{} left out: {why}", f.id));
                loops_of.push(None);
            }
        }
    }
    (loops_of, across)
}

/// A point of the face's largest triangle and that triangle's normal.
fn hint(tris: &[[usize; 3]], pos: &[DVec3]) -> (DVec3, DVec3) {
    let big = tris
        .iter()
        .map(|t| t.map(|i| pos[i]))
        .max_by(|a, b| {
            let area = |t: &[DVec3; 3]| (t[1] - t[0]).cross(t[2] - t[0]).length_squared();
            area(a).total_cmp(&area(b))
        })
        .unwrap_or([DVec3::ZERO; 3]);
    let normal = (big[1] - big[0]).cross(big[2] - big[0]).normalize_or_zero();
    ((big[0] + big[1] + big[2]) / 3.0, normal)
}

/// Read every tessellated face of `entities` and put the faces and shells they stand for in
/// their places (the new edges, loops and planes added at the end).
pub fn rewrite(entities: &mut Vec<EntityInstance>) -> Tessellated {
    let mut out = Tessellated {
        hints: HashMap::new(),
        warnings: vec![],
    };
    if !entities
        .iter()
        .filter_map(simple)
        .any(|(_, r)| is_tri_face(&r.name))
    {
        return out;
    }
    let kind: HashMap<u64, String> = entities
        .iter()
        .map(|e| match e {
            EntityInstance::Simple { id, record } => (*id, record.name.clone()),
            EntityInstance::Complex { id, .. } => (*id, "(complex)".into()),
        })
        .collect();
    let (points, faces) = read_faces(entities, &kind, &mut out.warnings);
    let (loops_of, across) = free_edges(&faces, &mut out.warnings);
    let mut edges = Edges {
        pos: &points.pos,
        m: Maker::after(entities),
        points: HashMap::new(),
        vertices: HashMap::new(),
        runs: HashMap::new(),
    };
    let mut made: HashMap<u64, Record> = HashMap::new();
    for (k, f) in faces.iter().enumerate() {
        let Some(lps) = &loops_of[k] else { continue };
        let other = |a: usize, b: usize| {
            across[&(a.min(b), a.max(b))]
                .iter()
                .copied()
                .find(|&o| o != k)
                .unwrap_or(usize::MAX)
        };
        let surface = match f.link {
            Some(s) => s,
            None => match flat_plane(&f.tris, &points.pos) {
                Some((c, n)) => edges.plane(c, n),
                None => {
                    out.warnings.push(format!(
                        "triangulated face #{} left out: it links no surface and is not flat",
                        f.id
                    ));
                    continue;
                }
            },
        };
        let bounds = edges.bounds(lps, other);
        out.hints.insert(f.id, hint(&f.tris, &points.pos));
        made.insert(
            f.id,
            Record {
                name: "ADVANCED_FACE".into(),
                parameter: Parameter::List(vec![
                    f.name.clone(),
                    Parameter::List(bounds),
                    r(surface),
                    flag(true),
                ]),
            },
        );
    }
    let n_faces = made.len();
    shells(entities, &mut made, &kind, &mut edges.m);
    for e in entities.iter_mut() {
        if let EntityInstance::Simple { id, record } = e {
            if let Some(rec) = made.remove(id) {
                *record = rec;
            }
        }
    }
    entities.append(&mut edges.m.made);
    if n_faces > 0 {
        out.warnings.push(format!(
            "{n_faces} face{} written as triangles (tessellated): read on {} linked surface{}, bounded by {} triangles' edges",
            if n_faces == 1 { "" } else { "s" },
            if n_faces == 1 { "its" } else { "their" },
            if n_faces == 1 { "" } else { "s" },
            if n_faces == 1 { "its" } else { "their" },
        ));
    }
    out
}

/// The shells holding the made faces: a TESSELLATED_SHELL becomes an OPEN_SHELL and a
/// TESSELLATED_SOLID a CLOSED_SHELL of them (each keeping its id; one linked to a B-rep is its
/// picture, and stays out); faces a representation lists loose get an OPEN_SHELL of their own,
/// which takes their place in its items.
fn shells(
    entities: &mut [EntityInstance],
    made: &mut HashMap<u64, Record>,
    kind: &HashMap<u64, String>,
    m: &mut Maker,
) {
    let mut in_shell = std::collections::HashSet::new();
    let mut loose: Vec<(u64, Vec<u64>)> = vec![];
    for e in entities.iter() {
        let EntityInstance::Simple { id, record } = e else {
            continue;
        };
        let a = args(record);
        let shell = match record.name.as_str() {
            "TESSELLATED_SHELL" => "OPEN_SHELL",
            "TESSELLATED_SOLID" => "CLOSED_SHELL",
            n if n.ends_with("SHAPE_REPRESENTATION") => {
                let faces: Vec<u64> = references(a.get(1))
                    .into_iter()
                    .filter(|f| made.get(f).is_some_and(|m| m.name == "ADVANCED_FACE"))
                    .collect();
                if !faces.is_empty() {
                    loose.push((*id, faces));
                }
                continue;
            }
            _ => continue,
        };
        // a shell linked to a B-rep shell, a solid to a B-rep solid
        if reference(a.get(2)).is_some_and(|l| kind.contains_key(&l)) {
            continue;
        }
        let faces: Vec<Parameter> = references(a.get(1))
            .into_iter()
            .filter(|f| made.contains_key(f))
            .map(r)
            .collect();
        if faces.is_empty() {
            continue;
        }
        in_shell.extend(references(a.get(1)));
        made.insert(
            *id,
            Record {
                name: shell.into(),
                parameter: Parameter::List(vec![
                    a.first().cloned().unwrap_or_else(name),
                    Parameter::List(faces),
                ]),
            },
        );
    }
    // loose faces: one shell for each set of them
    let mut shell_of: HashMap<Vec<u64>, u64> = HashMap::new();
    let mut items: HashMap<u64, Vec<u64>> = HashMap::new();
    for (rep, faces) in loose {
        let faces: Vec<u64> = faces
            .into_iter()
            .filter(|f| !in_shell.contains(f))
            .collect();
        if faces.is_empty() {
            continue;
        }
        let shell = *shell_of.entry(faces.clone()).or_insert_with(|| {
            m.add(
                "OPEN_SHELL",
                vec![
                    name(),
                    Parameter::List(faces.iter().map(|&f| r(f)).collect()),
                ],
            )
        });
        items.insert(rep, [faces, vec![shell]].concat());
    }
    for e in entities.iter_mut() {
        let EntityInstance::Simple { id, record } = e else {
            continue;
        };
        let Some(drop) = items.get(id) else { continue };
        let shell = *drop.last().unwrap_or(&0);
        if let Parameter::List(a) = &mut record.parameter {
            if let Some(Parameter::List(list)) = a.get_mut(1) {
                list.retain(|p| reference(Some(p)).is_none_or(|x| !drop.contains(&x)));
                list.push(r(shell));
            }
        }
    }
}

/// A face made of triangles, once converted: turned to the side its triangles look to (`hint`,
/// a point of them and their normal there), and its tolerance at least the distance its
/// boundary's chords keep from its surface (the file's triangles are its accuracy).
pub fn settle(face: &mut Face, hint: (DVec3, DVec3)) {
    use crate::geometry::geom::project;
    let surface = face.surface.as_ref();
    if let Some(uv) = surface.global_nearest(hint.0) {
        let uv = project(surface, hint.0, uv).uv;
        face.orientation = surface.normal(uv).dot(hint.1) >= 0.0;
    }
    let chords = crate::geometry::param::sample_loops(face)
        .iter()
        .map(|l| l.max_deviation)
        .fold(0.0, f64::max);
    face.tolerance = face.tolerance.max(chords);
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::path::Path;

    /// A box `l` as a TESSELLATED_SOLID of six TRIANGULATED_FACEs (no link: flat), each a grid
    /// of `n` cells along each axis, its diagonals flipped where `flips` has a bit set, the
    /// face at z = l.z written as a COMPLEX_TRIANGULATED_FACE of strips. All wound outward.
    fn tessellated_box(l: DVec3, n: [usize; 3], flips: u64) -> String {
        let id = |p: [usize; 3]| 1 + p[0] + (n[0] + 1) * (p[1] + (n[1] + 1) * p[2]);
        let mut pts = vec![];
        for k in 0..=n[2] {
            for j in 0..=n[1] {
                for i in 0..=n[0] {
                    let q = DVec3::new(i as f64, j as f64, k as f64)
                        / DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64)
                        * l;
                    pts.push(format!("({:?},{:?},{:?})", q.x, q.y, q.z));
                }
            }
        }
        let mut d = format!(
            "#10=COORDINATES_LIST('',{},({}));\n",
            pts.len(),
            pts.join(",")
        );
        // (a axis, b axis, fixed axis at its far end?) with e_a x e_b outward
        let faces = [
            (2, 1, 0, false),
            (1, 2, 0, true),
            (0, 2, 1, false),
            (2, 0, 1, true),
            (1, 0, 2, false),
            (0, 1, 2, true),
        ];
        let mut ids = vec![];
        let mut bit = 0;
        for (f, &(a, b, c, far)) in faces.iter().enumerate() {
            let at = |i: usize, j: usize| {
                let mut p = [0; 3];
                (p[a], p[b], p[c]) = (i, j, if far { n[c] } else { 0 });
                id(p)
            };
            let fid = 20 + f;
            ids.push(format!("#{fid}"));
            if f == 5 {
                // strips along a, one per row of b: (i, j+1), (i, j), (i+1, j+1), (i+1, j), ...
                let strips: Vec<String> = (0..n[b])
                    .map(|j| {
                        let s: Vec<String> = (0..=n[a])
                            .flat_map(|i| [at(i, j + 1), at(i, j)])
                            .map(|x| x.to_string())
                            .collect();
                        format!("({})", s.join(","))
                    })
                    .collect();
                d += &format!(
                    "#{fid}=COMPLEX_TRIANGULATED_FACE('',#10,0,(),$,(),({}),());\n",
                    strips.join(",")
                );
                continue;
            }
            let mut tris = vec![];
            for i in 0..n[a] {
                for j in 0..n[b] {
                    let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                    bit = (bit + 1) % 64;
                    let t = match flips >> bit & 1 {
                        0 => [[q[0], q[1], q[2]], [q[0], q[2], q[3]]],
                        _ => [[q[0], q[1], q[3]], [q[1], q[2], q[3]]],
                    };
                    tris.extend(t.map(|t| format!("({},{},{})", t[0], t[1], t[2])));
                }
            }
            d += &format!(
                "#{fid}=TRIANGULATED_FACE('',#10,0,(),$,(),({}));\n",
                tris.join(",")
            );
        }
        d += &format!(
            "#30=TESSELLATED_SOLID('box',({}),$);\n#31=TESSELLATED_SHAPE_REPRESENTATION('',(#30),$);\n",
            ids.join(",")
        );
        format!("ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n{d}ENDSEC;\nEND-ISO-10303-21;\n")
    }

    /// Signed volume and area of a mesh's elements.
    fn volume_area(m: &crate::QuadMesh) -> (f64, f64) {
        let mut vol = 0.0;
        let mut area = 0.0;
        let elements = m
            .quads
            .iter()
            .map(|q| q.to_vec())
            .chain(m.tris.iter().map(|t| t.to_vec()));
        for e in elements {
            let p: Vec<DVec3> = e.iter().map(|&i| m.nodes[i]).collect();
            for k in 1..p.len() - 1 {
                vol += p[0].dot(p[k].cross(p[k + 1])) / 6.0;
                area += 0.5 * (p[k] - p[0]).cross(p[k + 1] - p[0]).length();
            }
        }
        (vol, area)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        /// Any box written as triangles reads as its six faces, four edges each (a corner where
        /// the face across changes), and meshes as a closed shell of quads with its volume.
        #[test]
        fn a_tessellated_box_reads_as_its_faces_and_meshes_closed(
            l in (20.0..80.0f64, 20.0..80.0f64, 20.0..80.0f64),
            n in (1..6usize, 1..6usize, 1..6usize),
            flips in any::<u64>(),
        ) {
            let l = DVec3::new(l.0, l.1, l.2);
            let text = tessellated_box(l, [n.0, n.1, n.2], flips);
            let m = crate::cad::step::parse(&text, Path::new("box.stp")).unwrap();
            prop_assert!(m.dropped.is_empty());
            prop_assert_eq!(m.faces.len(), 6);
            for f in &m.faces {
                prop_assert_eq!(f.loops.len(), 1);
                prop_assert_eq!(f.loops[0].len(), 4, "face #{:?}", f.step_id);
                prop_assert_eq!(f.kind.as_str(), "PLANE");
            }
            let size = l.min_element() / 4.0;
            let opts = crate::MeshOptions { size: Some(size), ..Default::default() };
            let faces: Vec<&crate::geometry::model::Face> = m.faces.iter().collect();
            let shell = crate::mesh_shell(&faces, &[], &opts).unwrap();
            prop_assert!(shell.failed.is_empty());
            prop_assert!(shell.mesh.tris.is_empty());
            let defects = crate::mesh::invariants::check(&shell.mesh, size, &|_, _| false);
            prop_assert!(defects.is_empty(), "{}", defects);
            let (vol, area) = volume_area(&shell.mesh);
            let (v0, a0) = (l.x * l.y * l.z, 2.0 * (l.x * l.y + l.y * l.z + l.z * l.x));
            prop_assert!((vol - v0).abs() < 1e-9 * v0, "volume {} against {}", vol, v0);
            prop_assert!((area - a0).abs() < 1e-9 * a0);
        }
    }

    /// A flat square wound about +z, linked to a PLANE whose normal is -z: read turned over, so
    /// that its quads face +z as its triangles do.
    #[test]
    fn a_face_against_its_linked_surface_is_turned_to_its_triangles() {
        let text = "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n\
            #1=CARTESIAN_POINT('',(0.,0.,0.));\n#2=DIRECTION('',(0.,0.,-1.));\n\
            #3=DIRECTION('',(1.,0.,0.));\n#4=AXIS2_PLACEMENT_3D('',#1,#2,#3);\n#5=PLANE('',#4);\n\
            #10=COORDINATES_LIST('',5,((0.,0.,0.),(40.,0.,0.),(40.,30.,0.),(0.,30.,0.),(20.,15.,0.)));\n\
            #11=TRIANGULATED_FACE('',#10,0,(),#5,(),((1,2,5),(2,3,5),(3,4,5),(4,1,5)));\n\
            #12=TESSELLATED_SHELL('',(#11),$);\n\
            #13=TESSELLATED_SHAPE_REPRESENTATION('',(#12),$);\nENDSEC;\nEND-ISO-10303-21;\n";
        let m = crate::cad::step::parse(text, Path::new("flat.stp")).unwrap();
        assert_eq!(m.faces.len(), 1);
        let f = &m.faces[0];
        assert_eq!(f.step_id, Some(11));
        assert!(!f.orientation);
        let opts = crate::MeshOptions {
            size: Some(5.0),
            ..Default::default()
        };
        let (mesh, report) = crate::mesh_face(f, &[], &opts).unwrap();
        assert!(report.is_ok());
        assert_eq!(mesh.quads.len(), 48);
        for q in &mesh.quads {
            let p = q.map(|i| mesh.nodes[i]);
            assert!((p[2] - p[0]).cross(p[3] - p[1]).z > 0.0);
        }
    }

    /// A face whose triangles close on themselves, or that links no surface and is not flat,
    /// is left out with its reason.
    #[test]
    fn a_face_without_a_boundary_or_a_surface_is_left_out_saying_why() {
        let text = "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n\
            #10=COORDINATES_LIST('',4,((0.,0.,0.),(10.,0.,0.),(0.,10.,0.),(0.,0.,10.)));\n\
            #11=TRIANGULATED_FACE('',#10,0,(),$,(),((1,3,2),(1,2,4),(2,3,4),(3,1,4)));\n\
            #12=TRIANGULATED_FACE('',#10,0,(),$,(),((1,2,4),(2,3,4)));\n\
            #13=TESSELLATED_SHELL('',(#11,#12),$);\n\
            #14=TESSELLATED_SHAPE_REPRESENTATION('',(#13),$);\nENDSEC;\nEND-ISO-10303-21;\n";
        let err = crate::cad::step::parse(text, Path::new("t.stp"))
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("#11 left out: its triangles have no free edge"),
            "{err}"
        );
        let mut e: Vec<EntityInstance> = crate::cad::stepscan::prepare(text).unwrap().entities;
        let t = rewrite(&mut e);
        assert!(
            t.warnings
                .iter()
                .any(|w| w.contains("#12 left out: it links no surface and is not flat")),
            "{:?}",
            t.warnings
        );
    }
}
