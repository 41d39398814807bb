//! Centralised planning ([`plan_centralised`]): one OMPL problem over the composite space of
//! the arms, all moving at once — the baseline prioritised planning is compared with.
use std::sync::Arc;

use crate::planning::{Movers, planner_for, solve};
use crate::scene::{Scene, SceneError};
use crate::{Goal, Path, Planner, PlannerConfig, Solution};

/// A centralised plan: one path in the composite space of `robots` (their joint vectors
/// concatenated in this order), all arms moving at once.
#[derive(Debug, Clone, PartialEq)]
pub struct CentralisedPlan {
    /// The arms, in the order of the composite vector.
    pub robots: Vec<String>,
    /// Each arm's number of joints.
    pub dofs: Vec<usize>,
    /// The solve over the composite space.
    pub solution: Solution,
}

impl CentralisedPlan {
    /// The exact composite path split into one path per arm (same number of states), if the
    /// solve found one.
    pub fn split(&self) -> Option<Vec<Path>> {
        let path = self.solution.outcome.exact_path()?;
        let mut out = Vec::new();
        let mut at = 0;
        for &n in &self.dofs {
            let data: Vec<f64> = path.states().flat_map(|q| q[at..at + n].to_vec()).collect();
            out.push(Path::from_flat(n, data)?);
            at += n;
        }
        Some(out)
    }
}

/// Plans `robots` together from their current configurations to the joint goals `goals`
/// (one per robot) in one OMPL problem over their composite space, OMPL's `CompoundStateSpace`
/// of one real-vector space per arm (see the module docs): the
/// baseline the prioritised planner is compared with. Validity is
/// [`Scene::is_valid_together`]; edges are checked whole in one call into Rust
/// ([`Scene::check_motion_together`] at the world's edge resolution). With an edge tolerance
/// every edge of the returned path is proven free
/// ([`Scene::check_motion_together_certified`]); an edge that is not is re-planned and spliced
/// in, else the query is planned again with the next seed (up to four attempts within the
/// time limit), else the outcome is [`crate::PlanOutcome::Timeout`] — the procedure of every
/// query of the crate's planning layer.
pub fn plan_centralised(
    scene: &Arc<Scene>,
    robots: &[&str],
    goals: &[Vec<f64>],
    config: &PlannerConfig,
) -> Result<CentralisedPlan, SceneError> {
    let idx = scene.group_indices(robots)?;
    if goals.len() != robots.len() {
        return Err(SceneError::InvalidArgument(format!(
            "{} robots but {} goals",
            robots.len(),
            goals.len()
        )));
    }
    let mut start = Vec::new();
    let mut goal = Vec::new();
    let mut dofs = Vec::new();
    for ((&r, id), g) in idx.iter().zip(robots).zip(goals) {
        let q = scene.configuration_index(r);
        // The scene's check names the robot and what is wrong with the goal.
        scene.is_valid(id, g)?;
        start.extend_from_slice(q);
        goal.extend_from_slice(g);
        dofs.push(q.len());
    }
    let solution = solve(
        scene,
        &Movers::group(idx, Vec::new()),
        &start,
        Goal::State(goal),
        config,
    )?;
    Ok(CentralisedPlan {
        robots: robots.iter().map(|s| (*s).to_owned()).collect(),
        dofs,
        solution,
    })
}

/// The planner [`plan_centralised`] solves with, before its start and goal are set: `config`'s
/// planner over OMPL's `CompoundStateSpace` of `robots` (one real-vector part per arm, with
/// its joint bounds, in this order; [`Planner::parts`] gives their joint counts), validity
/// [`Scene::is_valid_together`] with the other robots where they stand, whole edges checked
/// in one call at the world's edge resolution.
pub fn centralised_planner(
    scene: &Arc<Scene>,
    robots: &[&str],
    config: &PlannerConfig,
) -> Result<Planner, SceneError> {
    let idx = scene.group_indices(robots)?;
    planner_for(scene, &Movers::group(idx, Vec::new()), config)
}
