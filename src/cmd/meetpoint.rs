//! `relay meetpoint SCENARIO --object ID --from ARM --to ARM [--k N] [--grasps G1,G2]
//! [--seed S] [--json]`: where robot `--from` can hand the object to robot `--to`, in the
//! scenario's initial state (the other arms where they start): for each pair of distinct
//! grasps (hands facing first), verified meet points — the object's pose and both arms'
//! joints — from `meetpoint::k_best` with the motion scene as the clearance check. Exit 0
//! with at least one, 1 with none (the search's explanation per grasp pair), 2 on bad input.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use relay::pipeline::{PlanError, meet_points};
use relay::planfile::PoseJson;
use relay::scenario::Scenario;

use crate::exit::{CmdResult, EXIT_NO_PLAN};

/// Arguments of `relay meetpoint`.
#[derive(Debug, Args)]
pub struct MeetpointArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The object handed over.
    #[arg(long)]
    pub object: String,
    /// The robot that gives it.
    #[arg(long)]
    pub from: String,
    /// The robot that takes it.
    #[arg(long)]
    pub to: String,
    /// Meet points wanted (at least 5 cm apart within a grasp pair).
    #[arg(long, default_value_t = 1, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub k: usize,
    /// Only this pair of grasps: the giver's, the taker's.
    #[arg(long, value_delimiter = ',', num_args = 1)]
    pub grasps: Option<Vec<String>>,
    /// The seed of the search.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// One JSON line `{"type":"meet_points","data":{"object","from","to","meet_points":[{
    /// "grasp_from","grasp_to","object_pose","q_from","q_to","residual_m","residual_rad",
    /// "manipulability","clearance"}],"explanations":[..]}}`.
    #[arg(long)]
    pub json: bool,
}

/// Runs `relay meetpoint`.
pub fn run(args: &MeetpointArgs) -> CmdResult {
    let scenario = Scenario::load(&args.scenario)?;
    let grasps = match args.grasps.as_deref() {
        None => None,
        Some([a, b]) => Some((a.as_str(), b.as_str())),
        Some(_) => anyhow::bail!("--grasps: give two grasp ids, the giver's and the taker's"),
    };
    let (found, why) = match meet_points(
        &scenario,
        &args.object,
        &args.from,
        &args.to,
        grasps,
        args.k,
        args.seed,
    ) {
        Ok(r) => r,
        Err(e @ PlanError::Scenario(_)) => return Err(e.into()),
        Err(e) => return Err(anyhow::anyhow!("{}: {e}", args.scenario.display())),
    };
    let mut out = std::io::stdout().lock();
    if args.json {
        let mps: Vec<serde_json::Value> = found
            .iter()
            .map(|h| {
                let m = &h.meet_point;
                serde_json::json!({
                    "grasp_from": h.grasp_from,
                    "grasp_to": h.grasp_to,
                    "object_pose": PoseJson::from(&m.object),
                    "q_from": m.q_giver,
                    "q_to": m.q_taker,
                    "residual_m": m.residual_m,
                    "residual_rad": m.residual_rad,
                    "manipulability": m.manipulability,
                    "clearance": if m.clearance.is_finite() { Some(m.clearance) } else { None },
                })
            })
            .collect();
        let data = serde_json::json!({
            "object": args.object,
            "from": args.from,
            "to": args.to,
            "meet_points": mps,
            "explanations": why,
        });
        crate::json::line(&mut out, "meet_points", data)?;
    } else {
        for h in &found {
            let m = &h.meet_point;
            let p = m.position();
            writeln!(
                out,
                "{} -> {} (grasps {} / {}): object at [{:.3}, {:.3}, {:.3}], residual {:.1e} m / {:.1e} rad, manipulability {:.3} / {:.3}",
                args.from,
                args.to,
                h.grasp_from,
                h.grasp_to,
                p.x,
                p.y,
                p.z,
                m.residual_m,
                m.residual_rad,
                m.manipulability[0],
                m.manipulability[1]
            )?;
            writeln!(out, "  q_from {:?}", round(&m.q_giver))?;
            writeln!(out, "  q_to   {:?}", round(&m.q_taker))?;
        }
        if found.is_empty() {
            for w in &why {
                writeln!(out, "no meet point: {w}")?;
            }
        }
    }
    Ok(if found.is_empty() {
        ExitCode::from(EXIT_NO_PLAN)
    } else {
        ExitCode::SUCCESS
    })
}

fn round(q: &[f64]) -> Vec<f64> {
    q.iter().map(|v| (v * 1e4).round() / 1e4).collect()
}
