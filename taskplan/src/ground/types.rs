//! PDDL types: the declared hierarchy, the objects of each type, and the per-parameter masks
//! that keep the grounder from binding a parameter to an object of the wrong type.

use super::compile::{Schema, Symbols};
use crate::pddl::Domain;
use std::collections::HashMap;
use std::rc::Rc;

/// The declared types, each with its direct parents; `object` is always declared.
pub(crate) struct TypeHierarchy {
    parents: HashMap<String, Vec<String>>,
}

impl TypeHierarchy {
    pub fn new(d: &Domain) -> TypeHierarchy {
        let mut parents: HashMap<String, Vec<String>> = HashMap::new();
        parents.entry("object".into()).or_default();
        for (t, ps) in &d.types {
            parents
                .entry(t.clone())
                .or_default()
                .extend(ps.iter().filter(|x| *x != t).cloned());
            for q in ps {
                parents.entry(q.clone()).or_default();
            }
        }
        TypeHierarchy { parents }
    }

    /// Whether `t` is a declared type (or `object`).
    pub fn is_declared(&self, t: &str) -> bool {
        self.parents.contains_key(t)
    }

    /// `t` and all its ancestors, nearest first, ending with `object`.
    pub fn ancestors(&self, t: &str) -> Vec<String> {
        let mut out = vec![t.to_string()];
        let mut i = 0;
        while i < out.len() {
            if let Some(ps) = self.parents.get(&out[i]) {
                for q in ps {
                    if !out.contains(q) {
                        out.push(q.clone());
                    }
                }
            }
            i += 1;
        }
        if !out.iter().any(|x| x == "object") {
            out.push("object".into());
        }
        out
    }

    /// The objects of every declared type (transitively), in object order, from each object's
    /// types (declared and inherited).
    pub fn objects_by_type(&self, object_types: &[Vec<String>]) -> HashMap<String, Rc<Vec<u32>>> {
        let mut type_objects: HashMap<String, Vec<u32>> = self
            .parents
            .keys()
            .map(|t| (t.clone(), Vec::new()))
            .collect();
        for (i, ts) in object_types.iter().enumerate() {
            for t in ts {
                type_objects.entry(t.clone()).or_default().push(i as u32);
            }
        }
        type_objects
            .into_iter()
            .map(|(k, v)| (k, Rc::new(v)))
            .collect()
    }
}

impl Symbols {
    /// Objects of a (possibly `either`) type.
    pub fn objects_of(&self, ty: &[String]) -> Option<Rc<Vec<u32>>> {
        if ty.len() == 1 {
            return self.type_objects.get(&ty[0]).cloned();
        }
        let mut v: Vec<u32> = Vec::new();
        for t in ty {
            v.extend(self.type_objects.get(t)?.iter());
        }
        v.sort_unstable();
        v.dedup();
        Some(Rc::new(v))
    }
}

/// For each parameter of `s`, whether object `o` (index) may be bound to it.
pub(crate) fn parameter_masks(s: &Schema, n_objects: usize) -> Vec<Vec<bool>> {
    s.params
        .iter()
        .map(|objs| {
            let mut m = vec![false; n_objects];
            for &o in objs.iter() {
                m[o as usize] = true;
            }
            m
        })
        .collect()
}
