//! Assemblies of parts (sheets) joined by spot welds: each weld goes to every part within
//! the weld tolerance, each part is meshed on its own with the weld on a node as on a single
//! shell (parts do not conform to each other), and per weld a connector joins the nodes of
//! consecutive sheets in stack order. docs/method.md, "Assemblies".

use crate::cad::welds::Weld;
use crate::error::{Error, Result};
use crate::geometry::model::Face;
use crate::mesh::{Connector, QuadMesh, WeldNode};
use crate::options::{MeshOptions, Method, Tolerances};
use crate::sheet::mesh_sheet;
use crate::shell::{nearest_nodes, weld_offsets, ShellMesh};
use glam::DVec3;

/// One part: its name (for decks and messages) and its faces.
pub struct Part<'a> {
    pub name: String,
    pub faces: Vec<&'a Face>,
}

/// Where a weld sits on one sheet: the part, the node (in the assembly's mesh), the point.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Joint {
    pub part: usize,
    /// 0-based node index; the JSON report gives the decks' 1-based id.
    #[serde(serialize_with = "crate::report::one_based")]
    pub node: usize,
    pub position: [f64; 3],
}

/// One weld of an assembly: the sheets it joins in stack order and the gaps between them.
#[derive(Clone, Debug, serde::Serialize)]
pub struct WeldJoin {
    pub id: String,
    pub joints: Vec<Joint>,
    /// Distance between consecutive joints' nodes (one per connector).
    pub gaps: Vec<f64>,
}

/// A meshed assembly.
#[derive(Debug)]
pub struct AssemblyMesh {
    /// Each part's shell mesh, in part order.
    pub parts: Vec<ShellMesh>,
    /// All parts in one mesh (nodes of part k after those of parts before it; blocks carry
    /// their part), with the connectors.
    pub mesh: QuadMesh,
    pub welds: Vec<WeldJoin>,
    /// "weld S3 joins only part A": welds that found one sheet (no connector).
    pub warnings: Vec<String>,
}

/// Mesh `parts` with `welds`, each weld on every part within the weld tolerance
/// (`opts.weld_tol`, default 0.5 × size), and a connector per weld and pair of consecutive
/// sheets, of the weld's own diameter (its file's) or else `diameter`. A weld on no part is an error (or skipped with `skip_bad_welds`).
pub fn mesh_assembly(
    parts: &[Part],
    welds: &[Weld],
    opts: &MeshOptions,
    diameter: f64,
) -> Result<AssemblyMesh> {
    let tol = Tolerances::for_size(opts.element_size(&[1.0, 1.0])?, opts).weld;
    let offsets: Vec<Vec<Option<f64>>> = parts
        .iter()
        .map(|p| weld_offsets(&p.faces, welds))
        .collect();
    let on_part = |k: usize, w: usize| offsets[k][w].is_some_and(|d| d <= tol);
    for (w, weld) in welds.iter().enumerate() {
        if !(0..parts.len()).any(|k| on_part(k, w)) && !opts.skip_bad_welds {
            let nearest = (0..parts.len())
                .filter_map(|k| offsets[k][w].map(|d| (k, d)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let what = match nearest {
                Some((k, d)) => format!(
                    "lies on no part within the weld tolerance {tol:.3}: the nearest is {} at {d:.3}",
                    parts[k].name
                ),
                None => format!("lies on no part within the weld tolerance {tol:.3}"),
            };
            return Err(Error::Weld {
                face: "the assembly".into(),
                weld: weld.id.clone(),
                what,
            });
        }
    }
    // the parts are meshed in parallel (a file of many small parts is as fast as one shell of
    // as many faces), then joined in part order
    let mine_of = |k: usize| -> Vec<Weld> {
        (0..welds.len())
            .filter(|&w| on_part(k, w))
            .map(|w| welds[w].clone())
            .collect()
    };
    let meshed: Vec<ShellMesh> = {
        use rayon::prelude::*;
        parts
            .par_iter()
            .enumerate()
            .map(
                |(k, part)| match mesh_sheet(&part.faces, &mine_of(k), opts) {
                    // a part none of whose faces meshed is that part's failure: the others are
                    // meshed and written, and the run ends non-zero naming it
                    Err(e @ (Error::Unmappable { .. } | Error::Internal { .. }))
                        if parts.len() > 1 =>
                    {
                        Ok(ShellMesh::unmeshed(&part.faces, e, opts))
                    }
                    r => r,
                },
            )
            .collect::<Result<_>>()?
    };
    let mut shells = Vec::with_capacity(parts.len());
    let mut mesh = QuadMesh::default();
    let mut joints: Vec<Vec<Joint>> = vec![vec![]; welds.len()];
    for ((k, part), shell) in parts.iter().enumerate().zip(meshed) {
        let mine = mine_of(k);
        let mut m = shell.mesh.clone();
        for b in &mut m.blocks {
            b.part = k;
        }
        let placed: Vec<WeldNode> = match opts.method {
            Method::Plain => nearest_nodes(&part.faces, &mine, &m.nodes),
            _ => m.welds.clone(),
        };
        let n0 = mesh.nodes.len();
        for wn in placed {
            if let Some(w) = welds.iter().position(|x| x.id == wn.id) {
                joints[w].push(Joint {
                    part: k,
                    node: wn.node + n0,
                    position: wn.position.to_array(),
                });
            }
        }
        mesh.append(m);
        shells.push(shell);
    }
    let mut out = vec![];
    let mut warnings = vec![];
    for (w, mut js) in joints.into_iter().enumerate() {
        let id = welds[w].id.clone();
        if js.len() == 1 {
            warnings.push(format!("weld {id} joins only {}", parts[js[0].part].name));
        }
        stack_order(&mut js, &mesh, welds[w].point);
        let mut gaps = vec![];
        for pair in js.windows(2) {
            let (a, b) = (pair[0].node, pair[1].node);
            gaps.push(mesh.nodes[a].distance(mesh.nodes[b]));
            mesh.connectors.push(Connector {
                id: id.clone(),
                a,
                b,
                diameter: welds[w].diameter.unwrap_or(diameter),
            });
        }
        out.push(WeldJoin {
            id,
            joints: js,
            gaps,
        });
    }
    Ok(AssemblyMesh {
        parts: shells,
        mesh,
        welds: out,
        warnings,
    })
}

/// The joints of one weld in stack order: along the first sheet's normal at its node.
fn stack_order(js: &mut [Joint], mesh: &QuadMesh, weld: DVec3) {
    let Some(first) = js.first() else {
        return;
    };
    let n = mesh.normals.get(first.node).copied().unwrap_or(DVec3::Z);
    js.sort_by(|a, b| {
        let h = |j: &Joint| (DVec3::from_array(j.position) - weld).dot(n);
        h(a).total_cmp(&h(b)).then(a.part.cmp(&b.part))
    });
}
