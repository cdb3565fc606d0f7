//! `--record FILE.rrd` of `inspect run`, `inspect walk` and `inspect compare`: a 3D recording of
//! the trial for the Rerun viewer (`rerun FILE.rrd`). The recorder exists only in a build with the
//! `rerun` feature; without it, the option is refused before anything runs.

#[cfg(feature = "rerun")]
use anyhow::Context;
use std::path::{Path, PathBuf};
use testbed::observer::TrialObserver;

#[cfg(feature = "rerun")]
pub use testbed::recording::Recorder;

/// No recorder in a build without the `rerun` feature (a value of it cannot exist).
#[cfg(not(feature = "rerun"))]
pub enum Recorder {}

/// Opens the recording at `path`, if one is asked for, before the trial runs (so that a bad path
/// or a build without the feature fails at once). `name` names the recording in the viewer.
pub fn open(path: Option<&Path>, name: &str) -> anyhow::Result<Option<Recorder>> {
    match path {
        Some(path) => create(path, name).map(Some),
        None => Ok(None),
    }
}

#[cfg(feature = "rerun")]
fn create(path: &Path, name: &str) -> anyhow::Result<Recorder> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating the directory of {}", path.display()))?;
    }
    Ok(Recorder::create(path, name)?)
}

#[cfg(not(feature = "rerun"))]
fn create(path: &Path, _name: &str) -> anyhow::Result<Recorder> {
    anyhow::bail!(
        "--record {}: this build has no recorder; build with `--features rerun` (e.g. `cargo run --release --features rerun -- ...`)",
        path.display()
    )
}

/// The recorder as the trial's observer.
pub fn observer(recorder: &mut Option<Recorder>) -> Option<&mut dyn TrialObserver> {
    #[cfg(feature = "rerun")]
    return recorder.as_mut().map(|r| r as &mut dyn TrialObserver);
    #[cfg(not(feature = "rerun"))]
    return recorder.as_mut().map(|r| match *r {});
}

/// Writes the recording out; returns the line that says where it is.
pub fn finish(recorder: Option<Recorder>, path: Option<&Path>) -> anyhow::Result<Option<String>> {
    let (Some(recorder), Some(path)) = (recorder, path) else {
        return Ok(None);
    };
    #[cfg(feature = "rerun")]
    {
        let s = recorder.finish()?;
        Ok(Some(format!(
            "wrote {} ({} frames to t={:.2} s, {} MPC solves; view with `rerun {}`)",
            path.display(),
            s.frames,
            s.last_frame_t_s,
            s.mpc_solves,
            path.display()
        )))
    }
    #[cfg(not(feature = "rerun"))]
    {
        let _ = path;
        match recorder {}
    }
}

/// The file of one plan's recording in `inspect compare`: `sedan.rrd` gives `sedan-mip.rrd`.
pub fn per_plan_path(path: &Path, plan: &str) -> PathBuf {
    let stem = path.file_stem().map_or_else(
        || "recording".to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let ext = path
        .extension()
        .map_or_else(|| "rrd".to_string(), |e| e.to_string_lossy().into_owned());
    path.with_file_name(format!("{stem}-{plan}.{ext}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_plan_paths_keep_the_directory_and_extension() {
        let p = per_plan_path(Path::new("out/sedan.rrd"), "mip");
        assert_eq!(p, PathBuf::from("out/sedan-mip.rrd"));
        let p = per_plan_path(Path::new("sedan"), "naive");
        assert_eq!(p, PathBuf::from("sedan-naive.rrd"));
    }

    #[cfg(not(feature = "rerun"))]
    #[test]
    fn without_the_feature_a_recording_is_refused_with_how_to_build() {
        let Err(e) = open(Some(Path::new("x.rrd")), "x") else {
            panic!("a recording opened without the feature");
        };
        assert!(e.to_string().contains("--features rerun"), "{e}");
        assert!(open(None, "x").unwrap().is_none());
    }
}
