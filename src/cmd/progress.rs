//! Progress on stderr for commands that may run longer than a couple of seconds: indicatif
//! bars drawn only when stderr is a terminal, and never under `--json` (whose stdout a machine
//! reads, often with stderr on the same terminal).
use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

/// True if progress is to be drawn: not `--json`, and stderr is a terminal.
fn shown(json: bool) -> bool {
    !json && std::io::stderr().is_terminal()
}

/// A bar over `len` steps labelled `message` (hidden unless [`shown`]).
pub fn bar(len: usize, message: String, json: bool) -> ProgressBar {
    if !shown(json) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64).with_style(
        ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} [{elapsed}]")
            .expect("a valid template"),
    );
    bar.set_message(message);
    bar
}

/// A spinner with the elapsed time, for one long step whose parts are not counted (hidden
/// unless [`shown`]).
pub fn spinner(message: String, json: bool) -> ProgressBar {
    if !shown(json) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new_spinner().with_style(
        ProgressStyle::with_template("{spinner} {msg} [{elapsed}]").expect("a valid template"),
    );
    bar.set_message(message);
    bar.enable_steady_tick(Duration::from_millis(100));
    bar
}
