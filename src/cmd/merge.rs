//! `inspect merge DIR... --out OUT`: combines the results directories of the shards of one
//! `inspect study`, `inspect ablate` or `inspect sweep` (`--shard I/N`, I = 0..N-1) into `OUT`,
//! as one unsharded run would have made it: `OUT/results.jsonl` (every trial, in key order),
//! `OUT/manifest.json` (shard 0/1), and the same summaries, figures and tables, byte for byte
//! where the unsharded run's are deterministic (`summary.json`, `study.svg`, `ablation.json`,
//! `ablation.svg`, `sweep.svg`, and `sweep.json` but for its `timing` object, which, like the
//! study's `timing.json`, is computed the same way from the shards' wall-clock figures).
//! `--require` of a sweep is not recorded in its results: check it on the merged `sweep.json`.
//!
//! Refused, with the reason: directories of different commands or arguments, a shard missing
//! or given twice, a shard that has not finished (a torn last line, or trials missing), a trial
//! in two shards, and an `OUT` that holds results of other arguments.

use anyhow::{Context, bail};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use testbed::ablation::{AblationConfig, AblationRecord, report_from_records};
use testbed::results_log::{
    Keyed, MANIFEST_FILE, Manifest, RESULTS_FILE, read_results, write_atomically,
};
use testbed::shard::Shard;
use testbed::study::{TrialRecord, batch_keys, layout_of};
use testbed::sweep::{SweepConfig, SweepRecord, trial_keys};

/// Arguments of `inspect merge`.
#[derive(clap::Args)]
pub struct Args {
    /// Results directories of the shards (every shard I/N of one run, in any order).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

/// Reads and checks the shards' manifests: one command, one set of arguments, every shard of
/// `0..N` exactly once. Returns the first manifest.
fn check_manifests(dirs: &[PathBuf]) -> anyhow::Result<Manifest> {
    let mut manifests = Vec::with_capacity(dirs.len());
    for d in dirs {
        let m = Manifest::read(d)?.with_context(|| {
            format!(
                "{}: no {MANIFEST_FILE}: not a results directory of `inspect study`, `inspect ablate` or `inspect sweep`",
                d.display()
            )
        })?;
        manifests.push(m);
    }
    let first = manifests[0].clone();
    let mut by_index: BTreeMap<usize, &Path> = BTreeMap::new();
    for (d, m) in dirs.iter().zip(&manifests) {
        let same = Manifest {
            shard: first.shard,
            ..m.clone()
        };
        if same != first {
            bail!(
                "{} and {} hold different runs ({}): merge only the shards of one run",
                dirs[0].display(),
                d.display(),
                first.differences(&same)
            );
        }
        if m.shard.count != first.shard.count {
            bail!(
                "{} is shard {} but {} is shard {}: merge only the shards of one run",
                dirs[0].display(),
                first.shard,
                d.display(),
                m.shard
            );
        }
        if let Some(other) = by_index.insert(m.shard.index, d) {
            bail!(
                "shard {} is given twice: {} and {}",
                m.shard,
                other.display(),
                d.display()
            );
        }
    }
    let n = first.shard.count;
    let missing: Vec<String> = (0..n)
        .filter(|i| !by_index.contains_key(i))
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "shard{} {} missing: give the results directory of every shard 0/{n} to {}/{n}",
            if missing.len() == 1 { " is" } else { "s are" },
            missing.join(", "),
            n - 1
        );
    }
    Ok(first)
}

/// Every record of the shards `dirs`, checked against the run's trials `batch` (in batch
/// order): no trial twice, none missing. Returns them in key order.
fn gather<T: DeserializeOwned + Keyed>(
    dirs: &[PathBuf],
    batch: &[T::Key],
    count: usize,
) -> anyhow::Result<Vec<T>> {
    let mut all: BTreeMap<T::Key, (T, &Path)> = BTreeMap::new();
    for d in dirs {
        let (_, records) = read_results::<T>(d)?;
        for r in records {
            if let Some((_, other)) = all.get(&r.key()) {
                bail!(
                    "trial {} is in {} and in {}: merge only the shards of one run",
                    r.key(),
                    other.display(),
                    d.display()
                );
            }
            all.insert(r.key(), (r, d.as_path()));
        }
    }
    let missing: Vec<(usize, &T::Key)> = batch
        .iter()
        .enumerate()
        .filter(|(_, k)| !all.contains_key(*k))
        .collect();
    if let Some((k, key)) = missing.first() {
        bail!(
            "the shards lack {} of the run's {} trials, e.g. {key} of shard {}/{count}: run that shard again with the same arguments to finish it",
            missing.len(),
            batch.len(),
            k % count
        );
    }
    if all.len() != batch.len() {
        bail!("the shards hold trials that are not the run's: merge only the shards of one run");
    }
    Ok(all.into_values().map(|(r, _)| r).collect())
}

/// Writes `OUT/manifest.json` (shard 0/1) and `OUT/results.jsonl` (`records`, one a line),
/// refusing an `OUT` that holds results of other arguments.
fn write_merged<T: Serialize>(
    out: &Path,
    manifest: &Manifest,
    records: &[T],
) -> anyhow::Result<()> {
    let merged = Manifest {
        shard: Shard::ALL,
        ..manifest.clone()
    };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    if let Some(there) = Manifest::read(out)?
        && there != merged
    {
        bail!(
            "{}: holds results of other arguments ({}); give another --out",
            out.display(),
            there.differences(&merged)
        );
    }
    let mut lines = String::new();
    for r in records {
        lines += &serde_json::to_string(r).context("serialising a record")?;
        lines.push('\n');
    }
    write_atomically(&out.join(RESULTS_FILE), lines.as_bytes())?;
    let json = serde_json::to_string_pretty(&merged).context("serialising the manifest")? + "\n";
    write_atomically(&out.join(MANIFEST_FILE), json.as_bytes())?;
    Ok(())
}

/// Runs `inspect merge`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let manifest = check_manifests(&args.dirs)?;
    let count = manifest.shard.count;
    let bad_args = || {
        anyhow::anyhow!(
            "{}: its {MANIFEST_FILE} does not hold the arguments of `inspect {}`",
            args.dirs[0].display(),
            manifest.kind
        )
    };
    match manifest.kind.as_str() {
        super::study::KIND => {
            let (sizes, seeds, plans) = layout_of(&manifest.args).ok_or_else(bad_args)?;
            let batch = batch_keys(&sizes, seeds, &plans);
            let records: Vec<TrialRecord> = gather(&args.dirs, &batch, count)?;
            write_merged(&args.out, &manifest, &records)?;
            // The summaries are built from the records as read back, as a run builds its own.
            let (_, records) = read_results::<TrialRecord>(&args.out)?;
            super::study::write_outputs(&args.out, &manifest.args, &records)?;
        }
        super::ablate::KIND => {
            let cfg = AblationConfig::from_args(&manifest.args).ok_or_else(bad_args)?;
            let records: Vec<AblationRecord> = gather(&args.dirs, &cfg.trial_keys(), count)?;
            write_merged(&args.out, &manifest, &records)?;
            let (_, records) = read_results::<AblationRecord>(&args.out)?;
            let report = report_from_records(&cfg, &records).ok_or_else(bad_args)?;
            super::ablate::write_outputs(&args.out, &report)?;
        }
        super::sweep::KIND => {
            let cfg = SweepConfig::from_args(&manifest.args).ok_or_else(bad_args)?;
            let cells = cfg
                .cells()
                .with_context(|| format!("{}: the recorded arguments", args.dirs[0].display()))?;
            let records: Vec<SweepRecord> = gather(&args.dirs, &trial_keys(&cells), count)?;
            write_merged(&args.out, &manifest, &records)?;
            let (_, records) = read_results::<SweepRecord>(&args.out)?;
            super::sweep::write_outputs(&args.out, &manifest.args, &cfg, &cells, &records)?;
        }
        other => bail!(
            "{}: results of `inspect {other}`, which merge does not know",
            args.dirs[0].display()
        ),
    }
    println!(
        "merged {} shard{} into {}",
        count,
        if count == 1 { "" } else { "s" },
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
