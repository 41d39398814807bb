//! `relay view SCENARIO PLAN.json -o PAGE.html | --png FILE [--at T]`: the plan as one
//! self-contained 3-D page ([`relay::view`]: three.js inlined, every pose computed here), or a
//! screenshot of that page at time T taken by headless Chromium (Debian's `chromium`; WebGL
//! through SwiftShader, no GPU needed). Exit 0 when written, 2 on bad input (one line naming
//! the file and what is wrong) or when Chromium is missing or fails; nothing is written half.
use std::path::PathBuf;
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow, bail};
use clap::{ArgGroup, Args};
use relay::planfile::PlanFile;
use relay::scenario::Scenario;
use relay::svg::write_whole;
use relay::view::{DEFAULT_RATE, ViewError, ViewOptions, chromium_command, frames, page};

use crate::exit::CmdResult;

/// How long Chromium may take for one screenshot.
const CHROMIUM_TIMEOUT: Duration = Duration::from_secs(120);

/// Arguments of `relay view`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("out").required(true).multiple(true).args(["output", "png"])))]
pub struct ViewArgs {
    /// The scenario file (TOML) the plan was made for.
    pub scenario: PathBuf,
    /// The plan file (JSON, as `relay plan` writes it).
    pub plan: PathBuf,
    /// Write the page here (one HTML file that opens offline: play/pause, time slider, speed,
    /// every arm's colour and current primitive task; drag to turn the view).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Write a screenshot of the page here (PNG), taken by headless Chromium (`chromium` on
    /// the PATH, or the program `RELAY_CHROMIUM` names).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// The time the screenshot shows (seconds from the plan's start, 0 to the makespan).
    #[arg(long, requires = "png", default_value_t = 0.0)]
    pub at: f64,
    /// Size of the screenshot in pixels, WIDTHxHEIGHT.
    #[arg(long, requires = "png", default_value = "1024x640", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Frames per second of the poses written into the page.
    #[arg(long, default_value_t = DEFAULT_RATE)]
    pub rate: f64,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{s}' is not WIDTHxHEIGHT (e.g. 1024x640, each 16 to 8192)");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if (16..=8192).contains(&w) && (16..=8192).contains(&h) {
        Ok((w, h))
    } else {
        Err(bad())
    }
}

/// Runs `relay view`.
pub fn run(args: &ViewArgs) -> CmdResult {
    let scenario = Scenario::load(&args.scenario)?;
    let plan = PlanFile::read(&args.plan)?;
    let data = frames(&scenario, &plan, &ViewOptions { rate: args.rate }).map_err(|e| match e {
        ViewError::BadPlan { .. } | ViewError::NotAnObstacleEvent { .. } => {
            anyhow!("{}: {e}", args.plan.display())
        }
        ViewError::BadRate(_) | ViewError::TooManyFrames { .. } => anyhow!("--rate: {e}"),
        other => anyhow::Error::new(other),
    })?;
    if args.png.is_some() && !(args.at.is_finite() && (0.0..=data.makespan).contains(&args.at)) {
        bail!(
            "--at: {} is not a time of the plan (0 to its makespan, {} s)",
            args.at,
            data.makespan
        );
    }
    let html = page(&data);
    // The screenshot first: when Chromium fails, neither file is written.
    let shot = match &args.png {
        Some(png) => {
            let started = Instant::now();
            Some((
                png,
                screenshot(&html, args.at, args.size)?,
                started.elapsed(),
            ))
        }
        None => None,
    };
    if let Some(out) = &args.output {
        write_whole(out, html.as_bytes())?;
        eprintln!(
            "view: {} ({} KB, {} frames at {} Hz, {} bodies)",
            out.display(),
            html.len() / 1024,
            data.frames,
            data.rate,
            data.bodies.len()
        );
    }
    if let Some((png, bytes, took)) = shot {
        write_whole(png, &bytes)?;
        eprintln!(
            "view: {} at t={} s ({} KB, Chromium took {:.1} s)",
            png.display(),
            args.at,
            bytes.len() / 1024,
            took.as_secs_f64()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// A temporary directory of this process, removed when dropped.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The page at time `at`, rendered by headless Chromium into a PNG of `size` pixels.
fn screenshot(html: &str, at: f64, (w, h): (u32, u32)) -> anyhow::Result<Vec<u8>> {
    let dir = TempDir(std::env::temp_dir().join(format!(
        "relay-view-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos())
    )));
    std::fs::create_dir_all(&dir.0)
        .with_context(|| format!("{}: cannot create", dir.0.display()))?;
    let page_path = dir.0.join("page.html");
    std::fs::write(&page_path, html)
        .with_context(|| format!("{}: cannot write", page_path.display()))?;
    let shot = dir.0.join("shot.png");
    let mut cmd = chromium_command(&dir.0.join("profile"));
    cmd.arg(format!("--window-size={w},{h}"))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!(
            "file://{}#t={at}&size={w}x{h}",
            page_path.display()
        ));
    let output = run_chromium(cmd)?;
    let bytes = std::fs::read(&shot).map_err(|_| {
        anyhow!(
            "chromium wrote no screenshot (exit {}): {}",
            output.status,
            last_lines(&output.stderr)
        )
    })?;
    if !bytes.starts_with(b"\x89PNG") {
        bail!("chromium's screenshot is not a PNG");
    }
    Ok(bytes)
}

/// Runs Chromium to the end (killed after [`CHROMIUM_TIMEOUT`]); a missing Chromium is an error
/// that says how to install it.
fn run_chromium(mut cmd: Command) -> anyhow::Result<std::process::Output> {
    let program = cmd.get_program().to_string_lossy().into_owned();
    let child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                anyhow!(
                    "{program}: not found: --png needs headless Chromium (Debian's `chromium`, \
                     installed by scripts/setup.sh; or set RELAY_CHROMIUM to its path)"
                )
            } else {
                anyhow!("{program}: cannot start: {e}")
            }
        })?;
    let id = child.id();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    match rx.recv_timeout(CHROMIUM_TIMEOUT) {
        Ok(output) => Ok(output.with_context(|| format!("{program}: failed"))?),
        Err(_) => {
            // Ends only the process this command started, by its id.
            let _ = Command::new("kill").arg(id.to_string()).status();
            bail!(
                "{program}: no screenshot after {} s",
                CHROMIUM_TIMEOUT.as_secs()
            )
        }
    }
}

/// The last lines of what a program printed (for an error message).
fn last_lines(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let lines: Vec<&str> = text.lines().rev().take(3).collect();
    lines.into_iter().rev().collect::<Vec<_>>().join(" | ")
}
