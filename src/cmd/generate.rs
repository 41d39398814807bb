//! `relay gen grocery --objects N --change none|object|base|both --seed S [-o DIR]
//! [--template FILE]`: a random grocery problem (scenario + PDDL problem) from the grocery
//! cell, the change applied after planning (see [`relay::generate`]). Writes
//! `DIR/grocery-N-CHANGE-S.toml` and `.pddl` (whole or not at all) and prints their paths.
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use relay::generate::{Change, feasible, grocery};
use relay::scenario::Scenario;

use crate::exit::CmdResult;

/// Arguments of `relay gen`.
#[derive(Debug, Args)]
pub struct GenArgs {
    #[command(subcommand)]
    pub what: GenWhat,
}

/// What to generate.
#[derive(Debug, Subcommand)]
pub enum GenWhat {
    /// A random grocery problem (thesis ch. 5): N items on the cell's tables, a target item
    /// and goal place, the change after planning.
    Grocery(GroceryArgs),
}

/// Arguments of `relay gen grocery`.
#[derive(Debug, Args)]
pub struct GroceryArgs {
    /// Number of items.
    #[arg(long, default_value_t = 5)]
    pub objects: usize,
    /// What changes after planning: none, object, base or both.
    #[arg(long, default_value = "object")]
    pub change: String,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output directory.
    #[arg(short = 'o', long, default_value = "target/grocery")]
    pub output: PathBuf,
    /// The cell: a scenario with places, an item catalogue and mobile base_steps.
    #[arg(long, default_value = "scenarios/grocery/grocery.toml")]
    pub template: PathBuf,
}

/// Writes `text` to `path` whole or not at all.
pub fn write_whole(path: &Path, text: &str) -> anyhow::Result<()> {
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, text).with_context(|| format!("{}: cannot write", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("{}: cannot write", path.display()))
}

/// Generates one problem into `dir`; returns the scenario's path.
pub fn generate_into(
    template: &Scenario,
    objects: usize,
    change: Change,
    seed: u64,
    dir: &Path,
) -> anyhow::Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let dir = std::fs::canonicalize(dir)?;
    let name = format!("grocery-{objects}-{}-{seed}", change.name());
    let problem = dir.join(format!("{name}.pddl"));
    let scenario = dir.join(format!("{name}.toml"));
    // Draws until the problem is feasible in its clutter (seeded: the same seed, the same
    // problem).
    let mut why = Vec::new();
    for attempt in 0..ATTEMPTS {
        let s = if attempt == 0 {
            seed
        } else {
            seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(attempt)
        };
        let g = grocery(template, objects, change, s, &problem)?;
        write_whole(&problem, &g.problem)?;
        write_whole(&scenario, &g.scenario)?;
        let loaded = Scenario::load(&scenario)?;
        match feasible(&loaded, &g)? {
            Ok(()) => return Ok(scenario),
            Err(w) => why.push(w),
        }
    }
    let _ = std::fs::remove_file(&problem);
    let _ = std::fs::remove_file(&scenario);
    bail!(
        "{}: no feasible problem with {objects} items in {ATTEMPTS} draws ({})",
        template.path.display(),
        why.join("; ")
    )
}

/// Draws of a problem before the generator gives up.
const ATTEMPTS: u64 = 20;

/// Runs `relay gen`.
pub fn run(args: &GenArgs) -> CmdResult {
    match &args.what {
        GenWhat::Grocery(a) => {
            let Some(change) = Change::parse(&a.change) else {
                bail!("--change {}: not one of none, object, base, both", a.change);
            };
            if a.objects == 0 {
                bail!("--objects 0: at least one item");
            }
            let template = Scenario::load(&a.template)?;
            let path = generate_into(&template, a.objects, change, a.seed, &a.output)?;
            println!("{}", path.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}
