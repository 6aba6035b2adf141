//! The all-quad fill of a face no block layout covers (docs/method.md, "The all-quad fill"):
//! every other boundary node and the welds are triangulated at twice the element size, pairs
//! of triangles that make good quads are joined, every cell is split at its edges' middles and
//! its centre (a quad into four, a triangle into three), and the inner nodes are smoothed. The
//! boundary nodes are the neighbours' where they meshed; the welds are nodes.

use super::rings::{make_rings, Rings};
use super::*;
use crate::mesh::relax::{relax, score, tangled, untangle};
use crate::tfi::sides::vertex_angles;
use spade::{AngleLimit, RefinementParameters, Triangulation};
use std::collections::HashMap;

/// Triangle pairs whose quad scores below this stay triangles (three quads each): a split
/// triangle's quads score about 0.8 (D 0.55 of the 0.7 limit), so a worse quad is not taken.
const JOIN_SCORE: f64 = 0.15;
/// Smoothing sweeps over the fill's inner nodes.
const SWEEPS: usize = 60;
/// Rounds of untangling before the smoothing.
const UNTANGLE_ROUNDS: usize = 20;

/// A cell of the coarse mesh: a quad or a triangle, its corners counter-clockwise in the flat
/// map, as indices into the coarse vertices.
enum Cell {
    Quad([usize; 4]),
    Tri([usize; 3]),
}

/// Fill `face` with quads of about `fo.size`, conforming to `fixed` (the boundary segments
/// of the faces meshed before it); welds given to the face become nodes.
pub fn fill_quads(
    face: &Face,
    welds: &[Weld],
    fixed: &[[DVec3; 2]],
    fo: &FillOptions,
) -> Result<Fill> {
    // Steps 1-3: boundary nodes, each loop an even count (a quad mesh's boundary has one); the
    // flat map; welds projected onto the surface, to be nodes
    let Start {
        b,
        flat,
        nodes,
        placed,
        skips,
    } = Start::of(face, welds, fixed, fo, true)?;
    // Steps 4-8 with rings; where a ring leaves a quad turned over, without them
    let fixed_nodes: Vec<usize> = placed.iter().map(|w| w.vertex).collect();
    let made =
        |with_rings| rings_and_fill(face, fo, &b, &flat, nodes.clone(), &fixed_nodes, with_rings);
    let (mut mesh, mut rings) = made(true)?;
    let turned = tangled(&mesh).len();
    if turned > 0 && rings.rings.iter().any(|&r| r > 0) {
        let (plain, none) = made(false)?;
        if tangled(&plain).len() < turned {
            (mesh, rings) = (plain, none);
        }
    }
    let warnings = vec![format!("{}: filled with quads (the all-quad fill)", fo.why)];
    let mut fill = finish_fill(face, welds, mesh, placed, skips, warnings)?;
    fill.report.washers = (1..b.ranges.len())
        .filter(|&l| rings.rings[l] > 0)
        .map(|l| WasherReport {
            hole: l,
            rings: rings.rings[l],
            hole_nodes: b.ranges[l].len(),
        })
        .collect();
    Ok(fill)
}

/// Steps 4-8 of the fill from its boundary `b` and `nodes` (boundary, welds): the rings (none
/// unless `with_rings`), the coarse triangles, pairs, subdivision and smoothing, nodes
/// `fixed` (the welds') kept.
fn rings_and_fill(
    face: &Face,
    fo: &FillOptions,
    b: &Boundary,
    flat: &FlatMap,
    mut nodes: Vec<Node>,
    fixed: &[usize],
    with_rings: bool,
) -> Result<(QuadMesh, Rings)> {
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let welds_at = b.nodes.len()..nodes.len();
    // Step 4: rings of quads along the loops (washers round the holes)
    let cycles: Vec<Vec<usize>> = b.ranges.iter().map(|r| r.clone().collect()).collect();
    let weld_nodes: Vec<usize> = welds_at.clone().collect();
    let rings = if with_rings {
        make_rings(surf, flat, &mut nodes, &cycles, &weld_nodes)
    } else {
        Rings::none(cycles)
    };
    let lp = Loops::of(face, b, &rings, welds_at, nodes.len());
    // Step 5: every other node of the loops inside the rings and the welds, triangulated at
    // twice the size
    let (mut verts, mut tris) = coarse_mesh(&lp, flat, &nodes, fo).map_err(unmappable(face, fo))?;
    // a triangle with two boundary edges where the boundary runs nearly straight is flipped
    // with its neighbour: its quad at that node would have two boundary segments in line
    flip_flat_ears(&lp, flat, &verts, &nodes, &mut tris);
    // Step 6: pairs of triangles into quads, where the quad is good
    let cells = join_pairs(surf, &verts, &tris, &lp, &nodes);
    // Step 7: every cell split at its edges' middles and its centre
    let mut mesh = split_cells(face, flat, &mut verts, &cells, &lp, nodes, &rings.quads);
    // Step 8: the inner nodes smoothed (the rings' too), boundary and weld nodes fixed
    let mut free = vec![true; mesh.nodes.len()];
    free[..b.nodes.len()].fill(false);
    for &v in fixed {
        free[v] = false;
    }
    let movable: Vec<usize> = (0..mesh.nodes.len()).filter(|&k| free[k]).collect();
    // a cell hugging a curved boundary can split into a quad turned over: untangled first
    untangle(&mut mesh, &movable, surf, UNTANGLE_ROUNDS);
    relax(&mut mesh, &movable, surf, SWEEPS);
    Ok((mesh, rings))
}

/// The loops the triangulation meets: the rings' innermost (or the face's loops where they
/// have none), which of their nodes are coarse, and where each node is on them.
struct Loops {
    cycles: Vec<Vec<usize>>,
    /// Per node: its loop and place on it.
    at: Vec<Option<(usize, usize)>>,
    coarse: Vec<bool>,
    /// The welds' nodes.
    welds: std::ops::Range<usize>,
}

impl Loops {
    fn of(
        face: &Face,
        b: &Boundary,
        rings: &Rings,
        welds: std::ops::Range<usize>,
        n: usize,
    ) -> Loops {
        let own = coarse_boundary(face, b);
        let mut at = vec![None; n];
        let mut coarse = vec![false; n];
        for (l, c) in rings.loops.iter().enumerate() {
            for (k, &v) in c.iter().enumerate() {
                at[v] = Some((l, k));
                coarse[v] = match rings.parity[l] {
                    Some(offset) => k % 2 == offset,
                    None => own[v],
                };
            }
        }
        Loops {
            cycles: rings.loops.clone(),
            at,
            coarse,
            welds,
        }
    }
}

/// Per loop, whether its even- or odd-numbered nodes are the coarse ones: those that put the
/// sharper vertices on coarse nodes (a vertex on a middle is split between two quads).
fn coarse_boundary(face: &Face, b: &Boundary) -> Vec<bool> {
    let mut coarse = vec![false; b.nodes.len()];
    for (lp, r) in b.loops.iter().zip(&b.ranges) {
        let angles = vertex_angles(face, lp);
        let verts: Vec<usize> = b
            .vertices
            .iter()
            .copied()
            .filter(|v| r.contains(v))
            .collect();
        let weight = |offset: usize| {
            verts
                .iter()
                .zip(&angles)
                .filter(|(&v, _)| (v - r.start) % 2 == offset)
                .map(|(_, a)| (a - 180.0).abs())
                .sum::<f64>()
        };
        let offset = if weight(1) > weight(0) { 1 } else { 0 };
        for k in r.clone() {
            coarse[k] = (k - r.start) % 2 == offset;
        }
    }
    coarse
}

/// The coarse vertex of each coarse boundary node and weld, and its triangles: a constrained
/// Delaunay triangulation refined to twice the size. Vertex `k` is fine node `fine[k]` (the
/// refinement's are new: `usize::MAX`), at `uv[k]`.
struct Coarse {
    uv: Vec<DVec2>,
    fine: Vec<usize>,
}

fn coarse_mesh(
    lp: &Loops,
    flat: &FlatMap,
    nodes: &[Node],
    fo: &FillOptions,
) -> std::result::Result<(Coarse, Vec<[usize; 3]>), String> {
    let mut fine: Vec<usize> = lp
        .cycles
        .iter()
        .flatten()
        .copied()
        .filter(|&k| lp.coarse[k])
        .collect();
    // the welds a ring took are loop nodes already
    fine.extend(lp.welds.clone().filter(|&w| lp.at[w].is_none()));
    let index: HashMap<usize, usize> = fine.iter().enumerate().map(|(c, &f)| (f, c)).collect();
    let mut constraints = vec![];
    for cycle in &lp.cycles {
        let ring: Vec<usize> = cycle.iter().copied().filter(|&k| lp.coarse[k]).collect();
        for j in 0..ring.len() {
            constraints.push([index[&ring[j]], index[&ring[(j + 1) % ring.len()]]]);
        }
    }
    let pts: Vec<Point2<f64>> = fine.iter().map(|&f| flat.to_2d(nodes[f].uv)).collect();
    let mut cdt = boundary_cdt(pts, constraints, "cannot fill")?;
    let big = 2.0 * fo.size;
    let target = 3f64.sqrt() / 4.0 * big * big;
    let budget = fo.max_nodes.saturating_sub(nodes.len()) / 8 + 16;
    let result = cdt.refine(
        RefinementParameters::new()
            .with_max_allowed_area(target)
            .with_angle_limit(AngleLimit::from_deg(28.0))
            .keep_constraint_edges()
            .exclude_outer_faces(true)
            .with_max_additional_vertices(budget),
    );
    let excluded: std::collections::HashSet<_> = result.excluded_faces.iter().copied().collect();
    let mut uv = Vec::with_capacity(cdt.num_vertices());
    let mut which = Vec::with_capacity(cdt.num_vertices());
    for v in cdt.vertices() {
        let i = v.fix().index();
        match fine.get(i) {
            Some(&f) => {
                uv.push(nodes[f].uv);
                which.push(f);
            }
            None => {
                uv.push(flat.to_uv(v.position()));
                which.push(usize::MAX);
            }
        }
    }
    let tris: Vec<[usize; 3]> = cdt
        .inner_faces()
        .filter(|f| !excluded.contains(&f.fix()))
        .map(|f| f.vertices().map(|v| v.fix().index()))
        .collect();
    if tris.is_empty() {
        return Err("the triangulation has no triangle inside the boundary".into());
    }
    Ok((Coarse { uv, fine: which }, tris))
}

/// A coarse node this close to straight (degrees) where the boundary passes it is no corner a
/// quad may take whole.
const FLAT_EAR_DEG: f64 = 150.0;

/// Whether coarse node `b`, between coarse nodes `p` and `n` along a loop, is where the loop
/// runs nearly straight: the angle at its fine node between the fine middles of its two
/// boundary edges over [`FLAT_EAR_DEG`] (a cell holding both edges gives its quad there two
/// boundary segments in line). False unless both edges are boundary edges.
fn flat_at(lp: &Loops, c: &Coarse, nodes: &[Node], p: usize, b: usize, n: usize) -> bool {
    let (Some(m1), Some(m2)) = (boundary_middle(lp, c, p, b), boundary_middle(lp, c, b, n)) else {
        return false;
    };
    let here = nodes[c.fine[b]].p;
    (nodes[m1].p - here)
        .angle_between(nodes[m2].p - here)
        .to_degrees()
        > FLAT_EAR_DEG
}

/// Each coarse triangle with two boundary edges meeting at a node where the boundary turns
/// less than [`FLAT_EAR_DEG`] from straight is flipped with the triangle across its third
/// edge, when the two make a convex quadrilateral: the node then has an inner edge.
fn flip_flat_ears(lp: &Loops, flat: &FlatMap, c: &Coarse, nodes: &[Node], tris: &mut [[usize; 3]]) {
    let at = |k: usize| {
        let p = flat.to_2d(c.uv[k]);
        DVec2::new(p.x, p.y)
    };
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    let key = |a: usize, b: usize| (a.min(b), a.max(b));
    let mut of_edge: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            of_edge
                .entry(key(tri[k], tri[(k + 1) % 3]))
                .or_default()
                .push(t);
        }
    }
    for t in 0..tris.len() {
        let tri = tris[t];
        // the ear's node: both its edges on the boundary, in line
        let Some(k) =
            (0..3).find(|&k| flat_at(lp, c, nodes, tri[(k + 2) % 3], tri[k], tri[(k + 1) % 3]))
        else {
            continue;
        };
        let (a, b, z) = (tri[(k + 2) % 3], tri[k], tri[(k + 1) % 3]);
        let Some(&u) = of_edge
            .get(&key(a, z))
            .and_then(|l| l.iter().find(|&&x| x != t))
        else {
            continue;
        };
        let Some(&d) = tris[u].iter().find(|&&x| x != a && x != z) else {
            continue;
        };
        // convex: a and z on either side of b–d
        if cross(at(b), at(d), at(a)) * cross(at(b), at(d), at(z)) >= 0.0 {
            continue;
        }
        let ccw = |x: [usize; 3]| {
            if cross(at(x[0]), at(x[1]), at(x[2])) > 0.0 {
                x
            } else {
                [x[0], x[2], x[1]]
            }
        };
        let (one, two) = (ccw([a, b, d]), ccw([b, z, d]));
        for (i, new) in [(t, one), (u, two)] {
            let old = tris[i];
            for k in 0..3 {
                if let Some(l) = of_edge.get_mut(&key(old[k], old[(k + 1) % 3])) {
                    l.retain(|&x| x != i);
                }
            }
            for k in 0..3 {
                of_edge
                    .entry(key(new[k], new[(k + 1) % 3]))
                    .or_default()
                    .push(i);
            }
            tris[i] = new;
        }
    }
}

/// Whether the coarse edge a–b is a boundary edge (two coarse nodes of one loop, one node
/// apart): its middle is that fine node.
fn boundary_middle(lp: &Loops, c: &Coarse, a: usize, z: usize) -> Option<usize> {
    let (la, ia) = lp.at.get(c.fine[a]).copied().flatten()?;
    let (lz, iz) = lp.at.get(c.fine[z]).copied().flatten()?;
    if la != lz {
        return None;
    }
    let n = lp.cycles[la].len();
    let mid = if (ia + 2) % n == iz {
        (ia + 1) % n
    } else if (iz + 2) % n == ia {
        (iz + 1) % n
    } else {
        return None;
    };
    let m = lp.cycles[la][mid];
    (!lp.coarse[m]).then_some(m)
}

/// Join triangle pairs across inner edges into quads, best first, where the quad scores at
/// least [`JOIN_SCORE`].
fn join_pairs(
    surf: &dyn FaceSurface,
    c: &Coarse,
    tris: &[[usize; 3]],
    lp: &Loops,
    nodes: &[Node],
) -> Vec<Cell> {
    let mut by_edge: HashMap<(usize, usize), Vec<(usize, usize)>> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, z) = (tri[k], tri[(k + 1) % 3]);
            by_edge
                .entry((a.min(z), a.max(z)))
                .or_default()
                .push((t, k));
        }
    }
    let p3 = |k: usize| surf.eval(c.uv[k]);
    let mut pairs: Vec<(f64, usize, usize, [usize; 4])> = vec![];
    for (&(a, z), uses) in &by_edge {
        if uses.len() != 2 || boundary_middle(lp, c, a, z).is_some() {
            continue;
        }
        let ((t1, k1), (t2, k2)) = (uses[0], uses[1]);
        // tri1 runs x → y → w1, tri2 y → x → w2: the quad x → w2 → y → w1
        let (x, y) = (tris[t1][k1], tris[t1][(k1 + 1) % 3]);
        let w1 = tris[t1][(k1 + 2) % 3];
        let w2 = tris[t2][(k2 + 2) % 3];
        let quad = [x, w2, y, w1];
        let pts = quad.map(p3);
        // no cell may hold a flat boundary node whole (its two boundary edges in line)
        let flat_corner =
            (0..4).any(|k| flat_at(lp, c, nodes, quad[(k + 3) % 4], quad[k], quad[(k + 1) % 4]));
        if flat_corner {
            continue;
        }
        let up = surf.normal(c.uv[x]) + surf.normal(c.uv[y]);
        let up = if (pts[2] - pts[0]).cross(pts[3] - pts[1]).dot(up) < 0.0 {
            -up
        } else {
            up
        };
        let s = score(&pts, up);
        if s >= JOIN_SCORE {
            pairs.push((s, t1, t2, quad));
        }
    }
    // best first; equal scores (a ring's like quads) in triangle order, not the hash map's,
    // so that a face fills the same way every run
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    // best first, then alternating paths from each triangle left alone: fewer triangles
    let mut mate = vec![usize::MAX; tris.len()];
    let mut quad_of: HashMap<(usize, usize), [usize; 4]> = HashMap::new();
    let mut adj: Vec<Vec<usize>> = vec![vec![]; tris.len()];
    for &(_, t1, t2, quad) in &pairs {
        quad_of.insert((t1.min(t2), t1.max(t2)), quad);
        adj[t1].push(t2);
        adj[t2].push(t1);
        if mate[t1] == usize::MAX && mate[t2] == usize::MAX {
            mate[t1] = t2;
            mate[t2] = t1;
        }
    }
    for t in 0..tris.len() {
        if mate[t] == usize::MAX {
            let mut seen = vec![false; tris.len()];
            augment(t, &adj, &mut mate, &mut seen, AUGMENT_DEPTH);
        }
    }
    let mut cells = vec![];
    for t in 0..tris.len() {
        let m = mate[t];
        if m == usize::MAX {
            cells.push(Cell::Tri(tris[t]));
        } else if t < m {
            cells.push(Cell::Quad(quad_of[&(t, m)]));
        }
    }
    cells
}

/// Longest alternating path tried from a triangle left alone.
const AUGMENT_DEPTH: usize = 12;

/// An alternating path from the lone triangle `t` to another lone one, within `depth` pairs:
/// when found, every pair along it is swapped, and neither end is alone any more.
fn augment(
    t: usize,
    adj: &[Vec<usize>],
    mate: &mut [usize],
    seen: &mut [bool],
    depth: usize,
) -> bool {
    if depth == 0 {
        return false;
    }
    seen[t] = true;
    for &u in &adj[t] {
        if seen[u] {
            continue;
        }
        seen[u] = true;
        let w = mate[u];
        if w == usize::MAX || (!seen[w] && augment(w, adj, mate, seen, depth - 1)) {
            mate[t] = u;
            mate[u] = t;
            return true;
        }
    }
    false
}

/// Split every cell at its edges' middles and its centre into quads: the fine mesh, with the
/// rings' quads `ring_quads`. Its first nodes are `nodes` (boundary, welds, rings); new ones
/// follow.
fn split_cells(
    face: &Face,
    flat: &FlatMap,
    c: &mut Coarse,
    cells: &[Cell],
    lp: &Loops,
    nodes: Vec<Node>,
    ring_quads: &[[usize; 4]],
) -> QuadMesh {
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let outward = if face.orientation { 1.0 } else { -1.0 };
    let mut mesh = QuadMesh::default();
    for n in &nodes {
        mesh.nodes.push(n.p);
        mesh.uv.push(n.uv);
        mesh.normals.push(surf.normal(n.uv) * outward);
    }
    let add = |mesh: &mut QuadMesh, uv: DVec2| {
        mesh.nodes.push(surf.eval(uv));
        mesh.uv.push(uv);
        mesh.normals.push(surf.normal(uv) * outward);
        mesh.nodes.len() - 1
    };
    // the refinement's vertices become nodes
    for k in 0..c.fine.len() {
        if c.fine[k] == usize::MAX {
            c.fine[k] = add(&mut mesh, c.uv[k]);
        }
    }
    let flat_of = |uv: DVec2| {
        let q = flat.to_2d(uv);
        DVec2::new(q.x, q.y)
    };
    let uv_of = |q: DVec2| flat.to_uv(Point2::new(q.x, q.y));
    let mut middles: HashMap<(usize, usize), usize> = HashMap::new();
    let mut middle = |mesh: &mut QuadMesh, a: usize, z: usize| {
        let key = (a.min(z), a.max(z));
        if let Some(&m) = middles.get(&key) {
            return m;
        }
        let m = match boundary_middle(lp, c, a, z) {
            Some(m) => m,
            None => add(mesh, uv_of(0.5 * (flat_of(c.uv[a]) + flat_of(c.uv[z])))),
        };
        middles.insert(key, m);
        m
    };
    for cell in cells {
        let corners: Vec<usize> = match cell {
            Cell::Quad(q) => q.to_vec(),
            Cell::Tri(t) => t.to_vec(),
        };
        let n = corners.len();
        let mids: Vec<usize> = (0..n)
            .map(|k| middle(&mut mesh, corners[k], corners[(k + 1) % n]))
            .collect();
        // the centre of the corners and the middles: a middle on a curved boundary (a hole's
        // arc bulging into the cell) draws it along, where the corners alone would not
        let centre = corners
            .iter()
            .map(|&k| flat_of(c.uv[k]))
            .chain(mids.iter().map(|&m| flat_of(mesh.uv[m])))
            .sum::<DVec2>()
            / (2 * n) as f64;
        let centre = add(&mut mesh, uv_of(centre));
        for k in 0..n {
            let q = [c.fine[corners[k]], mids[k], centre, mids[(k + n - 1) % n]];
            mesh.quads.push(q);
        }
    }
    mesh.quads.extend_from_slice(ring_quads);
    // counter-clockwise in the flat map; outward as the surface's normals say
    for q in &mut mesh.quads {
        let p = q.map(|i| mesh.nodes[i]);
        let up: DVec3 = q.iter().map(|&i| mesh.normals[i]).sum();
        if (p[2] - p[0]).cross(p[3] - p[1]).dot(up) < 0.0 {
            q.swap(1, 3);
        }
    }
    mesh
}
