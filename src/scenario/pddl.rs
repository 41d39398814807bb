//! The `[pddl]` table: the task layer's files and how its symbols meet the geometry — named
//! places, PDDL names of scenario robots and objects, the predicates computed from the
//! world (`[pddl.geometric]`) and the motions each action runs (`[pddl.actions]`).
//!
//! ```toml
//! [pddl]
//! domain = "domain.pddl"
//! problem = "problem.pddl"
//! tolerance = 0.02     # m: an object stands at a place within this (default 0.02)
//! clearance = 0.015    # m: an object's lowest point above its place's surface (default 0.015)
//!
//! [pddl.names]         # PDDL name = scenario id, where they differ
//! right_arm = "movo_right"
//!
//! [pddl.places]        # support points on a surface, z up; yaw = the object's heading
//! "pos-1" = { xyz = [0.6, 0.2, 0.74] }
//!
//! [pddl.geometric]     # predicate = test over its parameters' roles
//! is_pos_reachable = { test = "reachable", args = ["place", "arm"] }
//! grocery_item_at_pos = { test = "at", args = ["place", "object"] }
//! can_hand_over = { test = "handover", args = ["giver", "taker"] }
//! obstructs = { test = "obstructs", args = ["blocker", "object"] }
//!
//! [pddl.actions]       # action = motions over its parameters' roles ("_": not used)
//! pick = { motion = "pick", args = ["arm", "object", "place"] }
//! handover = { motion = "handover", args = ["giver", "taker", "object", "_"] }
//! move_to_boiler = { motion = "carry", args = ["arm", "_", "object", "_", "place"] }
//! boil = { motion = "none", args = ["_", "_"] }
//! ```
//!
//! Motions: `pick`, `place`, `handover`, `carry` (pick and place in one action, from wherever
//! the object rests) and `none` (symbolic; a durative one still takes its duration).
use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::Isometry3;

use super::{Ctx, ScenarioError, raw};

/// What a parameter of a mapped predicate or action stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A robot (an arm).
    Arm,
    /// The arm giving an object at a handover.
    Giver,
    /// The arm taking it.
    Taker,
    /// A movable object.
    Object,
    /// An object that may be in another's way (`obstructs`).
    Blocker,
    /// A named place.
    Place,
    /// Not used by the mapping.
    Ignored,
}

impl Role {
    fn parse(s: &str) -> Option<Role> {
        Some(match s {
            "arm" => Role::Arm,
            "giver" => Role::Giver,
            "taker" => Role::Taker,
            "object" => Role::Object,
            "blocker" => Role::Blocker,
            "place" => Role::Place,
            "_" => Role::Ignored,
            _ => return None,
        })
    }
}

/// A geometric test: what makes a predicate true in the current world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeoTest {
    /// `(place, arm)`: a collision-free IK solution exists for some grasp of some object
    /// standing at the place (the hand may touch that object).
    Reachable,
    /// `(place, object)`: the object rests (not held) at the place, within the tolerance.
    At,
    /// `(place)`: no object rests at the place.
    Empty,
    /// `(place)`: some object rests at the place.
    Occupied,
    /// `(arm, object)`: the arm holds the object.
    Holds,
    /// `(arm)`: the arm holds nothing.
    Free,
    /// `(giver, taker)`: a meet point exists between the two arms where they stand, for some
    /// object (of each distinct shape and grasp set) and a pair of its distinct grasps, with
    /// the static world (the other arms and objects out of the way).
    Handover,
    /// `(blocker, object)`: both rest, and some arm that can hold the object where it rests
    /// with the blocker out of the way cannot with the blocker where it is.
    Obstructs,
}

impl GeoTest {
    const ALL: [(&'static str, GeoTest, &'static [Role]); 8] = [
        ("reachable", GeoTest::Reachable, &[Role::Place, Role::Arm]),
        ("at", GeoTest::At, &[Role::Place, Role::Object]),
        ("empty", GeoTest::Empty, &[Role::Place]),
        ("occupied", GeoTest::Occupied, &[Role::Place]),
        ("holds", GeoTest::Holds, &[Role::Arm, Role::Object]),
        ("free", GeoTest::Free, &[Role::Arm]),
        ("handover", GeoTest::Handover, &[Role::Giver, Role::Taker]),
        (
            "obstructs",
            GeoTest::Obstructs,
            &[Role::Blocker, Role::Object],
        ),
    ];

    /// The roles the test needs, each once.
    pub fn roles(self) -> &'static [Role] {
        GeoTest::ALL
            .iter()
            .find(|(_, t, _)| *t == self)
            .map(|(_, _, r)| *r)
            .unwrap_or(&[])
    }
}

/// The motions an action runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionMotion {
    /// `(arm, object, place)`: the arm picks the object (standing at the place) and holds it.
    Pick,
    /// `(arm, object, place)`: the arm puts the object it holds at the place and backs off.
    Place,
    /// `(giver, taker, object)`: the giver hands the object to the taker at a meet point.
    Handover,
    /// `(arm, object, place)`: the arm picks the object from wherever it rests, puts it at the
    /// place and backs off (a pick and a place in one action; the place may be where the
    /// object already stands: lifted and set down again).
    Carry,
    /// Symbolic only: no arm moves; a durative action still takes its duration on the clock.
    None,
}

impl ActionMotion {
    const ALL: [(&'static str, ActionMotion, &'static [Role]); 5] = [
        (
            "pick",
            ActionMotion::Pick,
            &[Role::Arm, Role::Object, Role::Place],
        ),
        (
            "place",
            ActionMotion::Place,
            &[Role::Arm, Role::Object, Role::Place],
        ),
        (
            "handover",
            ActionMotion::Handover,
            &[Role::Giver, Role::Taker, Role::Object],
        ),
        (
            "carry",
            ActionMotion::Carry,
            &[Role::Arm, Role::Object, Role::Place],
        ),
        ("none", ActionMotion::None, &[]),
    ];

    /// The roles the motion needs, each once.
    pub fn roles(self) -> &'static [Role] {
        ActionMotion::ALL
            .iter()
            .find(|(_, t, _)| *t == self)
            .map(|(_, _, r)| *r)
            .unwrap_or(&[])
    }
}

/// A predicate computed from the world.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricSpec {
    /// The PDDL predicate.
    pub predicate: String,
    /// Its test.
    pub test: GeoTest,
    /// The role of each of its parameters, in order.
    pub args: Vec<Role>,
}

/// The motions of a PDDL action.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionSpec {
    /// The PDDL action.
    pub action: String,
    /// What runs.
    pub motion: ActionMotion,
    /// The role of each of its parameters, in order.
    pub args: Vec<Role>,
}

/// The checked `[pddl]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct PddlSpec {
    /// The domain file.
    pub domain: PathBuf,
    /// The problem file.
    pub problem: PathBuf,
    /// An object stands at a place when its pose is within this (m; default 0.02).
    pub tolerance: f64,
    /// An object at a place stands this far above its surface (m; default 0.015).
    pub clearance: f64,
    /// PDDL name → scenario id, where they differ.
    pub names: BTreeMap<String, String>,
    /// Named places (support points, z up), sorted by name.
    pub places: Vec<(String, Isometry3<f64>)>,
    /// Predicates computed from geometry, sorted by name.
    pub geometric: Vec<GeometricSpec>,
    /// Actions and their motions, sorted by name.
    pub actions: Vec<ActionSpec>,
}

impl PddlSpec {
    /// The scenario id of PDDL object `name`.
    pub fn id<'a>(&'a self, name: &'a str) -> &'a str {
        self.names.get(name).map_or(name, String::as_str)
    }

    /// Place `name`'s pose.
    pub fn place(&self, name: &str) -> Option<&Isometry3<f64>> {
        self.places.iter().find(|(n, _)| n == name).map(|(_, p)| p)
    }
}

fn roles(
    ctx: &Ctx<'_>,
    place: &str,
    args: &[String],
    needed: &[Role],
) -> Result<Vec<Role>, ScenarioError> {
    let mut out = Vec::with_capacity(args.len());
    for (i, a) in args.iter().enumerate() {
        let role = Role::parse(a).ok_or_else(|| {
            ctx.err(
                format!("{place}.args[{i}]"),
                format!("unknown role '{a}' (roles: arm, giver, taker, object, blocker, place, _)"),
            )
        })?;
        out.push(role);
    }
    for r in needed {
        let n = out.iter().filter(|x| *x == r).count();
        if n != 1 {
            let name = format!("{r:?}").to_lowercase();
            return Err(ctx.err(
                format!("{place}.args"),
                format!("needs exactly one '{name}' parameter, found {n}"),
            ));
        }
    }
    if let Some(extra) = out
        .iter()
        .find(|r| **r != Role::Ignored && !needed.contains(r))
    {
        let name = format!("{extra:?}").to_lowercase();
        return Err(ctx.err(
            format!("{place}.args"),
            format!("role '{name}' is not used here (mark the parameter \"_\")"),
        ));
    }
    Ok(out)
}

pub(super) fn parse(ctx: &Ctx<'_>, p: &raw::Pddl) -> Result<PddlSpec, ScenarioError> {
    let tolerance = p.tolerance.unwrap_or(0.02);
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(ctx.err("pddl.tolerance", "must be a positive length (metres)"));
    }
    let clearance = p.clearance.unwrap_or(0.015);
    if !(clearance.is_finite() && clearance >= 0.0) {
        return Err(ctx.err("pddl.clearance", "must be a length >= 0 (metres)"));
    }
    let mut places = Vec::new();
    for (name, pose) in &p.places {
        places.push((
            name.clone(),
            ctx.raw_pose(&format!("pddl.places.{name}"), pose)?,
        ));
    }
    let mut geometric = Vec::new();
    for (pred, m) in &p.geometric {
        let place = format!("pddl.geometric.{pred}");
        if m.motion.is_some() {
            return Err(ctx.err(&place, "a predicate has a 'test', not a 'motion'"));
        }
        let name = m
            .test
            .as_deref()
            .ok_or_else(|| ctx.err(format!("{place}.test"), "missing"))?;
        let (_, test, needed) = GeoTest::ALL
            .iter()
            .find(|(n, _, _)| *n == name)
            .ok_or_else(|| {
                ctx.err(
                    format!("{place}.test"),
                    format!(
                        "unknown test '{name}' (tests: {})",
                        GeoTest::ALL.map(|t| t.0).join(", ")
                    ),
                )
            })?;
        geometric.push(GeometricSpec {
            predicate: pred.clone(),
            test: *test,
            args: roles(ctx, &place, &m.args, needed)?,
        });
    }
    let mut actions = Vec::new();
    for (action, m) in &p.actions {
        let place = format!("pddl.actions.{action}");
        if m.test.is_some() {
            return Err(ctx.err(&place, "an action has a 'motion', not a 'test'"));
        }
        let name = m
            .motion
            .as_deref()
            .ok_or_else(|| ctx.err(format!("{place}.motion"), "missing"))?;
        let (_, motion, needed) = ActionMotion::ALL
            .iter()
            .find(|(n, _, _)| *n == name)
            .ok_or_else(|| {
                ctx.err(
                    format!("{place}.motion"),
                    format!(
                        "unknown motion '{name}' (motions: {})",
                        ActionMotion::ALL.map(|t| t.0).join(", ")
                    ),
                )
            })?;
        actions.push(ActionSpec {
            action: action.clone(),
            motion: *motion,
            args: roles(ctx, &place, &m.args, needed)?,
        });
    }
    Ok(PddlSpec {
        domain: ctx.path("pddl.domain", &p.domain)?,
        problem: ctx.path("pddl.problem", &p.problem)?,
        tolerance,
        clearance,
        names: p.names.clone(),
        places,
        geometric,
        actions,
    })
}
