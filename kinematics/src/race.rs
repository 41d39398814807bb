//! What the two solvers of a racing [`crate::Chain::ik_robust`] call share: the [`Race`] (target,
//! seed, options, deadline, stop flag, attempt counter, the KDL side's best solution so far),
//! the [`Halt`] signal every solver run checks, and the [`KdlWorker`], the long-lived thread
//! that runs the KDL side. The restart loops themselves
//! are in `robust.rs`; this module knows nothing of the chain.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Instant;

use nalgebra::Isometry3;

use crate::error::KinematicsError;
use crate::ik_options::{IkPick, RobustIkOptions};

/// A verified solution and its distance from the seed.
pub(crate) type Candidate = (f64, Vec<f64>);

/// State shared by the racing solvers of one call.
#[derive(Debug)]
pub(crate) struct Race {
    pub(crate) target: Isometry3<f64>,
    pub(crate) seed: Vec<f64>,
    pub(crate) options: RobustIkOptions,
    pub(crate) deadline: Option<Instant>,
    /// Raised by the first solver to find a solution (with [`IkPick::First`]).
    pub(crate) stop: AtomicBool,
    /// Attempts claimed so far, by both solvers together.
    pub(crate) attempts: AtomicUsize,
    /// The KDL solver's best verified solution so far.
    pub(crate) kdl_best: Mutex<Option<Candidate>>,
}

impl Race {
    /// A race towards `target` from `seed` that must end by `deadline`, nothing claimed yet.
    pub(crate) fn new(
        target: Isometry3<f64>,
        seed: Vec<f64>,
        options: RobustIkOptions,
        deadline: Option<Instant>,
    ) -> Self {
        Race {
            target,
            seed,
            options,
            deadline,
            stop: AtomicBool::new(false),
            attempts: AtomicUsize::new(0),
            kdl_best: Mutex::new(None),
        }
    }

    /// When a solver run must end early: the stop flag or the deadline.
    pub(crate) fn halt(&self) -> Halt<'_> {
        Halt {
            flag: &self.stop,
            deadline: self.deadline,
        }
    }

    /// Claims the next attempt: false once stopped, timed out or out of attempts.
    pub(crate) fn claim(&self) -> bool {
        if self.halt().now() {
            return false;
        }
        let max = self.options.max_attempts;
        self.attempts
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |a| {
                (a < max).then_some(a + 1)
            })
            .is_ok()
    }

    /// Records a verified solution in `best`; true when the solver should stop.
    pub(crate) fn offer(&self, q: Vec<f64>, best: &mut Option<Candidate>) -> bool {
        let d = joint_distance(&self.seed, &q);
        if best.as_ref().is_none_or(|(bd, _)| d < *bd) {
            *best = Some((d, q));
        }
        // With closest-to-seed, a solution at the seed itself cannot be beaten.
        let done = self.options.pick == IkPick::First || d == 0.0;
        if done {
            self.stop.store(true, Ordering::Relaxed);
        }
        done
    }
}

/// When a run must end early: a shared stop flag (raised when another solver has won the race)
/// and the call's deadline.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Halt<'a> {
    pub(crate) flag: &'a AtomicBool,
    pub(crate) deadline: Option<Instant>,
}

impl Halt<'_> {
    /// Whether the flag is raised or the deadline has passed.
    pub(crate) fn now(&self) -> bool {
        self.flag.load(Ordering::Relaxed) || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// What the KDL worker sends back for one race.
pub(crate) type KdlReply = Result<Option<Candidate>, KinematicsError>;

/// One race handed to the KDL worker.
#[derive(Debug)]
pub(crate) struct Job {
    pub(crate) race: Arc<Race>,
    pub(crate) reply: mpsc::SyncSender<KdlReply>,
}

/// A long-lived thread that runs the KDL side of [`crate::IkStrategy::Race`] on its own copy of
/// the chain (so it never waits for the caller's lock). Living across calls, it costs no thread
/// start per call, and a caller whose optimisation solver wins returns at once: the worker
/// notices the stop flag after its current attempt, on its own time. It ends when the chain
/// that owns it is dropped (its job channel closes).
#[derive(Debug)]
pub(crate) struct KdlWorker {
    jobs: mpsc::Sender<Job>,
}

impl KdlWorker {
    /// Starts the thread; `solve` (which owns the worker's copy of the chain) runs the KDL side
    /// of each race handed to it. `None` if the thread cannot be started.
    pub(crate) fn spawn(mut solve: impl FnMut(&Race) -> KdlReply + Send + 'static) -> Option<Self> {
        let (jobs, inbox) = mpsc::channel::<Job>();
        std::thread::Builder::new()
            .name("relay-ik-kdl".into())
            .spawn(move || {
                for job in inbox {
                    // A closed reply channel only means the caller no longer waits.
                    let _ = job.reply.send(solve(&job.race));
                }
            })
            .ok()?;
        Some(KdlWorker { jobs })
    }

    /// Hands a race to the worker; false if the worker has died.
    pub(crate) fn send(&self, job: Job) -> bool {
        self.jobs.send(job).is_ok()
    }
}

/// The candidate closer to the seed (the first on a tie).
pub(crate) fn closer(a: Option<Candidate>, b: Option<Candidate>) -> Option<Candidate> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
        (a, b) => a.or(b),
    }
}

fn joint_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn race(pick: IkPick, max_attempts: usize, deadline: Option<Instant>) -> Race {
        let options = RobustIkOptions {
            pick,
            max_attempts,
            ..RobustIkOptions::default()
        };
        Race::new(Isometry3::identity(), vec![0.0, 0.0], options, deadline)
    }

    #[test]
    fn claims_stop_at_the_attempt_limit_the_flag_and_the_deadline() {
        let r = race(IkPick::First, 3, None);
        assert!(r.claim() && r.claim() && r.claim());
        assert!(!r.claim());
        assert_eq!(r.attempts.load(Ordering::Relaxed), 3);
        let r = race(IkPick::First, 10, None);
        r.stop.store(true, Ordering::Relaxed);
        assert!(!r.claim());
        let r = race(IkPick::First, 10, Some(Instant::now()));
        assert!(!r.claim());
        assert_eq!(r.attempts.load(Ordering::Relaxed), 0);
    }

    #[test]
    fn offers_keep_the_closest_and_stop_as_the_pick_says() {
        let r = race(IkPick::ClosestToSeed, 10, None);
        let mut best = None;
        assert!(!r.offer(vec![3.0, 4.0], &mut best));
        assert!(!r.offer(vec![0.0, 1.0], &mut best));
        assert!(!r.offer(vec![0.0, 2.0], &mut best));
        assert_eq!(best.as_ref().unwrap().1, vec![0.0, 1.0]);
        assert!(!r.stop.load(Ordering::Relaxed));
        // The seed itself cannot be beaten.
        assert!(r.offer(vec![0.0, 0.0], &mut best));
        assert!(r.stop.load(Ordering::Relaxed));
        let r = race(IkPick::First, 10, None);
        let mut best = None;
        assert!(r.offer(vec![3.0, 4.0], &mut best));
        assert!(r.stop.load(Ordering::Relaxed));
    }

    #[test]
    fn closer_prefers_the_smaller_distance_then_the_first() {
        let a = Some((1.0, vec![1.0]));
        let b = Some((0.5, vec![2.0]));
        assert_eq!(closer(a.clone(), b.clone()), b);
        assert_eq!(closer(b.clone(), a.clone()), b);
        assert_eq!(closer(a.clone(), Some((1.0, vec![3.0]))), a);
        assert_eq!(closer(None, a.clone()), a);
        assert_eq!(closer(None, None), None);
    }

    #[test]
    fn joint_distance_is_euclidean() {
        assert_eq!(joint_distance(&[0.0, 0.0], &[3.0, 4.0]), 5.0);
    }
}
