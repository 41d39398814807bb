//! The search: candidates (analytic, then sampled in the shared workspace), IK seeds at each,
//! refinement, verification, and the explanation when nothing is found.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt;

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{GuessError, MeetpointError};
use crate::feasibility::{MeetPoint, Rejection, verify};
use crate::guess::{Candidate, CandidateKind, Lens, Sphere};
use crate::objective::{Cost, Evaluation};
use crate::options::MeetpointOptions;
use crate::problem::HandoverProblem;
use crate::solver;

/// Why no (or fewer than the requested) meet points were found: how many candidates failed
/// which constraint. Each candidate is counted once, under the first check it failed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Explanation {
    /// The reach spheres do not overlap at all (then there are no candidates).
    pub disjoint: Option<GuessError>,
    /// Candidate points considered.
    pub candidates: usize,
    /// Candidates outside the overlap of the arms' reachability maps (no overlap there).
    pub no_overlap: usize,
    /// Candidates below the support surface (plus clearance).
    pub below_support: usize,
    /// Candidates inside a keep-out box.
    pub in_keep_out: usize,
    /// Candidates where no orientation gave both arms an IK solution satisfying the
    /// relation, or where no refined pose met the relation and the joint limits.
    pub orientation_unreachable: usize,
    /// Candidates whose poses were all too near a singularity.
    pub near_singular: usize,
    /// Candidates whose poses all failed the clearance check.
    pub collision: usize,
    /// The blocking bodies named by the clearance check, with their counts.
    pub collision_bodies: BTreeMap<String, usize>,
    /// Candidates skipped because a meet point already found lies within the minimum
    /// separation.
    pub duplicates: usize,
}

impl fmt::Display for Explanation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(e) = &self.disjoint {
            return write!(f, "no overlap: {e}");
        }
        write!(
            f,
            "{} candidates: {} outside the maps' overlap, {} below the support, {} in a keep-out box, \
             {} orientation unreachable, {} near a singularity, {} in collision, {} near a meet \
             point already found",
            self.candidates,
            self.no_overlap,
            self.below_support,
            self.in_keep_out,
            self.orientation_unreachable,
            self.near_singular,
            self.collision,
            self.duplicates
        )?;
        for (body, n) in &self.collision_bodies {
            write!(f, " ({n} with {body})")?;
        }
        Ok(())
    }
}

/// The result of a search: the meet points found (best first) and what happened to the
/// other candidates. No meet point is an outcome, not an error.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Verified meet points, lowest cost first, pairwise at least the minimum separation
    /// apart.
    pub meet_points: Vec<MeetPoint>,
    /// The candidates that failed, by reason.
    pub explanation: Explanation,
}

impl Outcome {
    /// The best meet point, if any.
    pub fn best(&self) -> Option<&MeetPoint> {
        self.meet_points.first()
    }

    /// Whether nothing was found.
    pub fn is_none(&self) -> bool {
        self.meet_points.is_empty()
    }
}

/// The best meet point: [`k_best`] with `k = 1`.
pub fn solve(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
) -> Result<Outcome, MeetpointError> {
    k_best(problem, 1, options)
}

/// The analytic candidates of a problem: the caller's guess (if any), then the lens's
/// ([`Lens::candidates`] with the options' circle points), or the smaller sphere's centre when
/// one reach sphere lies inside the other. Disjoint spheres: [`GuessError::Disjoint`].
pub fn analytic_candidates(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
) -> Result<Vec<Candidate>, GuessError> {
    let mut out = Vec::new();
    if let Some(g) = problem.guess {
        out.push(Candidate {
            point: g,
            kind: CandidateKind::Given,
        });
    }
    match Lens::new(problem.giver.reach, problem.taker.reach) {
        Ok(lens) => out.extend(lens.candidates(
            problem.support.as_ref(),
            options.circle_points,
            options.circle_fraction,
        )),
        Err(GuessError::Nested { .. }) => {
            let inner = inner_sphere(&problem.giver.reach, &problem.taker.reach);
            out.push(Candidate {
                point: inner.centre,
                kind: CandidateKind::InnerCentre,
            });
        }
        Err(e) => return Err(e),
    }
    Ok(out)
}

fn inner_sphere(a: &Sphere, b: &Sphere) -> Sphere {
    if a.radius <= b.radius { *a } else { *b }
}

/// Up to `k` distinct meet points (object positions at least
/// [`MeetpointOptions::min_separation`] apart), lowest cost first: the analytic candidates
/// first, then points sampled in the shared workspace, pre-filtered (support, keep-out boxes,
/// reachability maps) and ranked (maps' scores and recorded manipulability where given, else
/// depth inside both reach spheres), each refined from several IK seeds with the best verified
/// result kept; at most [`MeetpointOptions::max_candidates`] candidates are refined.
///
/// Errors are for bad input only (NaN, bad options, failing kinematics); "nothing found" is an
/// [`Outcome`] with an [`Explanation`].
pub fn k_best(
    problem: &HandoverProblem<'_>,
    k: usize,
    options: &MeetpointOptions,
) -> Result<Outcome, MeetpointError> {
    problem.check()?;
    options.check()?;
    if k == 0 {
        return Err(MeetpointError::Invalid {
            what: "k",
            reason: "at least one meet point must be asked for".into(),
        });
    }
    let mut explanation = Explanation::default();
    let analytic = match analytic_candidates(problem, options) {
        Ok(c) => c,
        Err(e @ GuessError::Disjoint { .. }) => {
            explanation.disjoint = Some(e);
            return Ok(Outcome {
                meet_points: Vec::new(),
                explanation,
            });
        }
        Err(e) => return Err(e.into()),
    };
    let mut found: Vec<MeetPoint> = Vec::new();
    let mut refined = 0usize;
    let mut run = |candidates: Vec<Candidate>,
                   found: &mut Vec<MeetPoint>,
                   explanation: &mut Explanation|
     -> Result<(), MeetpointError> {
        for c in candidates {
            if found.len() >= k || refined >= options.max_candidates {
                break;
            }
            explanation.candidates += 1;
            if !prefilter(problem, &c.point, explanation) {
                continue;
            }
            if found
                .iter()
                .any(|m| (m.position() - c.point).norm() < options.min_separation)
            {
                explanation.duplicates += 1;
                continue;
            }
            refined += 1;
            let avoid: Vec<Point3<f64>> = found.iter().map(MeetPoint::position).collect();
            match best_at(problem, options, c, refined as u64, &avoid)? {
                Ok(mp) => {
                    if found
                        .iter()
                        .all(|m| (m.position() - mp.position()).norm() >= options.min_separation)
                    {
                        found.push(mp);
                    } else {
                        explanation.duplicates += 1;
                    }
                }
                Err(r) => count(explanation, r),
            }
        }
        Ok(())
    };
    run(analytic, &mut found, &mut explanation)?;
    if found.len() < k {
        let sampled = sampled_candidates(problem, options, &mut explanation);
        run(sampled, &mut found, &mut explanation)?;
    }
    found.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    Ok(Outcome {
        meet_points: found,
        explanation,
    })
}

fn count(explanation: &mut Explanation, r: Rejection) {
    match r {
        Rejection::Kinematics | Rejection::OutsideLimits | Rejection::Relation => {
            explanation.orientation_unreachable += 1
        }
        Rejection::Duplicate => explanation.duplicates += 1,
        Rejection::BelowSupport => explanation.below_support += 1,
        Rejection::InKeepOut => explanation.in_keep_out += 1,
        Rejection::NearSingular => explanation.near_singular += 1,
        Rejection::Collision(body) => {
            explanation.collision += 1;
            if let Some(b) = body {
                *explanation.collision_bodies.entry(b).or_default() += 1;
            }
        }
    }
}

/// Support, keep-out and reachability-map checks of a candidate point (counted when failed).
fn prefilter(problem: &HandoverProblem<'_>, p: &Point3<f64>, e: &mut Explanation) -> bool {
    if problem.giver.map_score(p) <= 0.0 || problem.taker.map_score(p) <= 0.0 {
        e.no_overlap += 1;
        return false;
    }
    if problem.support.is_some_and(|s| !s.allows(p)) {
        e.below_support += 1;
        return false;
    }
    if problem.in_keep_out(p) {
        e.in_keep_out += 1;
        return false;
    }
    true
}

/// [`MeetpointOptions::samples`] points sampled uniformly in the shared workspace (the lens, or
/// the smaller ball), those that pass the cheap checks ranked best first; the ones that fail them are counted in the
/// explanation.
fn sampled_candidates(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    explanation: &mut Explanation,
) -> Vec<Candidate> {
    let (a, b) = (problem.giver.reach, problem.taker.reach);
    let lo = (a.centre.coords - Vector3::repeat(a.radius))
        .sup(&(b.centre.coords - Vector3::repeat(b.radius)));
    let mut hi = (a.centre.coords + Vector3::repeat(a.radius))
        .inf(&(b.centre.coords + Vector3::repeat(b.radius)));
    let mut lo = lo;
    if let Some(s) = problem.support {
        lo.z = lo.z.max(s.min_z());
    }
    hi = hi.sup(&lo);
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ 0x5A4D_504C_4553);
    // Two planar arms in one plane: sample in it.
    let plane = match (problem.giver.plane, problem.taker.plane) {
        (Some((p1, n1)), Some((p2, n2)))
            if n1.cross(&n2).norm() < 1e-6 && (p2 - p1).dot(&n1).abs() < 1e-6 =>
        {
            Some((p1, n1))
        }
        _ => None,
    };
    let mut points: Vec<(f64, Point3<f64>)> = Vec::new();
    let mut tries = 0usize;
    // `samples` points in the shared workspace, or as many as 50 × samples draws give.
    let mut landed = 0usize;
    while landed < options.samples && tries < options.samples.saturating_mul(50) {
        tries += 1;
        let mut p = Point3::from(Vector3::from_fn(|i, _| {
            if hi[i] > lo[i] {
                rng.random_range(lo[i]..hi[i])
            } else {
                lo[i]
            }
        }));
        if let Some((o, n)) = plane {
            p -= n * (p - o).dot(&n);
        }
        if !(a.contains(&p) && b.contains(&p)) {
            continue;
        }
        landed += 1;
        let score = problem.giver.map_score(&p) * problem.taker.map_score(&p);
        if score <= 0.0 || problem.support.is_some_and(|s| !s.allows(&p)) || problem.in_keep_out(&p)
        {
            explanation.candidates += 1;
            prefilter(problem, &p, explanation);
            continue;
        }
        let rank = if problem.giver.reach_map.is_some() || problem.taker.reach_map.is_some() {
            score
                * (1.0 + problem.giver.map_manipulability(&p))
                * (1.0 + problem.taker.map_manipulability(&p))
        } else {
            // Depth inside both spheres, relative to the radii.
            let da = 1.0 - (p - a.centre).norm() / a.radius;
            let db = 1.0 - (p - b.centre).norm() / b.radius;
            da.min(db)
        };
        points.push((rank, p));
    }
    points.sort_by(|x, y| y.0.total_cmp(&x.0));
    points
        .into_iter()
        .map(|(_, point)| Candidate {
            point,
            kind: CandidateKind::Sampled,
        })
        .collect()
}

/// A rotation whose z axis is `dir` and whose y axis is world z projected off `dir` (world x
/// when `dir` is vertical), turned by `roll` about `dir`.
fn frame(dir: &Vector3<f64>, roll: f64) -> UnitQuaternion<f64> {
    let z = dir.normalize();
    let mut y = Vector3::z() - z * z.z;
    if y.norm() < 1e-6 {
        y = Vector3::x() - z * z.x;
    }
    let y = y.normalize();
    let x = y.cross(&z);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    UnitQuaternion::from_rotation_matrix(&r)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), roll)
}

/// Approach directions of the giver: along the line between the reach centres first, then
/// points of a spherical Fibonacci lattice nearest to it.
fn directions(problem: &HandoverProblem<'_>, count: usize) -> Vec<Vector3<f64>> {
    let u = between_reaches(problem);
    let mut lattice = fibonacci_sphere((count * 4).max(16));
    lattice.sort_by(|a, b| b.dot(&u).total_cmp(&a.dot(&u)));
    let mut out = vec![u];
    out.extend(lattice.into_iter().take(count.saturating_sub(1)));
    out
}

/// The giver's orientations ordered by both arms' [`ApproachPrior`]s: every direction of the
/// lattice of [`directions`] (four times `directions` of them, the line between the arms
/// first) × `rolls`, scored by the product of the giver's prior at its tool pose and the
/// taker's at the pose the relation then requires; the `directions` best-scored directions
/// are kept, and their orientations tried best score first (ties: lower roll index, then
/// nearer the line between the arms).
///
/// [`ApproachPrior`]: crate::ApproachPrior
fn prior_order(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    giver_prior: &crate::arm::ApproachPrior,
    taker_prior: &crate::arm::ApproachPrior,
    p: &Point3<f64>,
    rel: &Isometry3<f64>,
    grasp_inv: &Isometry3<f64>,
) -> Vec<(usize, usize, UnitQuaternion<f64>)> {
    let pool = sphere_directions(problem, (options.directions * 4).max(16));
    let roll_angle = |r: usize| 2.0 * PI * r as f64 / options.rolls as f64;
    // Both tools' positions and approach axes follow from the giver's rotation; when the
    // grasp's and the relation's offsets lie along the approach axis and the taker's approach
    // is (anti)parallel to the giver's, turning about the approach axis changes neither, so
    // one roll per direction is scored.
    let along_z = |v: &Vector3<f64>| v.x.abs() < 1e-12 && v.y.abs() < 1e-12;
    let taker_z = rel.rotation * Vector3::z();
    let roll_free = along_z(&grasp_inv.translation.vector)
        && along_z(&rel.translation.vector)
        && along_z(&taker_z);
    let score = |dir: &Vector3<f64>, r: usize| -> (f64, Option<UnitQuaternion<f64>>) {
        if roll_free {
            let z = dir.normalize();
            let p1 = p.coords - z * grasp_inv.translation.vector.z;
            let p2 = p1 + z * rel.translation.vector.z;
            let s = giver_prior.score_at(&problem.giver.reach, &p1, &z)
                * taker_prior.score_at(&problem.taker.reach, &p2, &(z * taker_z.z));
            (s, None)
        } else {
            let rot = frame(dir, roll_angle(r));
            let t1 = Isometry3::from_parts(
                Translation3::from(p.coords - rot * grasp_inv.translation.vector),
                rot,
            );
            let s = giver_prior.score(&problem.giver.reach, &t1)
                * taker_prior.score(&problem.taker.reach, &(t1 * rel));
            (s, Some(rot))
        }
    };
    // Each direction's best score over the rolls (one roll when they cannot differ).
    let rolls_scored = if roll_free { 1 } else { options.rolls };
    let mut best_of_direction: Vec<(f64, usize)> = pool
        .iter()
        .enumerate()
        .map(|(d, dir)| {
            let best = (0..rolls_scored)
                .map(|r| score(dir, r).0)
                .fold(f64::NEG_INFINITY, f64::max);
            (best, d)
        })
        .collect();
    best_of_direction.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    best_of_direction.truncate(options.directions);
    let mut scored: Vec<(f64, usize, usize, Option<UnitQuaternion<f64>>)> = Vec::new();
    for &(best, d) in &best_of_direction {
        for r in 0..options.rolls {
            let (s, rot) = if roll_free {
                (best, None)
            } else {
                score(&pool[d], r)
            };
            scored.push((s, d, r, rot));
        }
    }
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.2.cmp(&b.2)).then(a.1.cmp(&b.1)));
    scored
        .into_iter()
        .map(|(_, d, r, rot)| (d, r, rot.unwrap_or_else(|| frame(&pool[d], roll_angle(r)))))
        .collect()
}

/// The line between the reach centres (giver to taker) and `count` directions of a spherical
/// Fibonacci lattice over the whole sphere, sorted by their angle to that line.
fn sphere_directions(problem: &HandoverProblem<'_>, count: usize) -> Vec<Vector3<f64>> {
    let u = between_reaches(problem);
    let mut out = vec![u];
    out.extend(fibonacci_sphere(count));
    out[1..].sort_by(|a, b| b.dot(&u).total_cmp(&a.dot(&u)));
    out
}

/// The unit direction from the giver's reach centre to the taker's (x when they coincide).
fn between_reaches(problem: &HandoverProblem<'_>) -> Vector3<f64> {
    let axis = problem.taker.reach.centre - problem.giver.reach.centre;
    if axis.norm() > 1e-9 {
        axis.normalize()
    } else {
        Vector3::x()
    }
}

/// `n` directions of a spherical Fibonacci lattice, evenly spread over the whole sphere.
fn fibonacci_sphere(n: usize) -> Vec<Vector3<f64>> {
    let golden = PI * (3.0 - 5.0f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// The IK start for `arm`'s tool at world pose `tool`: its [`ApproachPrior`]'s start when it
/// has one for that bin, else `fallback` (the middle of the joint ranges).
///
/// [`ApproachPrior`]: crate::ApproachPrior
fn ik_start(arm: &crate::arm::Arm<'_>, tool: &Isometry3<f64>, fallback: &[f64]) -> Vec<f64> {
    arm.approach_prior
        .as_ref()
        .and_then(|prior| prior.start(&arm.reach, tool, arm.kinematics.joint_limits()))
        .unwrap_or_else(|| fallback.to_vec())
}

fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// IK seeds at a candidate: for each orientation of the giver's tool (directions × rolls, or
/// for a planar giver ([`Arm::orientation_axis`](crate::Arm::orientation_axis)) `directions`
/// turns about its plane's normal), both arms' deterministic IK with the object at `p`; up to
/// `seeds_per_candidate` pairs. When both arms have an [`ApproachPrior`](crate::ApproachPrior)
/// the orientations are tried in its order ([`prior_order`]) and each IK starts from its
/// start for the target ([`ik_start`]); otherwise along the line between the arms first, from
/// the middle of the joint ranges. Two passes: first one IK attempt per arm and orientation,
/// then, if that gave too few seeds, [`MeetpointOptions::ik_attempts`] restarts for the
/// orientations that failed, so that unreachable orientations cost little while the reachable
/// ones are found first.
pub(crate) fn seeds_at(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    p: &Point3<f64>,
    salt: u64,
) -> Result<Vec<Vec<f64>>, MeetpointError> {
    let rel = problem.relation.taker_in_giver();
    let grasp_inv = problem.relation.giver_grasp.inverse();
    let giver_start = problem.giver.middle();
    let taker_start = problem.taker.middle();
    let mut orientations = Vec::new();
    let rotations: Vec<(usize, usize, UnitQuaternion<f64>)> = match problem.giver.orientation_axis()
    {
        // A planar giver: only rotations about the plane's normal of its one orientation,
        // `directions` of them, the approach nearest the line between the arms first.
        Some((n, r0)) => {
            let axis = problem.taker.reach.centre - problem.giver.reach.centre;
            let mut rots: Vec<(f64, usize, UnitQuaternion<f64>)> = (0..options.directions)
                .map(|d| {
                    let angle = 2.0 * PI * d as f64 / options.directions as f64;
                    let rot =
                        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(n), angle)
                            * r0;
                    ((rot * Vector3::z()).dot(&axis), d, rot)
                })
                .collect();
            rots.sort_by(|a, b| b.0.total_cmp(&a.0));
            rots.into_iter().map(|(_, d, rot)| (d, 0, rot)).collect()
        }
        None => match (&problem.giver.approach_prior, &problem.taker.approach_prior) {
            (Some(pg), Some(pt)) => prior_order(problem, options, pg, pt, p, &rel, &grasp_inv),
            _ => directions(problem, options.directions)
                .iter()
                .enumerate()
                .flat_map(|(d, dir)| {
                    (0..options.rolls).map(move |r| {
                        let roll = 2.0 * PI * r as f64 / options.rolls as f64;
                        (d, r, frame(dir, roll))
                    })
                })
                .collect(),
        },
    };
    for (d, r, rot) in rotations {
        let t1 = Isometry3::from_parts(
            Translation3::from(p.coords - rot * grasp_inv.translation.vector),
            rot,
        );
        let rng_seed = mix(options.seed ^ mix(salt.wrapping_mul(1 << 20) + (d * 64 + r) as u64));
        orientations.push((t1, rng_seed));
    }
    let mut seeds = Vec::new();
    let mut failed = Vec::new();
    let passes = if options.ik_attempts > 1 { 2 } else { 1 };
    for pass in 0..passes {
        let (todo, attempts) = if pass == 0 {
            (std::mem::take(&mut orientations), 1)
        } else {
            (std::mem::take(&mut failed), options.ik_attempts)
        };
        for (t1, rng_seed) in todo {
            if seeds.len() >= options.seeds_per_candidate {
                return Ok(seeds);
            }
            let t2 = t1 * rel;
            let q1 = ik(
                problem,
                true,
                &t1,
                &ik_start(&problem.giver, &t1, &giver_start),
                attempts,
                rng_seed,
            )?;
            let q2 = match &q1 {
                Some(_) => ik(
                    problem,
                    false,
                    &t2,
                    &ik_start(&problem.taker, &t2, &taker_start),
                    attempts,
                    rng_seed ^ 1,
                )?,
                None => None,
            };
            match (q1, q2) {
                (Some(q1), Some(q2)) => {
                    let mut x = q1;
                    x.extend(q2);
                    seeds.push(x);
                }
                _ => failed.push((t1, rng_seed)),
            }
        }
    }
    Ok(seeds)
}

fn ik(
    problem: &HandoverProblem<'_>,
    giver: bool,
    tool: &Isometry3<f64>,
    start: &[f64],
    attempts: usize,
    rng_seed: u64,
) -> Result<Option<Vec<f64>>, MeetpointError> {
    let (arm, name) = if giver {
        (&problem.giver, "giver")
    } else {
        (&problem.taker, "taker")
    };
    let target = arm.base.inverse() * tool * arm.tool.inverse();
    match arm
        .kinematics
        .inverse_restarts(&target, start, attempts, rng_seed)
    {
        Ok(q) => Ok(Some(q)),
        Err(
            kinematics::KinematicsError::NoIkSolution { .. }
            | kinematics::KinematicsError::Solver { .. }
            | kinematics::KinematicsError::OutsideLimits { .. },
        ) => Ok(None),
        Err(source) => Err(MeetpointError::Kinematics { arm: name, source }),
    }
}

/// The cost of a verified pose (what the refinement minimised).
pub(crate) fn cost_of(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    target: Point3<f64>,
    x: &[f64],
) -> f64 {
    let cost = Cost::of_problem(problem, options, target);
    Evaluation::new(problem, x).map_or(f64::INFINITY, |e| cost.value(&e, None))
}

/// Re-solves the taker's IK at the pose the relation requires (from its current joints), to
/// remove what residual the optimiser left.
fn polish(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    x: &[f64],
) -> Option<Vec<f64>> {
    let n1 = problem.giver.dof();
    let (q1, q2) = x.split_at(n1);
    let t1 = problem.giver.tool_pose(q1).ok()?;
    let t2 = t1 * problem.relation.taker_in_giver();
    let q = ik(problem, false, &t2, q2, options.ik_attempts, 0).ok()??;
    let mut out = q1.to_vec();
    out.extend(q);
    Some(out)
}

/// The best verified meet point refined from the seeds at one candidate, or why none.
fn best_at(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    candidate: Candidate,
    salt: u64,
    avoid: &[Point3<f64>],
) -> Result<Result<MeetPoint, Rejection>, MeetpointError> {
    let seeds = seeds_at(problem, options, &candidate.point, salt)?;
    if seeds.is_empty() {
        return Ok(Err(Rejection::Relation));
    }
    // The seeds by their cost, best first: the refinement starts from the most promising,
    // and the others are refined only when it yields nothing verified.
    let mut seeds: Vec<(f64, Vec<f64>)> = if seeds.len() == 1 {
        seeds.into_iter().map(|x| (0.0, x)).collect()
    } else {
        seeds
            .into_iter()
            .map(|x| (cost_of(problem, options, candidate.point, &x), x))
            .collect()
    };
    seeds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut refined = 0usize;
    let mut best: Option<MeetPoint> = None;
    let mut last_rejection = Rejection::Relation;
    let mut duplicate = false;
    for (_, seed) in &seeds {
        if refined >= options.refined_seeds {
            break;
        }
        let mut verified_any = false;
        let mut tries = solver::refine(problem, options, candidate.point, seed, avoid);
        // The seed itself is a valid fallback: the refinement never makes things worse.
        if !tries.contains(seed) {
            tries.push(seed.clone());
        }
        for x in tries {
            let verified = match verify(problem, options, &x, candidate) {
                Err(Rejection::Relation) => match polish(problem, options, &x) {
                    Some(p) => verify(problem, options, &p, candidate),
                    None => Err(Rejection::Relation),
                },
                other => other,
            };
            match verified {
                Ok(mut mp) => {
                    verified_any = true;
                    if avoid
                        .iter()
                        .any(|m| (mp.position() - m).norm() < options.min_separation)
                    {
                        duplicate = true;
                        continue;
                    }
                    let mut xv = mp.q_giver.clone();
                    xv.extend_from_slice(&mp.q_taker);
                    mp.cost = cost_of(problem, options, candidate.point, &xv);
                    if best.as_ref().is_none_or(|b| mp.cost < b.cost) {
                        best = Some(mp);
                    }
                }
                Err(r) => last_rejection = worse(last_rejection, r),
            }
        }
        refined += usize::from(verified_any);
    }
    match best {
        Some(mp) => Ok(Ok(mp)),
        None if duplicate && last_rejection == Rejection::Relation => Ok(Err(Rejection::Duplicate)),
        None => Ok(Err(last_rejection)),
    }
}

/// Of two rejections, the one that says more (a pose that got as far as the clearance check
/// says more than one that missed the relation).
fn worse(a: Rejection, b: Rejection) -> Rejection {
    fn rank(r: &Rejection) -> u8 {
        match r {
            Rejection::Kinematics | Rejection::OutsideLimits | Rejection::Relation => 0,
            Rejection::BelowSupport | Rejection::InKeepOut | Rejection::Duplicate => 1,
            Rejection::NearSingular => 2,
            Rejection::Collision(_) => 3,
        }
    }
    if rank(&b) > rank(&a) { b } else { a }
}
