//! STEP product structure → placed shells (docs/ARCHITECTURE.md, "STEP import": instances).
//!
//! truck-stepio reads each shell once, in its own coordinates. An assembly places a product's
//! shape representation in its parent's through a representation relationship with a
//! transformation (the `CONTEXT_DEPENDENT_SHAPE_REPRESENTATION` of a
//! `NEXT_ASSEMBLY_USAGE_OCCURRENCE`) or through a `MAPPED_ITEM`; the placements compose down
//! the tree, as OpenCASCADE composes them. Here the tree is walked from its roots and every
//! shell is listed once per path, with its placement and a name from its product.

use crate::cad::params::{args, real, reference, references, text};
use glam::{DAffine3, DMat3, DVec3};
use ruststep::ast::{EntityInstance, Parameter, Record};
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

/// How OpenCASCADE names a product it made up for an unnamed shape (a compound's member):
/// such a part keeps the file's own part naming.
const UNNAMED: &str = "Open CASCADE STEP translator";

type Records<'a> = HashMap<u64, &'a [Record]>;

/// Is an entity of these records one the product tree is read from (its shape representations,
/// relationships, products, placements and solids)? Points and directions are taken later, only
/// those the placements use: a B-spline file's million points stay out.
fn wanted(records: &[Record]) -> bool {
    records.iter().any(|r| {
        let n = r.name.as_str();
        is_shape_rep(n)
            || n.contains("RELATIONSHIP")
            || n.starts_with("PRODUCT")
            || SOLIDS.contains(&n)
            || matches!(
                n,
                "SHAPE_DEFINITION_REPRESENTATION"
                    | "CONTEXT_DEPENDENT_SHAPE_REPRESENTATION"
                    | "NEXT_ASSEMBLY_USAGE_OCCURRENCE"
                    | "MAPPED_ITEM"
                    | "REPRESENTATION_MAP"
                    | "REPRESENTATION"
                    | "ITEM_DEFINED_TRANSFORMATION"
                    | "AXIS2_PLACEMENT_3D"
                    | "CARTESIAN_TRANSFORMATION_OPERATOR"
                    | "CARTESIAN_TRANSFORMATION_OPERATOR_3D"
            )
    })
}

fn records_of(e: &EntityInstance) -> (u64, &[Record]) {
    match e {
        EntityInstance::Simple { id, record } => (*id, std::slice::from_ref(record)),
        EntityInstance::Complex { id, subsuper } => (*id, &subsuper.0),
    }
}

/// The entities the tree needs: first the wanted kinds, then the points and directions their
/// placements refer to.
fn records<'a>(entities: impl Iterator<Item = &'a EntityInstance> + Clone) -> Records<'a> {
    let mut out: Records = entities
        .clone()
        .map(records_of)
        .filter(|(_, r)| wanted(r))
        .collect();
    let mut refs: HashSet<u64> = HashSet::new();
    for r in out.values().flat_map(|r| r.iter()) {
        if r.name == "AXIS2_PLACEMENT_3D" || r.name.starts_with("CARTESIAN_TRANSFORMATION") {
            for p in args(r) {
                refs.extend(references(Some(p)));
            }
        }
    }
    out.extend(entities.map(records_of).filter(|(id, _)| refs.contains(id)));
    out
}

struct Reader<'a> {
    rec: Records<'a>,
}

impl<'a> Reader<'a> {
    /// The record `name` of entity `id` (a simple entity's only record, or one of a complex's);
    /// a subtype that only adds attributes after its supertype's counts as it (I-DEAS writes
    /// PRODUCT_DEFINITION_WITH_ASSOCIATED_DOCUMENTS for every product definition).
    fn get(&self, id: u64, name: &str) -> Option<&'a Record> {
        let is = |r: &&Record| {
            r.name == name
                || (name == "PRODUCT_DEFINITION"
                    && r.name == "PRODUCT_DEFINITION_WITH_ASSOCIATED_DOCUMENTS")
        };
        self.rec.get(&id)?.iter().find(is)
    }
    fn args_of(&self, id: u64, name: &str) -> Option<&'a [Parameter]> {
        self.get(id, name).map(args)
    }
    fn name_of(&self, id: u64) -> Option<&'a str> {
        let r = self.rec.get(&id)?;
        (r.len() == 1).then(|| r[0].name.as_str())
    }
    fn triple(&self, id: Option<u64>, name: &str) -> Option<DVec3> {
        let a = self.args_of(id?, name)?;
        match a.get(1)? {
            Parameter::List(v) => {
                let c: Vec<f64> = v.iter().filter_map(|x| real(Some(x))).collect();
                (c.len() == 3 && c.iter().all(|x| x.is_finite()))
                    .then(|| DVec3::new(c[0], c[1], c[2]))
            }
            _ => None,
        }
    }
    fn direction(&self, id: Option<u64>) -> Option<DVec3> {
        self.triple(id, "DIRECTION").and_then(|d| d.try_normalize())
    }

    /// The local → parent map of a placement: AXIS2_PLACEMENT_3D (or a
    /// CARTESIAN_TRANSFORMATION_OPERATOR_3D, with its scale).
    fn frame(&self, id: u64) -> Option<DAffine3> {
        if let Some(a) = self.args_of(id, "AXIS2_PLACEMENT_3D") {
            let origin = self.triple(reference(a.get(1)), "CARTESIAN_POINT")?;
            let z = match reference(a.get(2)) {
                Some(d) => self.direction(Some(d))?,
                None => DVec3::Z,
            };
            let x = match reference(a.get(3)) {
                Some(d) => self.direction(Some(d))?,
                None => DVec3::X,
            };
            return Some(DAffine3::from_mat3_translation(axes(z, x)?, origin));
        }
        let r = self.rec.get(&id)?.iter().find(|r| {
            r.name == "CARTESIAN_TRANSFORMATION_OPERATOR_3D"
                || r.name == "CARTESIAN_TRANSFORMATION_OPERATOR"
        })?;
        // name, description (strings), then axis1, axis2, local_origin, scale, axis3
        let a: Vec<&Parameter> = args(r)
            .iter()
            .skip_while(|p| matches!(p, Parameter::String(_)))
            .collect();
        let dir = |k: usize, or: DVec3| match reference(a.get(k).copied()) {
            Some(d) => self.direction(Some(d)),
            None => Some(or),
        };
        let (x, z) = (dir(0, DVec3::X)?, dir(4, DVec3::Z)?);
        let origin = self.triple(reference(a.get(2).copied()), "CARTESIAN_POINT")?;
        let scale = real(a.get(3).copied()).unwrap_or(1.0);
        if !(scale.is_finite() && scale > 0.0) {
            return None;
        }
        Some(DAffine3::from_mat3_translation(axes(z, x)? * scale, origin))
    }

    /// The map of a transformation operator, from its first representation into its second.
    fn transformation(&self, id: u64) -> Option<DAffine3> {
        if let Some(a) = self.args_of(id, "ITEM_DEFINED_TRANSFORMATION") {
            let from = self.frame(reference(a.get(2))?)?;
            let to = self.frame(reference(a.get(3))?)?;
            return Some(to * from.inverse());
        }
        self.frame(id)
    }

    /// What a PRODUCT_DEFINITION_SHAPE is the shape of (a product definition or an occurrence).
    fn definition(&self, pds: Option<u64>) -> Option<u64> {
        reference(self.args_of(pds?, "PRODUCT_DEFINITION_SHAPE")?.get(2))
    }

    /// An ITEM_DEFINED_TRANSFORMATION `op` whose first item is an item of `rep2` and whose
    /// second is one of `rep1` (the relationship's representations the other way round from
    /// its items, as some exporters write): its map then takes `rep2` into `rep1`. OpenCASCADE
    /// goes by which representation holds each item, not by their order.
    fn items_swapped(&self, op: u64, rep1: u64, rep2: u64) -> bool {
        let Some(a) = self.args_of(op, "ITEM_DEFINED_TRANSFORMATION") else {
            return false;
        };
        let (Some(i1), Some(i2)) = (reference(a.get(2)), reference(a.get(3))) else {
            return false;
        };
        let (in1, in2) = (self.items(rep1), self.items(rep2));
        in2.contains(&i1) && in1.contains(&i2) && !(in1.contains(&i1) && in2.contains(&i2))
    }

    /// A representation's items.
    fn items(&self, id: u64) -> Vec<u64> {
        let rec = &self.rec[&id];
        let rep = rec
            .iter()
            .find(|x| x.name == "REPRESENTATION")
            .or_else(|| rec.iter().find(|x| is_shape_rep(&x.name)));
        rep.map(|x| references(args(x).get(1))).unwrap_or_default()
    }

    /// The product's name behind a PRODUCT_DEFINITION (through its formation).
    fn product_name(&self, pd: u64) -> Option<String> {
        let pdf = reference(self.args_of(pd, "PRODUCT_DEFINITION")?.get(2))?;
        let r = self.rec.get(&pdf)?.first()?;
        let product = reference(args(r).get(2))?;
        let a = self.args_of(product, "PRODUCT")?;
        text(a.get(1))
            .or(text(a.first()))
            .filter(|n| !n.starts_with(UNNAMED))
            .map(clean)
    }
}

/// Names as decks take them: letters, digits, `_`, `-` and `.`, the rest `_`.
fn clean(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "_-.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A right-handed frame from its z axis and a reference direction for x (ISO 10303-42
/// build_axes: x is the reference made normal to z).
pub(crate) fn axes(z: DVec3, x_ref: DVec3) -> Option<DMat3> {
    let mut x = x_ref - z * x_ref.dot(z);
    if x.length() < 1e-9 {
        x = z.any_orthonormal_vector();
    }
    let x = x.try_normalize()?;
    Some(DMat3::from_cols(x, z.cross(x), z))
}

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
    Some(Placed {
        instances: numbered(out, shells),
        warnings,
    })
}

/// Each product's instances numbered `product#k` (the shells of one instance, a solid's voids
/// or a part of several bodies, share its number); shells no representation reaches are kept
/// where they are, unnamed.
fn numbered(found: Vec<Found>, shells: &[u64]) -> Vec<Instance> {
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
    for &s in shells {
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
