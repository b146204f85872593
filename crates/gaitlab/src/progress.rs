//! Progress bars for long work (rate and ETA), drawn from the library's
//! [`Progress`] calls; quiet when asked (JSON output, tests).

use std::sync::Mutex;

use gait_runs::progress::Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Draws one bar per stage on standard error; notes go there too.
pub struct Bars {
    quiet: bool,
    bar: Mutex<Option<ProgressBar>>,
}

impl Bars {
    /// Bars, hidden when `quiet`.
    pub fn new(quiet: bool) -> Bars {
        Bars {
            quiet,
            bar: Mutex::new(None),
        }
    }
}

/// A bar of `len` units named `unit`; hidden when `quiet`.
pub fn bar(len: u64, what: &str, unit: &str, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if quiet {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    let template =
        format!("{what:>12} [{{bar:30}}] {{pos}}/{{len}} {unit} {{per_sec}} ETA {{eta}} {{msg}}");
    bar.set_style(
        ProgressStyle::with_template(&template)
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar
}

impl Progress for Bars {
    fn stage(&self, what: &str, total: u64, unit: &str) {
        let new = bar(total, what, unit, self.quiet);
        if let Some(old) = self.bar.lock().expect("bar lock").replace(new) {
            old.finish_and_clear();
        }
    }

    fn inc(&self, n: u64) {
        if let Some(b) = self.bar.lock().expect("bar lock").as_ref() {
            b.inc(n);
        }
    }

    fn finish(&self) {
        if let Some(b) = self.bar.lock().expect("bar lock").take() {
            b.finish_and_clear();
        }
    }

    fn note(&self, line: &str) {
        if !self.quiet {
            match self.bar.lock().expect("bar lock").as_ref() {
                Some(b) => b.suspend(|| eprintln!("{line}")),
                None => eprintln!("{line}"),
            }
        }
    }
}
