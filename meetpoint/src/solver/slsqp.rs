//! The refinement as one constrained problem over both arms' joints, solved with SLSQP.
//!
//! Variables: `x = [q_giver; q_taker]` (the object's pose follows from the giver's tool, so it
//! is not a variable of its own). The `slsqp` crate takes inequality constraints `c(x) <= 0`
//! only, so each of the six relation equalities `h(x) = 0` becomes the pair `h <= ε`,
//! `−h <= ε` with a tolerance ε far below the verification's (a constraint that the arms
//! satisfy identically, such as the out-of-plane rows of two planar arms, is then never
//! active, so it cannot make the linearised constraints degenerate). Then: the object above
//! the support, outside every keep-out box, and the clearance at least the margin (a smooth
//! clearance check only, gradient by forward differences). Bounds: the joint limits. Cost:
//! [`GuessDistance`] + [`LimitProximity`] + [`ManipulabilityLoss`], with analytic gradients.
//!
//! Returned for verification: the lowest-cost iterates that meet the constraints to the kept
//! tolerances, SLSQP's own result, and the last iterate when it costs less than all of those.
//! The last one matters for short runs ([`MeetpointOptions::max_evaluations`], default 4):
//! SLSQP's first steps raise the manipulability most but leave the relation off by millimetres
//! (its iterates come back onto the constraints later), and the search's polish (the taker's
//! IK at the pose the relation requires, from the iterate's joints) puts it back before the
//! verification.

use std::cell::RefCell;
use std::f64::consts::PI;

use nalgebra::Point3;
use slsqp::StopTols;

use crate::objective::{Cost, Evaluation};
use crate::options::MeetpointOptions;
use crate::problem::{HandoverProblem, HandoverState};

/// Slack of each relation equality inside the optimiser (metres, or the rotation residual's
/// unit, ~radians).
const EQUALITY_SLACK: f64 = 1e-6;
/// Largest relation residual (per row) of an iterate that [`refine`] keeps as a result, ten
/// times below the default verification tolerances.
const KEPT_RESIDUAL: [f64; 6] = [1e-5, 1e-5, 1e-5, 1e-4, 1e-4, 1e-4];
/// How far inside its inequality constraints (support, keep-out, clearance) the optimiser is
/// asked to stay, so that its last iterate passes the exact checks of the verification.
const INEQUALITY_MARGIN: f64 = 1e-6;
/// Constraint values in `(0, SNAP]` are reported as 0. The `slsqp` crate counts an iterate as
/// feasible only when every constraint is `<= 0` exactly, and only then tests its tolerance
/// stops (`ftol`, `xtol`); iterates converge onto active constraints from either side, so
/// without this they are feasible about half the time and the run goes on to its evaluation
/// limit. The snap is a tenth of the slack and the margin, so a snapped iterate still meets
/// the real constraints.
const SNAP: f64 = 1e-7;

fn snap(c: f64) -> f64 {
    if c > 0.0 && c <= SNAP { 0.0 } else { c }
}

/// The lowest-cost feasible iterates whose clearance is checked at most, best first (the
/// optimiser's last point and the seed are verified on their own besides).
const CLEARANCE_TRIES: usize = 8;

/// Clearances above this count as this much (so `∞` stays finite in the optimiser).
const CLEARANCE_CAP: f64 = 1.0;
/// Forward-difference step of the clearance gradient (radians).
const FD_STEP: f64 = 1e-6;

type Constraint<'c> = Box<dyn Fn(&[f64], Option<&mut [f64]>, &mut ()) -> f64 + 'c>;

struct Evaluator<'p, 'a> {
    problem: &'p HandoverProblem<'a>,
    cache: RefCell<Option<Evaluation>>,
    failed: RefCell<bool>,
}

impl Evaluator<'_, '_> {
    /// Runs `f` on the evaluation at `x` (computed once per distinct `x`); `fallback` when
    /// the kinematics fail.
    fn with<T>(&self, x: &[f64], fallback: T, f: impl FnOnce(&Evaluation) -> T) -> T {
        let fresh = self.cache.borrow().as_ref().is_none_or(|e| e.x != x);
        if fresh {
            match Evaluation::new(self.problem, x) {
                Ok(e) => *self.cache.borrow_mut() = Some(e),
                Err(_) => {
                    *self.failed.borrow_mut() = true;
                    return fallback;
                }
            }
        }
        match self.cache.borrow().as_ref() {
            Some(e) => f(e),
            None => fallback,
        }
    }

    fn clearance_at(&self, x: &[f64]) -> f64 {
        let Some(check) = self.problem.clearance else {
            return CLEARANCE_CAP;
        };
        let n1 = self.problem.giver.dof();
        let (q1, q2) = x.split_at(n1);
        let Ok(t1) = self.problem.giver.tool_pose(q1) else {
            return -CLEARANCE_CAP;
        };
        let object = self.problem.relation.object_from_giver(&t1);
        let c = check.clearance(&HandoverState {
            q_giver: q1,
            q_taker: q2,
            object: &object,
        });
        if c.is_nan() {
            -CLEARANCE_CAP
        } else {
            c.clamp(-CLEARANCE_CAP, CLEARANCE_CAP)
        }
    }
}

pub(crate) fn refine(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    target: Point3<f64>,
    seed: &[f64],
    avoid: &[Point3<f64>],
) -> Vec<Vec<f64>> {
    let ev = Evaluator {
        problem,
        cache: RefCell::new(None),
        failed: RefCell::new(false),
    };
    let cost = Cost::of_problem(problem, options, target);
    let n = seed.len();
    // The iterates that meet the constraints to the kept tolerances, with their cost; the
    // best of them that is also clear is kept. NLopt's SLSQP returns the best point that
    // meets every constraint exactly (tolerance 0 in the `slsqp` crate), which is often an
    // early one, since the iterates converge onto the constraint boundaries from either side.
    // The clearance check (often a full collision check) runs afterwards, best first, until
    // one passes, instead of at every improving iterate.
    let feasible_iterates: RefCell<Vec<(f64, Vec<f64>)>> = RefCell::new(Vec::new());
    // The last iterate (an evaluation with gradient, so not a line-search trial) that did not
    // meet the kept tolerances, with its cost: a run cut short by `max_evaluations` has
    // usually lowered the cost long before its iterates are back on the relation, and the
    // search's polish (the taker's IK at the pose the relation requires) puts it there.
    let last_iterate: RefCell<Option<(f64, Vec<f64>)>> = RefCell::new(None);
    let feasible = |e: &Evaluation| {
        e.residual
            .iter()
            .zip(KEPT_RESIDUAL)
            .all(|(r, tol)| r.abs() <= tol)
            && problem
                .support
                .is_none_or(|s| e.object_position().z >= s.min_z())
            && problem
                .keep_out
                .iter()
                .all(|b| b.signed_distance(&e.object_position()).0 >= 0.0)
            && avoid
                .iter()
                .all(|m| (e.object_position() - m).norm() >= options.min_separation)
    };
    let objective = |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
        ev.with(x, 1e6, |e| {
            let iterate = grad.is_some();
            let f = cost.value(e, grad);
            if feasible(e) {
                feasible_iterates.borrow_mut().push((f, x.to_vec()));
                if iterate {
                    *last_iterate.borrow_mut() = None;
                }
            } else if iterate {
                *last_iterate.borrow_mut() = Some((f, x.to_vec()));
            }
            f
        })
    };

    let mut cons: Vec<Constraint<'_>> = Vec::new();
    let ev_ref = &ev;
    for row in 0..6 {
        for sign in [1.0, -1.0] {
            cons.push(Box::new(
                move |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
                    ev_ref.with(x, 1.0, |e| {
                        if let Some(g) = grad {
                            for (c, gc) in g.iter_mut().enumerate() {
                                *gc = sign * e.residual_jacobian[(row, c)];
                            }
                        }
                        snap(sign * e.residual[row] - EQUALITY_SLACK)
                    })
                },
            ));
        }
    }
    if let Some(support) = problem.support {
        let min_z = support.min_z() + INEQUALITY_MARGIN;
        cons.push(Box::new(
            move |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
                ev_ref.with(x, 1.0, |e| {
                    if let Some(g) = grad {
                        g.fill(0.0);
                        for (c, gc) in g.iter_mut().enumerate().take(e.n1) {
                            *gc = -e.object_position_jacobian[(2, c)];
                        }
                    }
                    snap(min_z - e.object_position().z)
                })
            },
        ));
    }
    for aabb in &problem.keep_out {
        cons.push(Box::new(
            move |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
                ev_ref.with(x, 1.0, |e| {
                    let (d, dd) = aabb.signed_distance(&e.object_position());
                    if let Some(g) = grad {
                        g.fill(0.0);
                        let j = e.object_position_jacobian.transpose() * dd;
                        for (gc, jc) in g.iter_mut().zip(j.iter()) {
                            *gc = -jc;
                        }
                    }
                    snap(INEQUALITY_MARGIN - d)
                })
            },
        ));
    }
    for m in avoid {
        let min_separation = options.min_separation + INEQUALITY_MARGIN;
        cons.push(Box::new(
            move |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
                ev_ref.with(x, 1.0, |e| {
                    let d = e.object_position() - m;
                    let dist = d.norm();
                    if let Some(g) = grad {
                        g.fill(0.0);
                        if dist > 1e-12 {
                            let j = e.object_position_jacobian.transpose() * (d / dist);
                            for (gc, jc) in g.iter_mut().zip(j.iter()) {
                                *gc = -jc;
                            }
                        }
                    }
                    snap(min_separation - dist)
                })
            },
        ));
    }
    if problem.clearance.is_some_and(|c| c.is_smooth()) {
        let margin = options.margin + INEQUALITY_MARGIN;
        cons.push(Box::new(
            move |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
                let c0 = ev_ref.clearance_at(x);
                if let Some(g) = grad {
                    let mut xp = x.to_vec();
                    for i in 0..x.len() {
                        xp[i] = x[i] + FD_STEP;
                        g[i] = -(ev_ref.clearance_at(&xp) - c0) / FD_STEP;
                        xp[i] = x[i];
                    }
                }
                snap(margin - c0)
            },
        ));
    }

    let limits = problem
        .giver
        .kinematics
        .joint_limits()
        .iter()
        .chain(problem.taker.kinematics.joint_limits());
    let bounds: Vec<(f64, f64)> = limits
        .zip(seed)
        .map(|(l, s)| {
            let lo = if l.lower.is_finite() {
                l.lower
            } else {
                s - 2.0 * PI
            };
            let hi = if l.upper.is_finite() {
                l.upper
            } else {
                s + 2.0 * PI
            };
            (lo, hi)
        })
        .collect();
    // The seed must lie within the bounds for SLSQP.
    let x0: Vec<f64> = seed
        .iter()
        .zip(&bounds)
        .map(|(v, (lo, hi))| v.clamp(*lo, *hi))
        .collect();
    let tols = StopTols {
        ftol_rel: 1e-6,
        ftol_abs: 1e-9,
        xtol_rel: 0.0,
        xtol_abs: vec![1e-7; n],
    };
    let x = match slsqp::minimize(
        objective,
        &x0,
        &bounds,
        &cons,
        (),
        options.max_evaluations,
        Some(tols),
    ) {
        Ok((_, x, _)) | Err((_, x, _)) => x,
    };
    if *ev.failed.borrow() {
        return Vec::new();
    }
    let mut iterates = feasible_iterates.into_inner();
    iterates.sort_by(|a, b| a.0.total_cmp(&b.0));
    let lowest_kept = iterates.first().map_or(f64::INFINITY, |(f, _)| *f);
    let best = iterates
        .into_iter()
        .map(|(_, x)| x)
        .take(CLEARANCE_TRIES)
        .find(|x| problem.clearance.is_none() || ev.clearance_at(x) >= options.margin);
    let mut out: Vec<Vec<f64>> = best.into_iter().collect();
    if x.iter().all(|v| v.is_finite()) && out.first() != Some(&x) && x != seed {
        out.push(x);
    }
    if let Some((f, last)) = last_iterate.into_inner()
        && f < lowest_kept
        && last.iter().all(|v| v.is_finite())
        && !out.contains(&last)
    {
        out.push(last);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::Arm;
    use crate::feasibility::verify;
    use crate::guess::{Candidate, CandidateKind, Support};
    use crate::problem::Aabb;
    use crate::relation::Relation;
    use crate::search::{cost_of, seeds_at};
    use kinematics::Chain;
    use nalgebra::{Isometry3, Vector3};

    fn panda() -> Chain {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
        Chain::from_urdf_file(urdf, "panda_link0", "panda_hand_tcp").unwrap()
    }

    fn pair(chain: &Chain) -> HandoverProblem<'_> {
        let giver = Arm::new(chain, Isometry3::identity(), Isometry3::identity()).unwrap();
        let taker = Arm::new(
            chain,
            Isometry3::new(Vector3::new(0.9, 0.0, 0.0), Vector3::z() * PI),
            Isometry3::identity(),
        )
        .unwrap();
        HandoverProblem::new(
            giver,
            taker,
            Relation::facing(Isometry3::identity(), 0.05).unwrap(),
        )
    }

    /// Refines from seeds at `start` towards `target`, which the constraints forbid; returns
    /// the object position of the lowest-cost verified result of each seed (as the search
    /// keeps it).
    fn refine_towards(
        problem: &HandoverProblem<'_>,
        start: Point3<f64>,
        target: Point3<f64>,
    ) -> Vec<Point3<f64>> {
        // A strong pull towards the forbidden target, so that the constraint must bind.
        let options = MeetpointOptions {
            max_evaluations: 300,
            // Two seeds, so that each test checks two refinements.
            seeds_per_candidate: 2,
            weights: crate::options::Weights {
                guess: 10.0,
                limits: 0.1,
                manipulability: 0.05,
            },
            ..MeetpointOptions::default()
        };
        let seeds = seeds_at(problem, &options, &start, 1).unwrap();
        assert!(!seeds.is_empty());
        let candidate = Candidate {
            point: start,
            kind: CandidateKind::Given,
        };
        let mut out = Vec::new();
        for seed in &seeds {
            let best = refine(problem, &options, target, seed, &[])
                .into_iter()
                .filter_map(|x| {
                    let mp = verify(problem, &options, &x, candidate).ok()?;
                    Some((cost_of(problem, &options, target, &x), mp.position()))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            out.extend(best.map(|(_, p)| p));
        }
        out
    }

    /// The guess term pulls the object 15 cm below the support; the support constraint holds
    /// it on the surface (active) and the relation stays within tolerance.
    #[test]
    fn the_support_constraint_binds() {
        let chain = panda();
        let problem = pair(&chain).with_support(Support {
            height: 0.4,
            clearance: 0.05,
        });
        let got = refine_towards(
            &problem,
            Point3::new(0.45, 0.0, 0.55),
            Point3::new(0.45, 0.0, 0.30),
        );
        assert!(got.len() >= 2, "{got:?}");
        for p in &got {
            assert!(p.z >= 0.45, "{p:?}");
            assert!(p.z < 0.45 + 1e-3, "not on the surface: {p:?}");
        }
    }

    /// The guess term pulls the object into a keep-out box; the refined poses end on its
    /// surface, outside.
    #[test]
    fn the_keep_out_constraint_binds() {
        let chain = panda();
        let b = Aabb::new(Point3::new(0.35, -0.3, 0.0), Point3::new(0.55, 0.3, 0.45));
        let problem = pair(&chain).with_keep_out(b);
        let got = refine_towards(
            &problem,
            Point3::new(0.45, 0.0, 0.6),
            Point3::new(0.45, 0.0, 0.35),
        );
        assert!(got.len() >= 2, "{got:?}");
        for p in &got {
            let (d, _) = b.signed_distance(p);
            assert!((0.0..1e-3).contains(&d), "{p:?} at {d}");
        }
    }

    /// A smooth clearance (the object's height above 0.5 m) binds like the support.
    #[test]
    fn the_clearance_constraint_binds() {
        let chain = panda();
        let above = |s: &crate::problem::HandoverState<'_>| s.object.translation.z - 0.5;
        let problem = pair(&chain).with_clearance(&above);
        let got = refine_towards(
            &problem,
            Point3::new(0.45, 0.0, 0.6),
            Point3::new(0.45, 0.0, 0.35),
        );
        assert!(got.len() >= 2, "{got:?}");
        for p in &got {
            assert!(p.z >= 0.5 && p.z < 0.5 + 1e-3, "{p:?}");
        }
    }
}
