//! What a subcommand says on stderr while it works: one line per stage, a bar for stages
//! that count their work (drawn only on a terminal; elsewhere the stage lines stand
//! alone), and a closing line listing the files written. The global `--quiet` silences
//! all of it; warnings and errors are not progress and still print.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::SystemTime;

static QUIET: AtomicBool = AtomicBool::new(false);

/// Sets `--quiet` for the rest of the process.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// One progress line: `shapespace: {text} …`.
pub fn stage(text: &str) {
    if !quiet() {
        eprintln!("shapespace: {text} …");
    }
}

/// A bar of `label {pos}/{len} {unit}` for a stage that counts its work; hidden under
/// `--quiet` and where stderr is not a terminal (indicatif's own rule).
pub struct Bar(Option<indicatif::ProgressBar>);

impl Bar {
    /// A bar for `unit`s (its length comes with the first [`Bar::set`]).
    pub fn new(label: &str, unit: &str) -> Bar {
        if quiet() {
            return Bar(None);
        }
        let bar = indicatif::ProgressBar::new(0);
        let template = format!("{label} {{bar:40}} {{pos}}/{{len}} {unit}");
        bar.set_style(
            indicatif::ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Bar(Some(bar))
    }

    /// `done` of `total` units.
    pub fn set(&self, done: usize, total: usize) {
        if let Some(bar) = &self.0 {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.finish();
    }
}

/// Each output's modification time (`None`: absent), taken before the command runs.
pub fn snapshot(outputs: &[&Path]) -> Vec<Option<SystemTime>> {
    outputs.iter().map(|p| modified(p)).collect()
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// The closing line: `shapespace: wrote A, B` for every output (file, or directory with
/// its file count) that exists now and did not, or has changed since `before`; nothing
/// when none was written or under `--quiet`.
pub fn wrote(outputs: &[&Path], before: &[Option<SystemTime>]) {
    if quiet() {
        return;
    }
    let listed: Vec<String> = outputs
        .iter()
        .zip(before)
        .filter(|(p, was)| modified(p).is_some_and(|now| Some(now) != **was))
        .map(|(p, _)| match std::fs::read_dir(p) {
            Ok(entries) => {
                let n = entries
                    .filter(|e| e.as_ref().is_ok_and(|e| e.path().is_file()))
                    .count();
                format!("{}/ ({n} file{})", p.display(), if n == 1 { "" } else { "s" })
            }
            Err(_) => p.display().to_string(),
        })
        .collect();
    if !listed.is_empty() {
        eprintln!("shapespace: wrote {}", listed.join(", "));
    }
}
