//! Fast Downward's alternation open list with boosting, shared by eager and lazy best-first
//! search: a main queue and, with preferred operators, a second queue holding only the entries
//! reached by preferred operators. The queue with the lowest priority counter is popped next
//! (ties go to the main queue) and its counter grows by one per pop; each progress (a new best
//! heuristic value, reported by [`AlternatingOpen::boost`]) lowers the preferred queue's counter
//! by [`BOOST`], so it is used for about that many pops in a row.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Priority boost of the preferred queue on progress (Fast Downward's default).
pub(crate) const BOOST: i64 = 1000;

/// Two min-queues alternated as described in the module docs.
#[derive(Debug, Clone)]
pub(crate) struct AlternatingOpen<E: Ord> {
    queues: [BinaryHeap<Reverse<E>>; 2],
    prio: [i64; 2],
    preferred: bool,
}

impl<E: Ord + Clone> AlternatingOpen<E> {
    /// Empty queues; without `preferred` only the main queue is used.
    pub fn new(preferred: bool) -> Self {
        AlternatingOpen {
            queues: [BinaryHeap::new(), BinaryHeap::new()],
            prio: [0; 2],
            preferred,
        }
    }

    /// Pushes `e` to the main queue, and to the preferred queue too when it was reached by a
    /// preferred operator.
    pub fn push(&mut self, e: E, by_preferred: bool) {
        if self.preferred && by_preferred {
            self.queues[1].push(Reverse(e.clone()));
        }
        self.queues[0].push(Reverse(e));
    }

    /// Rewards progress: the preferred queue is favoured for the next [`BOOST`] pops.
    pub fn boost(&mut self) {
        self.prio[1] -= BOOST;
    }

    /// The smallest entry of the queue whose turn it is; `None` when both are empty.
    pub fn pop(&mut self) -> Option<E> {
        loop {
            let q = usize::from(
                self.preferred
                    && !self.queues[1].is_empty()
                    && (self.prio[1] < self.prio[0] || self.queues[0].is_empty()),
            );
            self.prio[q] += 1;
            if let Some(Reverse(e)) = self.queues[q].pop() {
                return Some(e);
            }
            if self.queues[1 - q].is_empty() {
                return None;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alternates_and_boosts_the_preferred_queue() {
        let mut o = AlternatingOpen::new(true);
        for i in 0..4u32 {
            o.push(i, i >= 2); // 2 and 3 are preferred
        }
        // no boost: main, preferred, main, ... (ties go to the main queue)
        assert_eq!(o.pop(), Some(0));
        assert_eq!(o.pop(), Some(2));
        assert_eq!(o.pop(), Some(1));
        assert_eq!(o.pop(), Some(3));
        let mut o = AlternatingOpen::new(true);
        for i in 0..4u32 {
            o.push(i, i >= 2);
        }
        o.boost();
        assert_eq!(o.pop(), Some(2));
        assert_eq!(o.pop(), Some(3));
        // the preferred queue is empty now: the main queue (stale 2 and 3 included) follows
        assert_eq!(o.pop(), Some(0));
        assert_eq!(o.pop(), Some(1));
        assert_eq!(o.pop(), Some(2));
        assert_eq!(o.pop(), Some(3));
        assert_eq!(o.pop(), None);
        // without preferred operators it is one plain queue
        let mut o = AlternatingOpen::new(false);
        o.push(5u32, true);
        o.push(1, false);
        o.boost();
        assert_eq!((o.pop(), o.pop(), o.pop()), (Some(1), Some(5), None));
    }
}
