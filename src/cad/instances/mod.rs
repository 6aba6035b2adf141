//! STEP product structure → placed shells (docs/ARCHITECTURE.md, "STEP import": instances).
//!
//! truck-stepio reads each shell once, in its own coordinates. An assembly places a product's
//! shape representation in its parent's through a representation relationship with a
//! transformation (the `CONTEXT_DEPENDENT_SHAPE_REPRESENTATION` of a
//! `NEXT_ASSEMBLY_USAGE_OCCURRENCE`) or through a `MAPPED_ITEM`; the placements compose down
//! the tree, as OpenCASCADE composes them. Here the tree is walked from its roots and every
//! shell is listed once per path, with its placement and a name from its product.

mod reader;

pub(crate) use reader::axes;

use crate::cad::params::{args, reference, references, text};
use glam::DAffine3;
use reader::{clean, records, records_of, Reader};
use ruststep::ast::EntityInstance;
use std::collections::{HashMap, HashSet};

/// One placed shell: the shell entity, where it sits, and who it is.
#[derive(Clone, Debug)]
pub struct Instance {
    pub shell: u64,
    pub placement: DAffine3,
    /// The part's name, `product#k` (the k-th instance of that product), or None when the shell
    /// belongs to no product.
    pub name: Option<String>,
    /// Instance names from the root down (the root product first): `inspect` prints the tree.
    pub path: Vec<String>,
}

/// The instances, or None when the file places nothing (no transformation relationship and no
/// mapped item): then every shell is read once where it is, as before. Warnings name what was
/// left out (a cycle, a placement that cannot be read).
pub struct Placed {
    pub instances: Vec<Instance>,
    pub warnings: Vec<String>,
}

/// Deepest assembly nesting followed, and most instances listed: a file past either is corrupt
/// or adversarial, and the rest is left out with a warning.
const MAX_DEPTH: usize = 64;
const MAX_INSTANCES: usize = 100_000;

/// An edge of the tree: `child` placed in `parent` by `map`, named by its occurrence.
struct Link {
    parent: usize,
    child: usize,
    map: DAffine3,
    name: Option<String>,
}

/// Is `name` a shape representation (the kinds that hold a product's geometry)?
fn is_shape_rep(name: &str) -> bool {
    name.ends_with("SHAPE_REPRESENTATION") && name != "CONTEXT_DEPENDENT_SHAPE_REPRESENTATION"
}

/// Entities between a representation's items and its shells.
const SOLIDS: [&str; 7] = [
    "MANIFOLD_SOLID_BREP",
    "BREP_WITH_VOIDS",
    "FACETED_BREP",
    "SHELL_BASED_SURFACE_MODEL",
    "ORIENTED_CLOSED_SHELL",
    "ORIENTED_OPEN_SHELL",
    "SOLID_MODEL",
];

/// A file's shape representations, grouped where a relationship without a transformation
/// makes two of them one product's (Creo writes the solid in a second representation), and who
/// owns them.
struct Tree<'a> {
    r: Reader<'a>,
    /// Every entity id the tree reads, sorted.
    ids: Vec<u64>,
    reps: Vec<u64>,
    slot: HashMap<u64, usize>,
    /// The group of each representation (by slot), found once all groups are joined.
    group: Vec<usize>,
    /// The product definition owning each representation (SHAPE_DEFINITION_REPRESENTATION),
    /// and the representations of each product definition.
    owner: HashMap<u64, u64>,
    pd_reps: HashMap<u64, Vec<u64>>,
}

/// A relationship with a transformation: its id, its two representations' slots, the map.
type Placing = (u64, usize, usize, DAffine3);

impl<'a> Tree<'a> {
    /// The representations and their groups; the relationships that place one in another.
    fn new(r: Reader<'a>, warnings: &mut Vec<String>) -> (Tree<'a>, Vec<Placing>) {
        let mut ids: Vec<u64> = r.rec.keys().copied().collect();
        ids.sort_unstable();
        let reps: Vec<u64> = ids
            .iter()
            .copied()
            .filter(|&id| r.rec[&id].iter().any(|x| is_shape_rep(&x.name)))
            .collect();
        let slot: HashMap<u64, usize> = reps.iter().enumerate().map(|(k, &id)| (id, k)).collect();
        let mut uf = crate::util::unionfind::UnionFind::new(reps.len());
        let mut placing = vec![];
        for &id in &ids {
            let rel = r
                .args_of(id, "REPRESENTATION_RELATIONSHIP")
                .filter(|a| a.len() >= 4)
                .or_else(|| r.args_of(id, "SHAPE_REPRESENTATION_RELATIONSHIP"))
                .filter(|a| a.len() >= 4);
            let Some(a) = rel else { continue };
            let (Some(&s1), Some(&s2)) = (
                reference(a.get(2)).and_then(|x| slot.get(&x)),
                reference(a.get(3)).and_then(|x| slot.get(&x)),
            ) else {
                continue;
            };
            match r.get(id, "REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION") {
                None => uf.union(s1, s2, false),
                Some(t) => match reference(args(t).first()).and_then(|op| r.transformation(op)) {
                    Some(map) => {
                        let op = reference(args(t).first());
                        let map = if op.is_some_and(|op| r.items_swapped(op, reps[s1], reps[s2])) {
                            map.inverse()
                        } else {
                            map
                        };
                        placing.push((id, s1, s2, map))
                    }
                    None => warnings.push(format!(
                        "the placement of relationship #{id} could not be read: its shape is left where it is"
                    )),
                },
            }
        }
        let group = (0..reps.len()).map(|s| uf.find(s).0).collect();
        let mut owner: HashMap<u64, u64> = HashMap::new();
        let mut pd_reps: HashMap<u64, Vec<u64>> = HashMap::new();
        for &id in &ids {
            let Some(a) = r.args_of(id, "SHAPE_DEFINITION_REPRESENTATION") else {
                continue;
            };
            let pd = r
                .definition(reference(a.first()))
                .filter(|&pd| r.get(pd, "PRODUCT_DEFINITION").is_some());
            if let (Some(pd), Some(rep)) = (pd, reference(a.get(1))) {
                owner.entry(rep).or_insert(pd);
                pd_reps.entry(pd).or_default().push(rep);
            }
        }
        let tree = Tree {
            r,
            ids,
            reps,
            slot,
            group,
            owner,
            pd_reps,
        };
        (tree, placing)
    }

    fn group_of(&self, rep: u64) -> Option<usize> {
        self.slot.get(&rep).map(|&s| self.group[s])
    }

    /// Does product definition `pd` own a representation of group `g`?
    fn owns(&self, pd: u64, g: usize) -> bool {
        self.pd_reps
            .get(&pd)
            .is_some_and(|v| v.iter().any(|&x| self.group_of(x) == Some(g)))
    }

    /// Each placing relationship as a link from parent to child, named by its occurrence
    /// (through the context-dependent representation that names it).
    fn occurrence_links(&self, placing: Vec<Placing>) -> Vec<Link> {
        let r = &self.r;
        let mut occurrence: HashMap<u64, u64> = HashMap::new();
        for &id in &self.ids {
            if let Some(a) = r.args_of(id, "CONTEXT_DEPENDENT_SHAPE_REPRESENTATION") {
                if let (Some(rr), Some(n)) =
                    (reference(a.first()), r.definition(reference(a.get(1))))
                {
                    occurrence.insert(rr, n);
                }
            }
        }
        placing
            .into_iter()
            .map(|(id, s1, s2, map)| {
                let occ = occurrence
                    .get(&id)
                    .and_then(|&n| r.args_of(n, "NEXT_ASSEMBLY_USAGE_OCCURRENCE"));
                let child_pd = occ.and_then(|a| reference(a.get(4)));
                let (g1, g2) = (self.group[s1], self.group[s2]);
                // the first representation is the child's, unless the occurrence's child owns
                // the second
                let reversed = child_pd.is_some_and(|pd| self.owns(pd, g2) && !self.owns(pd, g1));
                // the occurrence's name, else its product's, else its id
                let name = occ
                    .and_then(|a| text(a.get(1)))
                    .map(clean)
                    .or_else(|| child_pd.and_then(|pd| r.product_name(pd)))
                    .or_else(|| occ.and_then(|a| text(a.first())).map(clean));
                let (parent, child, map) = if reversed {
                    (g1, g2, map.inverse())
                } else {
                    (g2, g1, map)
                };
                Link {
                    parent,
                    child,
                    map,
                    name,
                }
            })
            .collect()
    }

    /// Each group's shells (once each), and its mapped items as links.
    fn contents(
        &self,
        shells: &[u64],
        links: &mut Vec<Link>,
        warnings: &mut Vec<String>,
    ) -> HashMap<usize, Vec<u64>> {
        let r = &self.r;
        let shell_set: HashSet<u64> = shells.iter().copied().collect();
        let mut out: HashMap<usize, Vec<u64>> = HashMap::new();
        for (s, &rep) in self.reps.iter().enumerate() {
            let g = self.group[s];
            for item in r.items(rep) {
                let Some(a) = r.args_of(item, "MAPPED_ITEM") else {
                    collect_shells(r, item, &shell_set, out.entry(g).or_default(), 0);
                    continue;
                };
                let mapped = reference(a.get(1))
                    .and_then(|m| r.args_of(m, "REPRESENTATION_MAP"))
                    .and_then(|m| {
                        let origin = r.frame(reference(m.first())?)?;
                        let target = r.frame(reference(a.get(2))?)?;
                        Some((
                            self.group_of(reference(m.get(1))?)?,
                            target * origin.inverse(),
                        ))
                    });
                match mapped {
                    Some((child, map)) => links.push(Link {
                        parent: g,
                        child,
                        map,
                        name: text(a.first()).map(clean),
                    }),
                    None => warnings.push(format!(
                        "mapped item #{item} could not be read: its shape is left out"
                    )),
                }
            }
        }
        for v in out.values_mut() {
            let mut seen = HashSet::new();
            v.retain(|s| seen.insert(*s));
        }
        out
    }

    /// The product behind each group.
    fn products(&self) -> HashMap<usize, String> {
        let mut out = HashMap::new();
        for (s, &rep) in self.reps.iter().enumerate() {
            if let Some(name) = self.owner.get(&rep).and_then(|&pd| self.r.product_name(pd)) {
                out.entry(self.group[s]).or_insert(name);
            }
        }
        out
    }

    /// The roots: the products no occurrence uses (a representation of a shape aspect, or of
    /// nothing, holds geometry some product has already); without products, whatever
    /// representation nothing places. Each group once, in entity order.
    fn roots(&self, links: &[Link]) -> Vec<usize> {
        let used: HashSet<u64> = self
            .ids
            .iter()
            .filter_map(|&id| self.r.args_of(id, "NEXT_ASSEMBLY_USAGE_OCCURRENCE"))
            .filter_map(|a| reference(a.get(4)))
            .collect();
        let mut roots: Vec<usize> = self
            .reps
            .iter()
            .enumerate()
            .filter(|(_, rep)| self.owner.get(rep).is_some_and(|pd| !used.contains(pd)))
            .map(|(s, _)| self.group[s])
            .collect();
        if roots.is_empty() {
            let children: HashSet<usize> = links.iter().map(|l| l.child).collect();
            roots = self
                .group
                .iter()
                .copied()
                .filter(|g| !children.contains(g))
                .collect();
        }
        let mut seen = HashSet::new();
        roots.retain(|g| seen.insert(*g));
        roots
    }
}

/// The placed shells of a file whose entities are `entities` and whose shells are `shells`.
pub fn instances<'a>(
    entities: impl Iterator<Item = &'a EntityInstance> + Clone,
    shells: &[u64],
) -> Option<Placed> {
    let placing = entities.clone().map(records_of).any(|(_, rs)| {
        rs.iter().any(|r| {
            r.name == "REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION" || r.name == "MAPPED_ITEM"
        })
    });
    if !placing {
        return None;
    }
    let mut warnings = vec![];
    let (tree, placing) = Tree::new(
        Reader {
            rec: records(entities),
        },
        &mut warnings,
    );
    let mut links = tree.occurrence_links(placing);
    let group_shells = tree.contents(shells, &mut links, &mut warnings);
    let product = tree.products();
    let walk = Walk {
        links: &links,
        shells: &group_shells,
        product: &product,
        visits: Default::default(),
    };
    let mut out = vec![];
    for g in tree.roots(&links) {
        let root_name = product
            .get(&g)
            .cloned()
            .unwrap_or_else(|| "assembly".into());
        walk.visit(
            g,
            DAffine3::IDENTITY,
            &mut vec![root_name],
            &mut vec![g],
            &mut out,
            &mut warnings,
        );
    }
    once_per_place(&mut out, &mut warnings);
    // a representation no product reaches holds a feature's or a construction's geometry (a
    // SHAPE_ASPECT's explicit geometry): left out, as OpenCASCADE leaves it
    let held: HashSet<u64> = group_shells.values().flatten().copied().collect();
    let reached: HashSet<u64> = out.iter().map(|f| f.0).collect();
    let mut unreached: Vec<u64> = held.difference(&reached).copied().collect();
    if !unreached.is_empty() {
        unreached.sort_unstable();
        let shown: Vec<String> = unreached.iter().take(8).map(|s| format!("#{s}")).collect();
        warnings.push(format!(
            "shell{} {}{} in a representation no product's shape reaches (a feature's or a construction's geometry): left out",
            if unreached.len() == 1 { "" } else { "s" },
            shown.join(", "),
            if unreached.len() > 8 { ", ..." } else { "" }
        ));
    }
    let loose: Vec<u64> = shells
        .iter()
        .copied()
        .filter(|s| !held.contains(s))
        .collect();
    Some(Placed {
        instances: numbered(out, &loose),
        warnings,
    })
}

/// A shell reached again at the same placement (one shell the item of several products'
/// representations, all at rest) is one shape, as OpenCASCADE reads it: kept once, the first
/// time, so that its faces are not meshed on top of each other.
fn once_per_place(found: &mut Vec<Found>, warnings: &mut Vec<String>) {
    // the map's entries on a grid of 1e-9 (rotation) and 1e-6 model units (translation)
    let key = |(shell, m, ..): &Found| {
        let r = m.matrix3.to_cols_array().map(|x| (x * 1e9).round() as i64);
        let t = m.translation.to_array().map(|x| (x * 1e6).round() as i64);
        (*shell, r, t)
    };
    let mut seen = std::collections::HashSet::new();
    let mut again: std::collections::BTreeMap<u64, usize> = Default::default();
    found.retain(|f| {
        let first = seen.insert(key(f));
        if !first {
            *again.entry(f.0).or_default() += 1;
        }
        first
    });
    for (shell, n) in again {
        warnings.push(format!(
            "shell #{shell} is placed {n} more time{} where it already is (the item of several products' representations): read once",
            if n == 1 { "" } else { "s" }
        ));
    }
}

/// Each product's instances numbered `product#k` (the shells of one instance, a solid's voids
/// or a part of several bodies, share its number); `loose` shells (in no representation) are
/// kept where they are, unnamed.
fn numbered(found: Vec<Found>, loose: &[u64]) -> Vec<Instance> {
    let mut count: HashMap<String, usize> = HashMap::new();
    let mut number: HashMap<usize, usize> = HashMap::new();
    let mut instances: Vec<Instance> = found
        .into_iter()
        .map(|(shell, placement, product, path, visit)| {
            let name = product.map(|p| {
                let k = *number.entry(visit).or_insert_with(|| {
                    let k = count.entry(p.clone()).or_insert(0);
                    *k += 1;
                    *k
                });
                format!("{p}#{k}")
            });
            Instance {
                shell,
                placement,
                name,
                path,
            }
        })
        .collect();
    let reached: HashSet<u64> = instances.iter().map(|i| i.shell).collect();
    for &s in loose {
        if !reached.contains(&s) {
            instances.push(Instance {
                shell: s,
                placement: DAffine3::IDENTITY,
                name: None,
                path: vec![],
            });
        }
    }
    instances
}

/// Follow a representation item down to the shells it is made of.
fn collect_shells(r: &Reader, id: u64, shells: &HashSet<u64>, out: &mut Vec<u64>, depth: usize) {
    if shells.contains(&id) {
        out.push(id);
        return;
    }
    if depth > 4 || !r.name_of(id).is_some_and(|n| SOLIDS.contains(&n)) {
        return;
    }
    for p in args(&r.rec[&id][0]) {
        for x in references(Some(p)) {
            collect_shells(r, x, shells, out, depth + 1);
        }
    }
}

struct Walk<'w> {
    links: &'w [Link],
    shells: &'w HashMap<usize, Vec<u64>>,
    product: &'w HashMap<usize, String>,
    /// Instances visited so far: each visit is one instance, whatever shells it holds.
    visits: std::cell::Cell<usize>,
}

/// A placed shell: the shell, its placement, its product, its path, and the instance
/// (the visit) it belongs to.
type Found = (u64, DAffine3, Option<String>, Vec<String>, usize);

impl Walk<'_> {
    fn visit(
        &self,
        g: usize,
        at: DAffine3,
        path: &mut Vec<String>,
        stack: &mut Vec<usize>,
        out: &mut Vec<Found>,
        warnings: &mut Vec<String>,
    ) {
        let visit = self.visits.get();
        self.visits.set(visit + 1);
        for &s in self.shells.get(&g).map(|v| v.as_slice()).unwrap_or(&[]) {
            if out.len() >= MAX_INSTANCES {
                warnings.push(format!(
                    "the assembly expands to over {MAX_INSTANCES} placed shells: the rest is left out"
                ));
                return;
            }
            out.push((s, at, self.product.get(&g).cloned(), path.clone(), visit));
        }
        for l in self.links.iter().filter(|l| l.parent == g) {
            if stack.contains(&l.child) || stack.len() >= MAX_DEPTH {
                warnings.push(format!(
                    "the assembly tree under {} refers back to itself or nests over {MAX_DEPTH} deep: that branch is left out",
                    path.join("/")
                ));
                continue;
            }
            let name = l
                .name
                .clone()
                .or_else(|| self.product.get(&l.child).cloned())
                .unwrap_or_else(|| "instance".into());
            path.push(name);
            stack.push(l.child);
            self.visit(l.child, at * l.map, path, stack, out, warnings);
            stack.pop();
            path.pop();
            if out.len() >= MAX_INSTANCES {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Products `a` and `b` whose representations both hold shell #1 at rest (as the CAx-IF
    /// trj7_c2 and trj6_c1 files write one surface model for several products), a hole
    /// feature's explicit geometry (shell #34, in a representation of a SHAPE_ASPECT), a shell
    /// in no representation (#40), and a mapped item that places nothing.
    const TREE: &str = "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n\
        #1=OPEN_SHELL('',());\n#2=SHELL_BASED_SURFACE_MODEL('',(#1));\n\
        #10=PRODUCT('a','a','',());\n#11=PRODUCT_DEFINITION_FORMATION('','',#10);\n\
        #12=PRODUCT_DEFINITION('','',#11,$);\n#13=PRODUCT_DEFINITION_SHAPE('','',#12);\n\
        #14=SHAPE_REPRESENTATION('',(#2),$);\n#15=SHAPE_DEFINITION_REPRESENTATION(#13,#14);\n\
        #20=PRODUCT('b','b','',());\n#21=PRODUCT_DEFINITION_FORMATION('','',#20);\n\
        #22=PRODUCT_DEFINITION('','',#21,$);\n#23=PRODUCT_DEFINITION_SHAPE('','',#22);\n\
        #24=SHAPE_REPRESENTATION('',(#2),$);\n#25=SHAPE_DEFINITION_REPRESENTATION(#23,#24);\n\
        #30=SHAPE_ASPECT('hole','',#13,.T.);\n#31=PRODUCT_DEFINITION_SHAPE('','',#30);\n\
        #32=SHAPE_REPRESENTATION('explicit geometry',(#33),$);\n\
        #33=MANIFOLD_SOLID_BREP('',#34);\n#34=CLOSED_SHELL('',());\n\
        #35=SHAPE_DEFINITION_REPRESENTATION(#31,#32);\n\
        #40=OPEN_SHELL('',());\n\
        #50=REPRESENTATION_MAP(#51,#24);\n#51=AXIS2_PLACEMENT_3D('',#52,$,$);\n\
        #52=CARTESIAN_POINT('',(0.,0.,0.));\n#53=MAPPED_ITEM('',#50,#51);\n\
        ENDSEC;\nEND-ISO-10303-21;\n";

    #[test]
    fn a_shell_is_placed_once_where_it_is_and_a_features_geometry_stays_out() {
        let e = crate::cad::stepscan::prepare(TREE).unwrap().entities;
        let placed = instances(e.iter(), &[1, 34, 40]).unwrap();
        let shells: Vec<u64> = placed.instances.iter().map(|i| i.shell).collect();
        assert_eq!(shells, [1, 40], "{:?}", placed.warnings);
        assert_eq!(placed.instances[0].name.as_deref(), Some("a#1"));
        assert!(placed.instances[1].name.is_none());
        let said = placed.warnings.join("\n");
        assert!(
            said.contains("shell #1 is placed 1 more time where it already is"),
            "{said}"
        );
        assert!(
            said.contains("shell #34 in a representation no product's shape reaches"),
            "{said}"
        );
    }
}
