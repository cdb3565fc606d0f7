//! Progress of a batch of trials (`study`, `ablate`): a bar on stderr with the trials done,
//! the trials failed, the elapsed time and the ETA, drawn while stdout is a terminal. Otherwise
//! (a batch engine's log, a pipe) there is no bar, and each finished trial is one line on stderr.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Progress of the trials a run has to do.
pub struct BatchProgress {
    bar: Option<ProgressBar>,
    total: usize,
    done: AtomicUsize,
    failed: AtomicUsize,
    start: Instant,
}

impl BatchProgress {
    /// Progress over `total` trials to run.
    pub fn new(total: usize) -> Self {
        let bar = std::io::stdout().is_terminal().then(|| {
            let style = ProgressStyle::with_template(
                "[{bar:30}] {pos}/{len} trials, {msg} failed  elapsed {elapsed_precise}  ETA {eta_precise}",
            )
            .expect("a valid template")
            .progress_chars("#>.");
            let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
            bar.set_style(style);
            bar.set_message("0");
            bar
        });
        Self {
            bar,
            total,
            done: AtomicUsize::new(0),
            failed: AtomicUsize::new(0),
            start: Instant::now(),
        }
    }

    /// Counts a finished trial; `line` describes it (printed when there is no bar).
    pub fn trial_done(&self, failed: bool, line: &str) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let n_failed = self
            .failed
            .fetch_add(usize::from(failed), Ordering::Relaxed)
            + usize::from(failed);
        match &self.bar {
            Some(bar) => {
                bar.set_message(n_failed.to_string());
                bar.inc(1);
            }
            None => eprintln!(
                "[{done}/{}] {line}{}",
                self.total,
                if failed { "  (failed)" } else { "" }
            ),
        }
    }

    /// Ends the bar; returns the trials done and failed, and the wall time, s.
    pub fn finish(&self) -> (usize, usize, f64) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
        (
            self.done.load(Ordering::Relaxed),
            self.failed.load(Ordering::Relaxed),
            self.start.elapsed().as_secs_f64(),
        )
    }
}
