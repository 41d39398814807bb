//! Scheme 2 of the thesis: jobs (for the SSG, [`Delivery`](crate::Delivery)s) whose arm sets are
//! disjoint can run at the same time.

use std::collections::BTreeSet;

/// Groups jobs into rounds such that the arm sets of the jobs within a round are pairwise
/// disjoint: greedy first fit in the order given (job `i` joins the first round none of whose
/// arms it uses). Returns job indices per round.
///
/// ```
/// use std::collections::BTreeSet;
/// let sets: Vec<BTreeSet<u32>> = vec![[1, 2].into(), [3, 4].into(), [2, 3].into()];
/// assert_eq!(ssg::algo::disjoint_rounds(&sets), vec![vec![0, 1], vec![2]]);
/// ```
pub fn disjoint_rounds<T: Ord + Clone>(arm_sets: &[BTreeSet<T>]) -> Vec<Vec<usize>> {
    let mut rounds: Vec<(BTreeSet<T>, Vec<usize>)> = Vec::new();
    for (i, set) in arm_sets.iter().enumerate() {
        match rounds.iter_mut().find(|(used, _)| used.is_disjoint(set)) {
            Some((used, jobs)) => {
                used.extend(set.iter().cloned());
                jobs.push(i);
            }
            None => rounds.push((set.clone(), vec![i])),
        }
    }
    rounds.into_iter().map(|(_, t)| t).collect()
}
