//! Durative actions: compressed into one operator (start and end effects applied at once;
//! `over all`/`at end` conditions that the start effects achieve are dropped), keeping their
//! timed parts for the scheduler. Reachability runs over the snap actions (start and end).

use super::compile::Schema;
use super::dnf::consistent;
use super::operators::{FlatEffect, GroundAction, GroundEffect};
use super::{Grounder, Lit};
use crate::error::Error;

/// The timed parts of a compressed durative action, over grounder atom ids.
#[derive(Debug)]
pub(super) struct GroundTimedParts {
    pub(super) duration: f64,
    /// `at start` conditions.
    pub(super) start: Vec<Lit>,
    /// `over all` conditions.
    pub(super) overall: Vec<Lit>,
    /// `at end` conditions.
    pub(super) end: Vec<Lit>,
    pub(super) start_add: Vec<u32>,
    pub(super) start_del: Vec<u32>,
    pub(super) end_add: Vec<u32>,
    pub(super) end_del: Vec<u32>,
}

/// The added (`add`) or deleted atoms of flattened effects, sorted, without duplicates.
fn atoms_of(v: &[FlatEffect], add: bool) -> Vec<u32> {
    let mut r: Vec<u32> = v
        .iter()
        .filter(|x| x.2 == add)
        .filter_map(|x| x.1)
        .collect();
    r.sort_unstable();
    r.dedup();
    r
}

impl Grounder<'_> {
    /// Instantiates the durative schema `s` (index `si`) under the full binding `b` (its slots
    /// already sized) as one compressed ground action.
    pub(super) fn fire_durative(
        &mut self,
        s: &Schema,
        si: usize,
        mut b: Vec<u32>,
    ) -> Result<(), Error> {
        let Some(ds) = &s.durative else {
            return Ok(());
        };
        let name = self.action_name(s, &b);
        let gs = self.instantiate(&ds.start, &mut b, true);
        let go = self.instantiate(&ds.overall, &mut b, true);
        let ge = self.instantiate(&ds.end, &mut b, true);
        let statics = std::mem::take(&mut self.static_hits);
        let (Some(start), Some(overall), Some(end)) = (
            self.single_conjunction(&gs, &name)?,
            self.single_conjunction(&go, &name)?,
            self.single_conjunction(&ge, &name)?,
        ) else {
            return Ok(());
        };
        let mut se = Vec::new();
        let mut ee = Vec::new();
        let mut cost = 0.0;
        self.flatten_effect(&ds.start_eff, &mut b, &[vec![]], &mut se, &mut cost, false)?;
        self.flatten_effect(&ds.end_eff, &mut b, &[vec![]], &mut ee, &mut cost, false)?;
        let (start_add, start_del, end_add, end_del) = (
            atoms_of(&se, true),
            atoms_of(&se, false),
            atoms_of(&ee, true),
            atoms_of(&ee, false),
        );
        let duration = self.evaluate_num(&ds.duration, &b)?;
        if !(duration >= 0.0 && duration.is_finite()) {
            return Err(Error::Grounding(format!(
                "durative action ({name}) has duration {duration}"
            )));
        }
        // compressed action
        let achieved = |l: &Lit| {
            if l.1 {
                start_add.contains(&l.0)
            } else {
                start_del.contains(&l.0)
            }
        };
        let mut pre: Vec<Lit> = start.clone();
        pre.extend(overall.iter().chain(end.iter()).filter(|l| !achieved(l)));
        let Some(pre) = consistent(pre) else {
            return Ok(());
        };
        let mut add: Vec<u32> = end_add
            .iter()
            .copied()
            .chain(start_add.iter().filter(|a| !end_del.contains(a)).copied())
            .collect();
        add.sort_unstable();
        add.dedup();
        let mut del: Vec<u32> = end_del
            .iter()
            .chain(start_del.iter())
            .copied()
            .filter(|d| !add.contains(d))
            .collect();
        del.sort_unstable();
        del.dedup();
        // the start snap action can happen once its own conditions are reachable: its
        // adds may be what a concurrent action needs to give this action's end
        // conditions (a cycle the compressed precondition cannot see)
        if self.relaxed_ok(&start) {
            for &a in &start_add {
                self.reach(a);
            }
        }
        if !self.relaxed_ok(&pre) {
            self.pending_pre
                .push((si, b[..s.params.len()].to_vec(), vec![]));
            return Ok(());
        }
        // Reachability runs over snap actions: an `at start` add that the action's own
        // end deletes (a fact true only while it runs, e.g. a lit match) is missing
        // from the compressed action but reachable for actions running concurrently.
        for &a in add.iter().chain(&start_add) {
            self.reach(a);
        }
        let cost = self.checked_cost(cost, &name)?;
        self.actions.push(GroundAction {
            name,
            pre,
            effects: vec![GroundEffect {
                cond: vec![],
                add,
                del,
            }],
            cost,
            statics,
            temporal: Some(GroundTimedParts {
                duration,
                start,
                overall,
                end,
                start_add,
                start_del,
                end_add,
                end_del,
            }),
        });
        Ok(())
    }
}
