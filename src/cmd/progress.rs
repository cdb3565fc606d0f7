//! A resumable batch of trials (`study`, `ablate`): [`run_batch`] runs the trials a results
//! directory lacks and records each as it finishes, with a progress bar on stderr (trials done,
//! trials failed, elapsed time, ETA) drawn while stdout is a terminal. Otherwise (a batch
//! engine's log, a pipe) there is no bar, and each finished trial is one line on stderr.

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeSet;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use testbed::results_log::{Keyed, LogError, Manifest, ResultsLog, read_results};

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

/// How a batch's trials run: `run(todo, keep_going, on_done)` runs the trials `todo`, starting
/// one only while `keep_going()`, and calls `on_done` with each record as it finishes.
pub type RunTrials<'a, R, K> =
    &'a dyn Fn(&[K], &(dyn Fn() -> bool + Sync), &(dyn Fn(R) + Sync)) -> anyhow::Result<()>;

/// Runs the resumable batch `batch` (this run's shard of it, in batch order) into the results
/// directory `out` described by `manifest`: opens it ([`ResultsLog::open`]: the trials already
/// there are skipped), runs the rest with `run` and a progress bar (`failed` and `describe` say
/// how each record counts and reads), appends each record as it finishes, and returns every
/// record of the directory as read back from it. `label` heads the first line on stderr.
pub fn run_batch<R>(
    out: &Path,
    manifest: &Manifest,
    batch: &[R::Key],
    label: &str,
    run: RunTrials<'_, R, R::Key>,
    failed: &(dyn Fn(&R) -> bool + Sync),
    describe: &(dyn Fn(&R) -> String + Sync),
) -> anyhow::Result<Vec<R>>
where
    R: Keyed + Serialize + DeserializeOwned,
{
    let keys: BTreeSet<R::Key> = batch.iter().cloned().collect();
    let (log, done) = ResultsLog::open::<R>(out, manifest, &keys)?;
    let done: BTreeSet<R::Key> = done.iter().map(Keyed::key).collect();
    let todo: Vec<R::Key> = batch
        .iter()
        .filter(|k| !done.contains(k))
        .cloned()
        .collect();
    eprintln!(
        "{label}; shard {}: {} trials, {} already in {}, {} to run on {} threads",
        manifest.shard,
        batch.len(),
        done.len(),
        out.display(),
        todo.len(),
        rayon::current_num_threads()
    );
    let progress = BatchProgress::new(todo.len());
    let write_error: Mutex<Option<LogError>> = Mutex::new(None);
    let keep_going = || write_error.lock().is_ok_and(|e| e.is_none());
    let ran = run(&todo, &keep_going, &|rec| {
        if let Err(e) = log.append(&rec)
            && let Ok(mut slot) = write_error.lock()
        {
            slot.get_or_insert(e);
        }
        progress.trial_done(failed(&rec), &describe(&rec));
    });
    let (n_ran, n_failed, wall_s) = progress.finish();
    ran?;
    if let Some(e) = write_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e).context(
            "recording a finished trial (the trials recorded before are kept; rerun to go on)",
        );
    }
    eprintln!(
        "ran {n_ran} trials ({n_failed} failed) in {wall_s:.1} s wall, {:.3} trials/s",
        n_ran as f64 / wall_s.max(1e-9)
    );
    let (_, records) = read_results::<R>(out)?;
    drop(log);
    if !manifest.shard.is_all() {
        println!(
            "shard {}: {} of its {} trials in {}; once every shard has finished: inspect merge DIR... --out OUT",
            manifest.shard,
            records.len(),
            batch.len(),
            out.display()
        );
    }
    Ok(records)
}
