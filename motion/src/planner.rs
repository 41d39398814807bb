//! The safe planner: OMPL geometric planning in a `RealVectorStateSpace` (or, for several arms,
//! a `CompoundStateSpace` of one `RealVectorStateSpace` per arm: [`Planner::new_compound`]),
//! configured by name, or the lattice A* (`AStarGrid`, [`crate::astar`]) behind the same type.
use std::time::{Duration, Instant};

use crate::astar::{self, Lattice, LatticeGoal};
use crate::bounds::JointBounds;
use crate::config::{Objective, PlannerConfig};
use crate::error::{MotionError, ShimStatus};
use crate::ffi::{self, LastValid, MotionCheck, ShimFailure, SolveOptions};
use crate::goal::Goal;
use crate::outcome::{Certification, Path, PlanOutcome, Solution, SolveStats};
use crate::param::ParamInfo;
use crate::registry;

/// A planner chosen and tuned by a [`PlannerConfig`]: any OMPL geometric planner by its class
/// name, or `AStarGrid`, the deterministic lattice A* (see the crate docs), which takes the
/// same validity tests, goals and configuration and returns the same [`Solution`].
///
/// ```
/// use motion::{Goal, JointBounds, Planner, PlannerConfig};
///
/// let bounds = JointBounds::new(vec![-1.0; 2], vec![1.0; 2]).unwrap();
/// let mut planner = Planner::new(&bounds, &PlannerConfig::new("RRTConnect")).unwrap();
/// // Everything is valid except a wall at x in [-0.1, 0.1] below y = 0.5.
/// planner.set_state_validity(|q| !(q[0].abs() < 0.1 && q[1] < 0.5));
/// planner.set_start(&[-0.5, -0.5]).unwrap();
/// planner.set_goal(Goal::State(vec![0.5, -0.5])).unwrap();
/// let solution = planner.solve().unwrap();
/// let path = solution.outcome.exact_path().expect("an exact path");
/// assert!(path.states().all(|q| !(q[0].abs() < 0.1 && q[1] < 0.5)));
/// ```
#[derive(Debug)]
pub struct Planner {
    backend: Backend,
    config: PlannerConfig,
    bounds: JointBounds,
    /// The parts' dimensions of a compound space (empty: one real-vector space).
    parts: Vec<usize>,
}

/// Who plans: OMPL through the shim, or the lattice A* in Rust.
#[derive(Debug)]
enum Backend {
    Ompl(ffi::Problem),
    Lattice(Box<Lattice>),
}

impl Planner {
    /// Constructs the configured planner over `bounds` and applies its parameters. Unknown
    /// planners and parameters and unparsable values are errors that list the valid names.
    pub fn new(bounds: &JointBounds, config: &PlannerConfig) -> Result<Self, MotionError> {
        config.validate()?;
        registry::check_planner_name(&config.name)?;
        if config.name == astar::NAME {
            let mut planner = Planner {
                backend: Backend::Lattice(Box::new(Lattice::new(bounds))),
                config: config.clone(),
                bounds: bounds.clone(),
                parts: Vec::new(),
            };
            for (key, value) in &config.params {
                planner.set_param(key, &value.to_string())?;
            }
            return Ok(planner);
        }
        let problem = ffi::Problem::new(bounds.lower(), bounds.upper(), config.seed)?;
        Self::with_problem(problem, bounds.clone(), Vec::new(), config)
    }

    /// Constructs the configured planner over OMPL's `CompoundStateSpace` of one
    /// `RealVectorStateSpace` per part (e.g. per arm), each with its part's bounds, and applies
    /// the parameters (errors as for [`Planner::new`]). States are flat everywhere — the
    /// validity and motion tests, start, goals and the returned path take and give all parts'
    /// values in the order of `parts` — while the space's metric is OMPL's compound one: the
    /// sum of the parts' Euclidean distances ([`Planner::distance`]), which also sets the
    /// scale of distance parameters such as `range` and the goal threshold.
    ///
    /// `AStarGrid` has no OMPL space: it plans on the lattice over the concatenated bounds.
    ///
    /// ```
    /// use motion::{Goal, JointBounds, Planner, PlannerConfig};
    ///
    /// let arm = JointBounds::new(vec![-1.0; 2], vec![1.0; 2]).unwrap();
    /// let mut planner =
    ///     Planner::new_compound(&[arm.clone(), arm], &PlannerConfig::new("RRTConnect")).unwrap();
    /// // The sum of the parts' distances, |(0.3, 0.4)| + |(0.3, 0.4)| = 1.0, where one
    /// // concatenated real-vector space would measure sqrt(0.5) = 0.707.
    /// let d = planner.distance(&[0.0; 4], &[0.3, 0.4, 0.3, 0.4]).unwrap();
    /// assert!((d - 1.0).abs() < 1e-12);
    /// planner.set_state_validity(|q| q.iter().all(|x| x.abs() <= 1.0));
    /// planner.set_start(&[-0.5, -0.5, 0.5, 0.5]).unwrap();
    /// planner.set_goal(Goal::State(vec![0.5, 0.5, -0.5, -0.5])).unwrap();
    /// let solution = planner.solve().unwrap();
    /// assert!(solution.outcome.exact_path().is_some());
    /// ```
    pub fn new_compound(
        parts: &[JointBounds],
        config: &PlannerConfig,
    ) -> Result<Self, MotionError> {
        if parts.is_empty() {
            return Err(MotionError::InvalidConfig(
                "a compound space needs at least one part".into(),
            ));
        }
        let bounds = JointBounds::concat(parts)?;
        config.validate()?;
        registry::check_planner_name(&config.name)?;
        if config.name == astar::NAME {
            return Self::new(&bounds, config);
        }
        let dims: Vec<usize> = parts.iter().map(JointBounds::dim).collect();
        let problem =
            ffi::Problem::new_compound(&dims, bounds.lower(), bounds.upper(), config.seed)?;
        Self::with_problem(problem, bounds, dims, config)
    }

    fn with_problem(
        mut problem: ffi::Problem,
        bounds: JointBounds,
        parts: Vec<usize>,
        config: &PlannerConfig,
    ) -> Result<Self, MotionError> {
        problem.set_planner(&config.name)?;
        if let Some(r) = config.resolution {
            problem.set_resolution(r)?;
        }
        if let Objective::PathLength { cost_threshold } = config.objective {
            problem.set_path_length_objective(cost_threshold)?;
        }
        let mut planner = Planner {
            backend: Backend::Ompl(problem),
            config: config.clone(),
            bounds,
            parts,
        };
        for (key, value) in &config.params {
            planner.set_param(key, &value.to_string())?;
        }
        Ok(planner)
    }

    /// The configuration this planner was built from.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The joint bounds (of all parts, concatenated, for a compound space).
    pub fn bounds(&self) -> &JointBounds {
        &self.bounds
    }

    /// The dimensions of the parts of a compound space ([`Planner::new_compound`]); empty for
    /// one real-vector space (and for `AStarGrid`).
    pub fn parts(&self) -> &[usize] {
        &self.parts
    }

    /// The distance between two states in the planner's space, as OMPL measures it: Euclidean
    /// in one real-vector space, the sum of the parts' Euclidean distances in a compound
    /// space. `AStarGrid` has no OMPL space: an error.
    pub fn distance(&self, a: &[f64], b: &[f64]) -> Result<f64, MotionError> {
        self.check_state("state", a)?;
        self.check_state("state", b)?;
        match &self.backend {
            Backend::Ompl(p) => Ok(p.distance(a, b)?),
            Backend::Lattice(_) => Err(MotionError::InvalidConfig(format!(
                "{} has no OMPL state space to measure distances in",
                astar::NAME
            ))),
        }
    }

    /// The planner's parameters with their current values, read from OMPL (or `AStarGrid`'s).
    pub fn params(&self) -> Result<Vec<ParamInfo>, MotionError> {
        let problem = match &self.backend {
            Backend::Ompl(p) => p,
            Backend::Lattice(l) => return Ok(l.param_infos()),
        };
        Ok(problem
            .params()?
            .into_iter()
            .map(|(name, default, range)| ParamInfo {
                name,
                default,
                range,
            })
            .collect())
    }

    /// The current value of one OMPL parameter, as OMPL prints it.
    pub fn param(&self, key: &str) -> Result<String, MotionError> {
        match &self.backend {
            Backend::Ompl(p) => p.param(key).map_err(|f| self.param_error(key, "", f)),
            Backend::Lattice(l) => l.param(key),
        }
    }

    /// Sets one parameter by OMPL's name (or `AStarGrid`'s: `step`, `connectivity`, ...).
    pub fn set_param(&mut self, key: &str, value: &str) -> Result<(), MotionError> {
        let result = match &mut self.backend {
            Backend::Ompl(p) => p.set_param(key, value),
            Backend::Lattice(l) => return l.set_param(key, value),
        };
        result.map_err(|f| self.param_error(key, value, f))
    }

    fn param_error(&self, key: &str, value: &str, f: ShimFailure) -> MotionError {
        let params = match &self.backend {
            Backend::Ompl(p) => p.params().unwrap_or_default(),
            Backend::Lattice(_) => Vec::new(),
        };
        let planner = self.config.name.clone();
        match f.status {
            ShimStatus::UnknownParam => MotionError::UnknownParam {
                planner,
                key: key.to_owned(),
                known: params.into_iter().map(|p| p.0).collect(),
            },
            ShimStatus::BadParamValue => MotionError::BadParamValue {
                planner,
                key: key.to_owned(),
                value: value.to_owned(),
                range_suggestion: params
                    .into_iter()
                    .find(|p| p.0 == key)
                    .map(|p| p.2)
                    .unwrap_or_default(),
            },
            ShimStatus::Exception | ShimStatus::UnknownException => MotionError::ParamRejected {
                planner,
                key: key.to_owned(),
                value: value.to_owned(),
                message: f.message,
            },
            _ => f.into(),
        }
    }

    /// The state validity test, a Rust closure (called from OMPL's threads for parallel
    /// planners, hence `Send + Sync`). A panic inside it aborts the solve and is returned by
    /// [`Planner::solve`] as [`MotionError::CallbackPanicked`].
    pub fn set_state_validity<F>(&mut self, f: F)
    where
        F: Fn(&[f64]) -> bool + Send + Sync + 'static,
    {
        match &mut self.backend {
            // Only fails on a null handle or callback, which cannot happen here.
            Backend::Ompl(p) => p
                .set_state_validity(Box::new(f))
                .expect("the shim accepts a non-null validity callback"),
            Backend::Lattice(l) => l.set_state_validity(Box::new(f)),
        }
    }

    /// A motion validator that checks a whole edge `a -> b` in one call (instead of OMPL's
    /// discrete validator calling the state test at every interpolated state).
    pub fn set_motion_validator<F>(&mut self, f: F)
    where
        F: Fn(&[f64], &[f64]) -> MotionCheck + Send + Sync + 'static,
    {
        self.set_motion_validator_with(move |a, b, _| f(a, b));
    }

    /// [`Planner::set_motion_validator`] with a validator told whether the planner reads
    /// `last_valid` of an invalid edge: when it does not ([`LastValid::NotWanted`], e.g.
    /// RRTConnect's extensions), the validator may stop at the first invalid state it meets
    /// instead of searching for the earliest one.
    pub fn set_motion_validator_with<F>(&mut self, f: F)
    where
        F: Fn(&[f64], &[f64], LastValid) -> MotionCheck + Send + Sync + 'static,
    {
        match &mut self.backend {
            Backend::Ompl(p) => p
                .set_motion_validity(Some(Box::new(f)))
                .expect("the shim accepts a non-null motion callback"),
            Backend::Lattice(l) => {
                l.set_motion_validity(Some(Box::new(move |a, b| f(a, b, LastValid::Wanted))))
            }
        }
    }

    /// Restores OMPL's `DiscreteMotionValidator` (the default; `AStarGrid` then tests the
    /// states along each edge at the configured resolution the same way).
    pub fn use_discrete_motion_validator(&mut self) {
        match &mut self.backend {
            Backend::Ompl(p) => p
                .set_motion_validity(None)
                .expect("the shim accepts a null motion callback"),
            Backend::Lattice(l) => l.set_motion_validity(None),
        }
    }

    fn check_state(&self, what: &'static str, q: &[f64]) -> Result<(), MotionError> {
        if q.len() != self.bounds.dim() {
            return Err(MotionError::DimensionMismatch {
                what,
                expected: self.bounds.dim(),
                got: q.len(),
            });
        }
        match q.iter().position(|x| !x.is_finite()) {
            Some(index) => Err(MotionError::NonFinite { what, index }),
            None => Ok(()),
        }
    }

    /// The start state.
    pub fn set_start(&mut self, q: &[f64]) -> Result<(), MotionError> {
        self.check_state("start state", q)?;
        match &mut self.backend {
            Backend::Ompl(p) => Ok(p.set_start(q)?),
            Backend::Lattice(l) => {
                l.set_start(q);
                Ok(())
            }
        }
    }

    /// The goal.
    pub fn set_goal(&mut self, goal: Goal) -> Result<(), MotionError> {
        let threshold = self.config.goal_threshold;
        match &goal {
            Goal::State(q) => self.check_state("goal state", q)?,
            Goal::States(qs) => {
                if qs.is_empty() {
                    return Err(MotionError::InvalidConfig(
                        "an empty set of goal states".into(),
                    ));
                }
                for q in qs {
                    self.check_state("goal state", q)?;
                }
            }
            Goal::Region { threshold, .. } => {
                if !(threshold.is_finite() && *threshold >= 0.0) {
                    return Err(MotionError::InvalidConfig(format!(
                        "goal region threshold must be >= 0, not {threshold}"
                    )));
                }
            }
        }
        let problem = match &mut self.backend {
            Backend::Ompl(p) => p,
            Backend::Lattice(l) => {
                l.set_goal(match goal {
                    Goal::State(q) => LatticeGoal::States(vec![q]),
                    Goal::States(qs) => LatticeGoal::States(qs),
                    Goal::Region {
                        distance,
                        threshold,
                    } => LatticeGoal::Region {
                        distance,
                        threshold,
                    },
                });
                return Ok(());
            }
        };
        match goal {
            Goal::State(q) => Ok(problem.set_goal_states(&q, 1, threshold)?),
            Goal::States(qs) => {
                let flat: Vec<f64> = qs.iter().flatten().copied().collect();
                Ok(problem.set_goal_states(&flat, qs.len(), threshold)?)
            }
            Goal::Region {
                distance,
                threshold,
            } => Ok(problem.set_goal_region(distance, threshold)?),
        }
    }

    /// Plans within the configured time limit and termination conditions; simplifies and
    /// interpolates an exact path as configured.
    pub fn solve(&mut self) -> Result<Solution, MotionError> {
        let problem = match &mut self.backend {
            Backend::Ompl(p) => p,
            Backend::Lattice(l) => return l.solve(&self.config),
        };
        let c = &self.config;
        let options = SolveOptions {
            time_limit: c.time_limit,
            stop_at_exact_solution: c.termination.exact_solution,
            max_iterations: c.termination.max_iterations.unwrap_or(0),
            convergence_window: c.termination.cost_convergence.map_or(0, |k| k.window),
            convergence_epsilon: c.termination.cost_convergence.map_or(0.0, |k| k.epsilon),
            clear_before_solve: c.clear_before_solve,
        };
        let (states_before, motions_before) = problem.callback_calls();
        let report = problem.solve(&options);
        raise_panic(problem)?;
        let report = report?;

        let post_start = Instant::now();
        let dim = self.bounds.dim();
        let raw_states = report.path_states;
        let outcome = match report.planner_status {
            ompl_sys::OMPL_SHIM_PLANNER_EXACT_SOLUTION if raw_states > 0 => {
                let mut n = raw_states;
                if self.config.simplify {
                    let t = self.config.simplify_time.unwrap_or(self.config.time_limit);
                    n = problem.simplify(t)?;
                    raise_panic(problem)?;
                }
                if let Some(count) = self.config.interpolate {
                    n = problem.interpolate(count)?;
                }
                PlanOutcome::Exact(path(problem, dim, n)?)
            }
            ompl_sys::OMPL_SHIM_PLANNER_APPROXIMATE_SOLUTION if raw_states > 0 => {
                PlanOutcome::Approximate {
                    path: path(problem, dim, raw_states)?,
                    distance_to_goal: report.distance_to_goal,
                }
            }
            ompl_sys::OMPL_SHIM_PLANNER_INVALID_START => PlanOutcome::InvalidStart,
            ompl_sys::OMPL_SHIM_PLANNER_INVALID_GOAL => PlanOutcome::InvalidGoal,
            ompl_sys::OMPL_SHIM_PLANNER_UNRECOGNIZED_GOAL_TYPE => PlanOutcome::UnrecognizedGoal,
            ompl_sys::OMPL_SHIM_PLANNER_TIMEOUT => PlanOutcome::Timeout,
            ompl_sys::OMPL_SHIM_PLANNER_CRASH => PlanOutcome::Crash,
            ompl_sys::OMPL_SHIM_PLANNER_ABORT => PlanOutcome::Abort,
            _ if report.aborted_by_callback => PlanOutcome::Abort,
            _ => PlanOutcome::Unknown,
        };
        let (states_after, motions_after) = problem.callback_calls();
        Ok(Solution {
            outcome,
            stats: SolveStats {
                planner: self.config.name.clone(),
                planning_time: Duration::from_secs_f64(report.planning_time.max(0.0)),
                postprocess_time: post_start.elapsed(),
                state_checks: states_after - states_before,
                motion_checks: motions_after - motions_before,
                raw_states,
                certification: Certification::NotAsked,
                repair_solves: 0,
                expansions: 0,
            },
        })
    }
}

fn path(problem: &ffi::Problem, dim: usize, states: usize) -> Result<Path, MotionError> {
    let flat = problem.path(states)?;
    Path::from_flat(dim, flat).ok_or_else(|| MotionError::Ffi {
        status: ShimStatus::BadArgument,
        message: "the shim returned a path of the wrong size".into(),
    })
}

fn raise_panic(problem: &ffi::Problem) -> Result<(), MotionError> {
    match problem.take_panic() {
        Some((callback, message)) => Err(MotionError::CallbackPanicked { callback, message }),
        None => Ok(()),
    }
}
