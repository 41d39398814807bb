//! The safe OMPL planner: outcomes, configuration errors, the FFI barriers and determinism.
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use motion::{
    Goal, JointBounds, MotionCheck, MotionError, Objective, PlanOutcome, Planner, PlannerConfig,
    Termination,
};

/// A 2-D square with a wall at |x| < 0.1 for y < 0.5: the straight line start -> goal is blocked.
fn wall_free(q: &[f64]) -> bool {
    !(q[0].abs() < 0.1 && q[1] < 0.5)
}

fn bounds2() -> JointBounds {
    JointBounds::new(vec![-1.0, -1.0], vec![1.0, 1.0]).unwrap()
}

fn wall_planner(config: &PlannerConfig) -> Planner {
    let mut p = Planner::new(&bounds2(), config).unwrap();
    p.set_state_validity(wall_free);
    p.set_start(&[-0.5, -0.5]).unwrap();
    p.set_goal(Goal::State(vec![0.5, -0.5])).unwrap();
    p
}

/// Checks every edge of a path densely against the wall.
fn path_is_valid(path: &motion::Path) -> bool {
    path.states().zip(path.states().skip(1)).all(|(a, b)| {
        (0..=200).all(|i| {
            let t = f64::from(i) / 200.0;
            wall_free(&[a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
        })
    })
}

#[test]
fn rrtconnect_finds_an_exact_valid_path() {
    let mut p = wall_planner(&PlannerConfig::new("RRTConnect"));
    let s = p.solve().unwrap();
    let path = s.outcome.exact_path().expect("exact path");
    assert_eq!(path.state(0), &[-0.5, -0.5]);
    assert_eq!(path.state(path.len() - 1), &[0.5, -0.5]);
    assert!(path_is_valid(path));
    assert!(s.stats.state_checks > 0);
    assert_eq!(
        s.stats.motion_checks, 0,
        "the discrete validator calls the state test only"
    );
}

#[test]
fn whole_edge_motion_validator_is_used() {
    let mut config = PlannerConfig::new("RRTConnect");
    config.simplify = true;
    let mut p = wall_planner(&config);
    // Exact segment test against the wall rectangle |x| < 0.1, y < 0.5 (sampled finely).
    p.set_motion_validator(|a, b| {
        let n = 400;
        for i in 0..=n {
            let t = f64::from(i) / f64::from(n);
            if !wall_free(&[a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]) {
                return MotionCheck::Invalid {
                    last_valid: (f64::from(i.max(1)) - 1.0) / f64::from(n),
                };
            }
        }
        MotionCheck::Valid
    });
    let s = p.solve().unwrap();
    assert!(s.stats.motion_checks > 0);
    assert!(path_is_valid(s.outcome.exact_path().expect("exact path")));
}

/// Whether the segment `a -> b` misses the wall, exactly: the wall is the open box |x| < 0.1,
/// y < 0.5, and y is linear along the part of the segment inside the slab |x| < 0.1.
fn segment_free(a: &[f64], b: &[f64]) -> bool {
    let (x0, dx) = (a[0], b[0] - a[0]);
    let (lo, hi) = if dx.abs() < 1e-15 {
        if x0.abs() >= 0.1 {
            return true;
        }
        (0.0, 1.0)
    } else {
        let (t1, t2) = ((-0.1 - x0) / dx, (0.1 - x0) / dx);
        (t1.min(t2).max(0.0), t1.max(t2).min(1.0))
    };
    let y = |t: f64| a[1] + t * (b[1] - a[1]);
    lo >= hi || y(lo).min(y(hi)) >= 0.5
}

fn segments_free(path: &motion::Path) -> bool {
    path.states()
        .zip(path.states().skip(1))
        .all(|(a, b)| segment_free(a, b))
}

/// The wall problem with the exact segment test as motion validator (so that simplified
/// shortcuts are checked exactly, not at states).
fn exact_wall_planner(config: &PlannerConfig) -> Planner {
    let mut p = wall_planner(config);
    p.set_motion_validator(|a, b| {
        if segment_free(a, b) {
            MotionCheck::Valid
        } else {
            MotionCheck::Invalid { last_valid: 0.0 }
        }
    });
    p
}

#[test]
fn simplification_and_interpolation() {
    // The exact test itself: the straight line is blocked, a detour over the wall is not, a
    // corner clip is caught.
    assert!(!segment_free(&[-0.5, -0.5], &[0.5, -0.5]));
    assert!(segment_free(&[-0.5, 0.5], &[0.5, 0.5]));
    assert!(!segment_free(&[-0.2, 0.6], &[0.0, 0.45]));
    assert!(segment_free(&[-0.2, 0.6], &[0.2, 0.6]));
    let mut raw = PlannerConfig::new("RRT");
    raw.seed = 3;
    let raw_path = exact_wall_planner(&raw)
        .solve()
        .unwrap()
        .outcome
        .exact_path()
        .unwrap()
        .clone();
    let mut simp = raw.clone();
    simp.simplify = true;
    simp.simplify_time = Some(0.5);
    let simp_path = exact_wall_planner(&simp)
        .solve()
        .unwrap()
        .outcome
        .exact_path()
        .unwrap()
        .clone();
    assert!(simp_path.length() <= raw_path.length() + 1e-9);
    assert!(segments_free(&simp_path));
    let mut interp = simp.clone();
    interp.interpolate = Some(50);
    let interp_path = exact_wall_planner(&interp)
        .solve()
        .unwrap()
        .outcome
        .exact_path()
        .unwrap()
        .clone();
    assert_eq!(interp_path.len(), 50);
    assert!(segments_free(&interp_path));
}

#[test]
fn approximate_is_not_success() {
    // The goal sits inside a closed invalid ring: unreachable.
    let mut config = PlannerConfig::new("RRT");
    config.time_limit = 0.2;
    let mut p = Planner::new(&bounds2(), &config).unwrap();
    p.set_state_validity(|q| {
        let r = (q[0] - 0.5).hypot(q[1] - 0.5);
        !(0.2..0.3).contains(&r)
    });
    p.set_start(&[-0.5, -0.5]).unwrap();
    p.set_goal(Goal::State(vec![0.5, 0.5])).unwrap();
    match p.solve().unwrap().outcome {
        PlanOutcome::Approximate {
            distance_to_goal, ..
        } => {
            assert!(distance_to_goal >= 0.29, "{distance_to_goal}")
        }
        other => panic!("expected approximate, got {other:?}"),
    }
}

#[test]
fn invalid_start_is_reported() {
    let mut p = Planner::new(&bounds2(), &PlannerConfig::new("RRTConnect")).unwrap();
    p.set_state_validity(wall_free);
    p.set_start(&[0.0, 0.0]).unwrap();
    p.set_goal(Goal::State(vec![0.5, -0.5])).unwrap();
    assert_eq!(p.solve().unwrap().outcome, PlanOutcome::InvalidStart);
}

#[test]
fn goal_region_by_a_rust_distance() {
    let mut p = Planner::new(&bounds2(), &PlannerConfig::new("RRT")).unwrap();
    p.set_state_validity(wall_free);
    p.set_start(&[-0.5, -0.5]).unwrap();
    p.set_goal(Goal::Region {
        distance: Box::new(|q| (q[0] - 0.6).max(0.0).abs() + (0.6 - q[0]).max(0.0)),
        threshold: 0.05,
    })
    .unwrap();
    let s = p.solve().unwrap();
    let path = s.outcome.exact_path().expect("exact");
    assert!((path.state(path.len() - 1)[0] - 0.6).abs() <= 0.05);
    // Bidirectional planners need a sampleable goal: an outcome, not a crash.
    let mut p = Planner::new(&bounds2(), &PlannerConfig::new("RRTConnect")).unwrap();
    p.set_state_validity(wall_free);
    p.set_start(&[-0.5, -0.5]).unwrap();
    p.set_goal(Goal::Region {
        distance: Box::new(|q| (q[0] - 0.6).abs()),
        threshold: 0.05,
    })
    .unwrap();
    assert_eq!(p.solve().unwrap().outcome, PlanOutcome::UnrecognizedGoal);
}

#[test]
fn several_goal_states() {
    let mut p = Planner::new(&bounds2(), &PlannerConfig::new("RRTConnect")).unwrap();
    p.set_state_validity(wall_free);
    p.set_start(&[-0.5, -0.5]).unwrap();
    p.set_goal(Goal::States(vec![vec![0.5, -0.5], vec![-0.5, 0.8]]))
        .unwrap();
    let s = p.solve().unwrap();
    let path = s.outcome.exact_path().unwrap();
    let last = path.state(path.len() - 1);
    assert!(last == [0.5, -0.5] || last == [-0.5, 0.8], "{last:?}");
}

// ---- configuration errors ----------------------------------------------------------------------

#[test]
fn unknown_planner_lists_the_valid_names() {
    let e = Planner::new(&bounds2(), &PlannerConfig::new("RRTStar")).unwrap_err();
    match &e {
        MotionError::UnknownPlanner { name, known } => {
            assert_eq!(name, "RRTStar");
            assert!(known.iter().any(|k| k == "RRTstar"));
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("RRTstar"), "{e}");
    let e = Planner::new(&bounds2(), &PlannerConfig::new("XXL")).unwrap_err();
    assert!(matches!(e, MotionError::UnsupportedPlanner { .. }), "{e:?}");
}

#[test]
fn unknown_param_lists_the_planners_params() {
    let e = Planner::new(
        &bounds2(),
        &PlannerConfig::new("RRTstar").param("rnage", "0.3"),
    )
    .unwrap_err();
    match e {
        MotionError::UnknownParam {
            planner,
            key,
            known,
        } => {
            assert_eq!((planner.as_str(), key.as_str()), ("RRTstar", "rnage"));
            assert!(
                known.iter().any(|k| k == "range") && known.iter().any(|k| k == "rewire_factor")
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unparsable_value_gives_the_range_suggestion() {
    let e = Planner::new(
        &bounds2(),
        &PlannerConfig::new("RRT").param("goal_bias", "lots"),
    )
    .unwrap_err();
    match e {
        MotionError::BadParamValue {
            key,
            value,
            range_suggestion,
            ..
        } => {
            assert_eq!((key.as_str(), value.as_str()), ("goal_bias", "lots"));
            assert!(!range_suggestion.is_empty());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn params_round_trip_through_ompl() {
    let p = Planner::new(
        &bounds2(),
        &PlannerConfig::new("RRTstar")
            .param("range", 0.3)
            .param("goal_bias", "0.1"),
    )
    .unwrap();
    assert_eq!(p.param("range").unwrap(), "0.3");
    assert_eq!(p.param("goal_bias").unwrap(), "0.1");
}

// ---- the FFI barriers --------------------------------------------------------------------------

#[test]
fn a_panicking_validity_callback_becomes_an_error() {
    // The wall makes the problem need far more than 10 validity checks.
    let mut p = wall_planner(&PlannerConfig::new("RRTConnect"));
    let calls = Arc::new(std::sync::atomic::AtomicU32::new(0));
    let c = calls.clone();
    p.set_state_validity(move |q| {
        if c.fetch_add(1, Ordering::Relaxed) == 10 {
            panic!("validity exploded at {q:?}");
        }
        wall_free(q)
    });
    match p.solve() {
        Err(MotionError::CallbackPanicked { callback, message }) => {
            assert_eq!(callback, "state validity");
            assert!(message.contains("validity exploded"), "{message}");
        }
        other => panic!("expected CallbackPanicked, got {other:?}"),
    }
    // The planner is still usable afterwards.
    p.set_state_validity(wall_free);
    assert!(p.solve().unwrap().outcome.is_exact());
}

#[test]
fn a_panicking_motion_validator_becomes_an_error() {
    let mut p = wall_planner(&PlannerConfig::new("RRT"));
    let fired = Arc::new(AtomicBool::new(false));
    let f = fired.clone();
    p.set_motion_validator(move |_, _| {
        f.store(true, Ordering::Relaxed);
        panic!("motion check exploded")
    });
    let e = p.solve().unwrap_err();
    assert!(fired.load(Ordering::Relaxed));
    assert!(
        matches!(
            e,
            MotionError::CallbackPanicked {
                callback: "motion validity",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn an_ompl_exception_becomes_an_error() {
    // KPIECE1's border fraction setter throws ompl::Exception outside (0, 1].
    let e = Planner::new(
        &bounds2(),
        &PlannerConfig::new("KPIECE1").param("border_fraction", "2.0"),
    )
    .unwrap_err();
    match e {
        MotionError::ParamRejected { key, message, .. } => {
            assert_eq!(key, "border_fraction");
            assert!(message.contains("OMPL exception"), "{message}");
        }
        other => panic!("expected ParamRejected, got {other:?}"),
    }
}

#[test]
fn wrong_dimensions_and_nan_are_rejected_before_ompl() {
    let mut p = Planner::new(&bounds2(), &PlannerConfig::new("RRT")).unwrap();
    assert!(matches!(
        p.set_start(&[0.0]),
        Err(MotionError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        p.set_start(&[0.0, f64::NAN]),
        Err(MotionError::NonFinite { index: 1, .. })
    ));
    assert!(JointBounds::new(vec![0.0], vec![0.0]).is_err());
    // No goal yet: the shim reports it rather than letting OMPL misbehave.
    p.set_start(&[0.0, 0.0]).unwrap();
    assert!(matches!(p.solve(), Err(MotionError::Ffi { .. })));
}

// ---- determinism -------------------------------------------------------------------------------

fn run(name: &str, seed: u64) -> Option<Vec<f64>> {
    let mut c = PlannerConfig::new(name);
    c.seed = seed;
    c.time_limit = 5.0;
    // Stop on the first solution, or after a fixed number of iterations for planners that
    // never stop early (LBTRRT, SST), so that termination does not depend on the wall clock.
    c.termination = Termination {
        exact_solution: true,
        max_iterations: Some(20_000),
        ..Termination::default()
    };
    if THREADED.contains(&name) {
        // Their threads share one iteration counter: the budget would run out at once.
        c.termination.max_iterations = None;
    }
    if name == "SST" {
        // SST's default radii (5 and 3) exceed this 2 x 2 space: every new node is pruned.
        // It propagates at random, so it needs a goal tolerance and more iterations.
        c = c
            .param("selection_radius", 0.2)
            .param("pruning_radius", 0.1);
        c.goal_threshold = 0.05;
        c.termination.max_iterations = Some(200_000);
    }
    let mut p = wall_planner(&c);
    p.solve()
        .unwrap()
        .outcome
        .exact_path()
        .map(|p| p.as_flat().to_vec())
}

/// Planners that run threads of their own are nondeterministic by construction: pRRT, pSBL,
/// CForest and AnytimePathShortening plan in parallel threads; PRM, PRMstar, SPARS and SPARStwo
/// grow their roadmap while a second thread looks for a solution in it (seen here: two runs with
/// one seed differ).
const THREADED: &[&str] = &[
    "pRRT",
    "pSBL",
    "CForest",
    "AnytimePathShortening",
    "PRM",
    "PRMstar",
    "SPARS",
    "SPARStwo",
];

#[test]
fn same_seed_same_path_different_seed_different_path() {
    for name in [
        "RRTConnect",
        "RRT",
        "RRTstar",
        "KPIECE1",
        "BKPIECE1",
        "EST",
        "SBL",
        "BITstar",
        "InformedRRTstar",
    ] {
        let a = run(name, 11).unwrap_or_else(|| panic!("{name}: no path"));
        let b = run(name, 11).unwrap();
        assert_eq!(a, b, "{name}: same seed, different path");
        let c = run(name, 12).unwrap();
        assert_ne!(a, c, "{name}: different seed, same path");
    }
}

#[test]
fn every_planner_is_constructible_and_solves_an_easy_problem() {
    let names = motion::planner_names();
    // The README's count: 39 of OMPL 1.5.2's geometric planners, plus AStarGrid.
    assert_eq!(names.len(), 40, "{names:?}");
    assert_eq!(names.iter().filter(|n| *n == "AStarGrid").count(), 1);
    let mut nondeterministic = Vec::new();
    for name in &names {
        let a = run(name, 5);
        assert!(a.is_some(), "{name}: no exact solution on the easy problem");
        if !THREADED.contains(&name.as_str()) && run(name, 5) != a {
            nondeterministic.push(name.clone());
        }
    }
    assert!(
        nondeterministic.is_empty(),
        "not reproducible with one seed: {nondeterministic:?}"
    );
}

/// RRT* under a path-length threshold that any path meets stops at its first solution; without
/// the threshold it optimises until its iteration budget is spent. Both runs have the same
/// seed and budget (20 000 iterations; the time limit, 60 s, is only a safety net), so the
/// comparison is of work done, not of time: the threshold run checks far fewer states.
#[test]
fn path_length_objective_with_threshold_stops_early() {
    let run = |cost_threshold: Option<f64>| {
        let mut c = PlannerConfig::new("RRTstar");
        c.seed = 3;
        c.time_limit = 60.0;
        c.objective = Objective::PathLength { cost_threshold };
        c.termination.max_iterations = Some(20_000);
        wall_planner(&c).solve().unwrap()
    };
    let early = run(Some(10.0));
    let path = early.outcome.exact_path().expect("an exact path");
    assert!(path.length() <= 10.0, "{}", path.length());
    assert!(path_is_valid(path));
    let full = run(None);
    assert!(full.outcome.is_exact());
    // Every iteration checks at least one state (406 256 checks in all, seen here); the early
    // run stops at its first solution (1 113 checks).
    assert!(
        full.stats.state_checks >= 20_000,
        "{}",
        full.stats.state_checks
    );
    assert!(
        10 * early.stats.state_checks < full.stats.state_checks,
        "{} state checks with the threshold, {} without",
        early.stats.state_checks,
        full.stats.state_checks
    );
}

#[test]
fn every_planner_reports_its_params() {
    let all = motion::describe_all(7).unwrap();
    let rrtstar = all.iter().find(|p| p.name == "RRTstar").unwrap();
    for key in ["range", "goal_bias", "rewire_factor"] {
        assert!(rrtstar.params.iter().any(|p| p.name == key), "{key}");
    }
    let gb = rrtstar
        .params
        .iter()
        .find(|p| p.name == "goal_bias")
        .unwrap();
    assert_eq!(gb.default, "0.05");
    assert_eq!(motion::ompl_version(), (1, 5, 2));
}
