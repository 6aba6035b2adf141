//! Reference cycles among a file's entities (docs/ARCHITECTURE.md, "STEP import"): truck-stepio
//! follows references without a bound, so the entities on a cycle are found before its table
//! is built and left out.

use ruststep::ast::{EntityInstance, Name, Parameter};
use std::collections::{HashMap, HashSet};

fn collect_refs(p: &Parameter, out: &mut Vec<u64>) {
    match p {
        Parameter::Ref(Name::Entity(id)) => out.push(*id),
        Parameter::List(v) => v.iter().for_each(|x| collect_refs(x, out)),
        Parameter::Typed { parameter, .. } => collect_refs(parameter, out),
        _ => {}
    }
}

/// Entities whose removal leaves no cycle of references (truck-stepio would recurse without
/// end on one): for every back edge of a depth-first search, the path it closes. Every cycle
/// has a back edge, and its tail is on that path. Iterative, so a long chain cannot overflow
/// the stack here either.
pub fn reference_cycles<'a>(entities: impl Iterator<Item = &'a EntityInstance>) -> HashSet<u64> {
    let mut refs: HashMap<u64, Vec<u64>> = HashMap::new();
    for inst in entities {
        let mut out = Vec::new();
        match inst {
            EntityInstance::Simple { record, .. } => collect_refs(&record.parameter, &mut out),
            EntityInstance::Complex { subsuper, .. } => {
                for r in &subsuper.0 {
                    collect_refs(&r.parameter, &mut out);
                }
            }
        }
        // an entity that refers to nothing closes no cycle
        if !out.is_empty() {
            refs.insert(crate::cad::stepscan::id_of(inst), out);
        }
    }
    let mut on_cycle = HashSet::new();
    // 0 = unseen, 1 = on the current path, 2 = done
    let mut state: HashMap<u64, u8> = HashMap::with_capacity(refs.len());
    let mut ids: Vec<u64> = refs.keys().copied().collect();
    ids.sort_unstable();
    for start in ids {
        if state.get(&start).copied().unwrap_or(0) != 0 {
            continue;
        }
        let mut stack: Vec<(u64, usize)> = vec![(start, 0)];
        state.insert(start, 1);
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            let children = refs.get(&node).map(|v| v.as_slice()).unwrap_or(&[]);
            if *next < children.len() {
                let c = children[*next];
                *next += 1;
                match state.get(&c).copied().unwrap_or(0) {
                    0 if refs.contains_key(&c) => {
                        state.insert(c, 1);
                        stack.push((c, 0));
                    }
                    1 => {
                        let from = stack.iter().rposition(|&(n, _)| n == c).unwrap_or(0);
                        on_cycle.extend(stack[from..].iter().map(|&(n, _)| n));
                    }
                    _ => {}
                }
            } else {
                state.insert(node, 2);
                stack.pop();
            }
        }
    }
    on_cycle
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_cycle_loses_an_entity_and_entities_off_cycles_stay() {
        let a = "#1=A(#2);\n#2=B(#3,#4);\n#3=C(#1);\n#4=D(#4);\n#5=E(#2);\n#6=F(#5);";
        let e = crate::cad::stepscan::prepare(&format!(
            "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n{a}\nENDSEC;\nEND-ISO-10303-21;\n"
        ))
        .unwrap()
        .entities;
        let mut on = reference_cycles(e.iter()).into_iter().collect::<Vec<_>>();
        on.sort_unstable();
        assert_eq!(on, [1, 2, 3, 4]);
    }
}
