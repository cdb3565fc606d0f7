//! `inspect study`, `--shard I/N` and `inspect merge` (issue 17): a small study run unsharded and
//! as 3 shards then merged gives byte-identical `summary.json` and `study.svg`; a study whose
//! `results.jsonl` is cut in the middle of a line resumes to the same bytes; the ablation's
//! shards merge to the unsharded `ablation.json`; bad arguments are refused with the fix.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("inspect_study_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn inspect(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args(args)
        .output()
        .expect("the inspect binary runs")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The small study: 2 and 3 targets, 2 seeds, MIP and naive: 8 trials of at most 6 s simulated.
fn study(out: &Path, extra: &[&str]) -> Output {
    let out = out.to_str().unwrap();
    let mut args = vec![
        "study",
        "--targets",
        "2,3",
        "--seeds",
        "2",
        "--max-time",
        "6",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    inspect(&args)
}

fn read(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn shards_merged_and_a_torn_run_resumed_give_the_unsharded_bytes() {
    let base = dir("shards");
    let whole = base.join("whole");
    let o = study(&whole, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for part in ["Table I", "paper:", "Execution time", "MIP/naive"] {
        assert!(stdout.contains(part), "no {part:?} in\n{}", text(&o));
    }
    let lines = String::from_utf8(read(whole.join("results.jsonl"))).unwrap();
    assert_eq!(lines.lines().count(), 8, "{lines}");
    for line in lines.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(v["timing"]["wall_s"].as_f64().unwrap() > 0.0, "{line}");
        // The planner's stage times are in `timing`, not with the plan's counts.
        assert!(v["timing"]["planning"]["ik_s"].is_number(), "{line}");
        assert!(
            v["planner"]["ik_attempts"].is_number() && v["planner"]["ik_s"].is_null(),
            "{line}"
        );
    }
    let summary = read(whole.join("summary.json"));
    let figure = read(whole.join("study.svg"));
    roxmltree::Document::parse(std::str::from_utf8(&figure).unwrap()).expect("study.svg is XML");
    roxmltree::Document::parse(&String::from_utf8(read(whole.join("timing.svg"))).unwrap())
        .expect("timing.svg is XML");
    assert!(
        !String::from_utf8_lossy(&summary).contains("wall"),
        "wall clock in the summary"
    );

    // Three shards, then the merge.
    let shards: Vec<PathBuf> = (0..3).map(|i| base.join(format!("shard-{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let o = study(d, &["--shard", &format!("{i}/3")]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(
            !d.join("summary.json").exists(),
            "a shard writes no summary"
        );
    }
    let merged = base.join("merged");
    let mut args: Vec<&str> = vec!["merge"];
    // In another order than the shards' indices: the order must not matter.
    args.extend(shards.iter().rev().map(|d| d.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = inspect(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        summary == read(merged.join("summary.json")),
        "merged summary.json differs"
    );
    assert!(
        figure == read(merged.join("study.svg")),
        "merged study.svg differs"
    );

    // A merge with a shard missing is refused, naming it.
    let o = inspect(&[
        "merge",
        shards[0].to_str().unwrap(),
        shards[2].to_str().unwrap(),
        "--out",
        base.join("m2").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("1/3"), "{}", text(&o));

    // Interrupted: the last line cut in the middle, the summary not yet written.
    let torn = base.join("torn");
    std::fs::create_dir_all(&torn).unwrap();
    std::fs::copy(whole.join("manifest.json"), torn.join("manifest.json")).unwrap();
    let cut = lines.len() - lines.lines().last().unwrap().len() / 2 - 1;
    std::fs::write(torn.join("results.jsonl"), &lines.as_bytes()[..cut]).unwrap();
    let o = study(&torn, &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("7 already"), "{}", text(&o));
    assert!(
        summary == read(torn.join("summary.json")),
        "resumed summary.json differs"
    );
    let resumed = String::from_utf8(read(torn.join("results.jsonl"))).unwrap();
    assert_eq!(resumed.lines().count(), 8);
    assert!(resumed.ends_with('\n'));

    // A rerun of a finished study runs nothing and writes the same bytes.
    let o = study(&whole, &[]);
    assert!(
        o.status.success() && text(&o).contains("0 to run"),
        "{}",
        text(&o)
    );
    assert!(summary == read(whole.join("summary.json")));
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn bad_arguments_are_refused_with_the_reason_and_the_fix() {
    let base = dir("bad");
    let out = base.join("d");
    let o = study(&out, &["--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--shard 1/2"), "{}", text(&o));
    let o = inspect(&["study", "--targets", "0", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("--targets") && text(&o).contains("1..="),
        "{}",
        text(&o)
    );
    let o = inspect(&[
        "study",
        "--targets",
        "2",
        "--seeds",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        !out.join("manifest.json").exists(),
        "nothing is written for bad arguments"
    );

    // One trial, which shard 0/2 takes: shard 1/2 has none to run, and records its arguments.
    let one = [
        "study",
        "--targets",
        "2",
        "--seeds",
        "1",
        "--plans",
        "mip",
        "--shard",
        "1/2",
        "--out",
    ];
    let mut args = one.to_vec();
    args.push(out.to_str().unwrap());
    let o = inspect(&args);
    assert!(o.status.success(), "{}", text(&o));
    args[4] = "2";
    let o = inspect(&args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("seeds: there 1, now 2") && t.contains("another --out"),
        "{t}"
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn ablation_shards_merge_to_the_unsharded_report() {
    let base = dir("ablate");
    let ablate = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "ablate",
            "--trials",
            "2",
            "--seed",
            "3",
            "--max-time",
            "1.5",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        inspect(&args)
    };
    let whole = base.join("whole");
    let o = ablate(&whole, &[]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    let shards: Vec<PathBuf> = (0..3).map(|i| base.join(format!("s{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let o = ablate(d, &["--shard", &format!("{i}/3")]);
        assert!(o.status.success(), "{}", text(&o));
    }
    let merged = base.join("merged");
    let mut args: Vec<&str> = vec!["merge"];
    args.extend(shards.iter().map(|d| d.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = inspect(&args);
    assert!(o.status.success(), "{}", text(&o));
    for f in ["ablation.json", "ablation.svg"] {
        assert!(
            read(whole.join(f)) == read(merged.join(f)),
            "merged {f} differs"
        );
    }
    let _ = std::fs::remove_dir_all(&base);
}
