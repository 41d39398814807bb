//! The lattice nodes A* has seen (coordinates hashed without per-process random state) and
//! the open list's entries.
use std::cmp::Ordering;

use hashbrown::HashTable;

/// Deterministic hash of lattice coordinates (FxHash-style; no per-process random state).
pub(super) fn hash_coords(k: &[i32]) -> u64 {
    let mut h: u64 = 0;
    for &x in k {
        h = (h.rotate_left(5) ^ u64::from(x as u32)).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    h
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Validity {
    Unknown,
    Valid,
    Invalid,
}

/// The lattice nodes seen so far, by index; coordinates hashed into `table`.
pub(super) struct Graph {
    dim: usize,
    coords: Vec<i32>,
    pub(super) g: Vec<f64>,
    /// The heuristic, NaN until computed.
    pub(super) h: Vec<f64>,
    pub(super) parent: Vec<u32>,
    /// The edge from the parent has been checked (edges are checked lazily, on expansion).
    pub(super) verified: Vec<bool>,
    pub(super) closed: Vec<bool>,
    pub(super) validity: Vec<Validity>,
    table: HashTable<u32>,
}

impl Graph {
    pub(super) fn new(dim: usize) -> Self {
        Graph {
            dim,
            coords: Vec::new(),
            g: Vec::new(),
            h: Vec::new(),
            parent: Vec::new(),
            verified: Vec::new(),
            closed: Vec::new(),
            validity: Vec::new(),
            table: HashTable::new(),
        }
    }

    pub(super) fn coords(&self, i: u32) -> &[i32] {
        let i = i as usize * self.dim;
        &self.coords[i..i + self.dim]
    }

    pub(super) fn find(&self, k: &[i32]) -> Option<u32> {
        let dim = self.dim;
        let coords = &self.coords;
        self.table
            .find(hash_coords(k), |&i| {
                &coords[i as usize * dim..(i as usize + 1) * dim] == k
            })
            .copied()
    }

    pub(super) fn find_or_insert(&mut self, k: &[i32]) -> u32 {
        let dim = self.dim;
        let hash = hash_coords(k);
        let coords = &self.coords;
        let at = |i: u32| &coords[i as usize * dim..(i as usize + 1) * dim];
        if let Some(&i) = self.table.find(hash, |&i| at(i) == k) {
            return i;
        }
        let i = u32::try_from(self.g.len()).expect("fewer than 2^31 lattice nodes");
        self.coords.extend_from_slice(k);
        self.g.push(f64::INFINITY);
        self.h.push(f64::NAN);
        self.parent.push(u32::MAX);
        self.verified.push(false);
        self.closed.push(false);
        self.validity.push(Validity::Unknown);
        let coords = &self.coords;
        self.table.insert_unique(hash, i, |&j| {
            hash_coords(&coords[j as usize * dim..(j as usize + 1) * dim])
        });
        i
    }
}

/// An open-list entry; the heap pops the smallest `f`, then the largest `g`, then the
/// smallest id.
#[derive(Debug, Clone, Copy)]
pub(super) struct Entry {
    pub(super) f: f64,
    pub(super) g: f64,
    pub(super) id: u32,
}

/// Ids with this bit set are goal states (`id & !GOAL_BIT` indexes the goal list).
pub(super) const GOAL_BIT: u32 = 1 << 31;

impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f)
            .then(self.g.total_cmp(&o.g))
            .then(o.id.cmp(&self.id))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry {}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BinaryHeap;

    #[test]
    fn entries_pop_smallest_f_then_largest_g_then_first_id() {
        let mut h = BinaryHeap::new();
        h.push(Entry {
            f: 2.0,
            g: 0.0,
            id: 0,
        });
        h.push(Entry {
            f: 1.0,
            g: 0.5,
            id: 3,
        });
        h.push(Entry {
            f: 1.0,
            g: 0.7,
            id: 5,
        });
        h.push(Entry {
            f: 1.0,
            g: 0.7,
            id: 4,
        });
        let order: Vec<u32> = std::iter::from_fn(|| h.pop().map(|e| e.id)).collect();
        assert_eq!(order, vec![4, 5, 3, 0]);
    }

    #[test]
    fn coordinate_hash_is_fixed() {
        // No per-process random state: the same coordinates hash to the same value in every
        // run and on every machine. The values were computed by hand from the definition
        // (h = (rotl(h, 5) ^ x as u32) * 0x517cc1b727220a95 mod 2^64, from h = 0), so a
        // change of the function, or a random seed in it, fails here.
        assert_eq!(hash_coords(&[]), 0);
        assert_eq!(hash_coords(&[0]), 0);
        assert_eq!(hash_coords(&[1, -2, 3]), 0xd62f_c31a_3ade_49a2);
        assert_eq!(hash_coords(&[3, -2, 1]), 0xfa9f_1692_ed5b_0a95);
    }
}
