//! The results of a batch of trials as a directory: `manifest.json` (what was run: the batch's
//! kind, its arguments and its shard) and `results.jsonl`, one finished trial per line.
//!
//! An interrupted batch loses nothing: each finished trial is appended as one complete line
//! (one `write` of the whole line, then a flush to the disk), so a crash leaves at most one torn
//! last line, which [`ResultsLog::open`] cuts off; the trials already there are returned, and the
//! caller runs the rest. The manifest guards the directory: a run whose arguments differ from
//! those the directory's results were made with is refused, naming the arguments that differ.
//! While a run writes, it holds an exclusive lock on `results.jsonl` (`flock`, released when the
//! process ends however it ends), so two runs never write into one directory at once.

use crate::shard::Shard;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::{Debug, Display};
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Name of the manifest in a results directory.
pub const MANIFEST_FILE: &str = "manifest.json";
/// Name of the trial log in a results directory.
pub const RESULTS_FILE: &str = "results.jsonl";
/// Version of the directory layout and record format.
pub const FORMAT_VERSION: u32 = 1;

/// Errors of a results directory.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// Another process writes into the directory.
    #[error(
        "{}: another run is writing into this directory (its results.jsonl is locked): wait for it to end, or give another --out",
        dir.display()
    )]
    Locked {
        /// The directory.
        dir: PathBuf,
    },
    /// The directory holds results made with other arguments.
    #[error(
        "{}: holds results of `inspect {kind}` made with other arguments ({differences}); give another --out, or delete the directory to start over",
        dir.display()
    )]
    OtherArguments {
        /// The directory.
        dir: PathBuf,
        /// The batch kind.
        kind: String,
        /// Each differing argument, `name: there X, now Y`.
        differences: String,
    },
    /// A file is not what it should be.
    #[error("{}:{line}: {problem}", path.display())]
    BadLine {
        /// The file.
        path: PathBuf,
        /// 1-based line (0: the whole file).
        line: usize,
        /// What is wrong and how to fix it.
        problem: String,
    },
}

/// Result alias of this module.
pub type LogResult<T> = Result<T, LogError>;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> LogError + '_ {
    move |source| LogError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A trial record with the key that identifies its trial within the batch.
pub trait Keyed {
    /// The key: unique within a batch, ordered as the batch's output is.
    type Key: Ord + Clone + Debug + Display;
    /// The key of this record.
    fn key(&self) -> Self::Key;
}

/// What a results directory holds (`manifest.json`).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Manifest {
    /// Layout version ([`FORMAT_VERSION`]).
    pub format: u32,
    /// The command that made the results (`study`, `ablate`).
    pub kind: String,
    /// The arguments that decide the results (every one but the shard and the output).
    pub args: serde_json::Value,
    /// The shard of the batch this directory holds.
    pub shard: Shard,
}

impl Manifest {
    /// A manifest of the current format.
    pub fn new(kind: &str, args: serde_json::Value, shard: Shard) -> Self {
        Self {
            format: FORMAT_VERSION,
            kind: kind.to_string(),
            args,
            shard,
        }
    }

    /// The arguments that differ between `self` (there) and `now`, as `name: there X, now Y`;
    /// empty when they agree.
    pub fn differences(&self, now: &Manifest) -> String {
        let mut out = Vec::new();
        if self.format != now.format {
            out.push(format!("format: there {}, now {}", self.format, now.format));
        }
        if self.kind != now.kind {
            out.push(format!("command: there {}, now {}", self.kind, now.kind));
        }
        let empty = serde_json::Map::new();
        let there = self.args.as_object().unwrap_or(&empty);
        let here = now.args.as_object().unwrap_or(&empty);
        let names: BTreeSet<&String> = there.keys().chain(here.keys()).collect();
        for name in names {
            let (a, b) = (there.get(name), here.get(name));
            if a != b {
                let show = |v: Option<&serde_json::Value>| {
                    v.map_or_else(|| "unset".to_string(), |v| v.to_string())
                };
                out.push(format!("{name}: there {}, now {}", show(a), show(b)));
            }
        }
        if self.shard != now.shard {
            out.push(format!("shard: there {}, now {}", self.shard, now.shard));
        }
        out.join("; ")
    }

    /// Reads `dir/manifest.json`; `None` when there is none.
    pub fn read(dir: &Path) -> LogResult<Option<Manifest>> {
        let path = dir.join(MANIFEST_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(io(&path)(e)),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| LogError::BadLine {
                path: path.clone(),
                line: e.line(),
                problem: format!(
                    "not a results manifest ({e}); delete the directory to start over"
                ),
            })
    }
}

/// Writes `bytes` to `path` through a temporary file beside it and a rename, so that readers
/// see the old file or the new one, never half of one.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> LogResult<()> {
    let name = path
        .file_name()
        .map_or_else(|| "out".to_string(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(path)(e)
    })
}

/// The complete lines of `text` parsed as records, and the byte length of those lines; a last
/// line without its newline (a write cut short) is left out of both.
fn parse_lines<T: DeserializeOwned + Keyed>(path: &Path, text: &str) -> LogResult<(Vec<T>, usize)> {
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let mut records: Vec<T> = Vec::new();
    let mut lines_of: BTreeMap<T::Key, usize> = BTreeMap::new();
    for (i, line) in text[..complete].lines().enumerate() {
        let record: T = serde_json::from_str(line).map_err(|e| LogError::BadLine {
            path: path.to_path_buf(),
            line: i + 1,
            problem: format!("not a trial record ({e}); delete this line to run its trial again"),
        })?;
        if let Some(first) = lines_of.insert(record.key(), i + 1) {
            return Err(LogError::BadLine {
                path: path.to_path_buf(),
                line: i + 1,
                problem: format!(
                    "trial {} is here a second time (first at line {first}); delete one of the two lines",
                    record.key()
                ),
            });
        }
        records.push(record);
    }
    Ok((records, complete))
}

/// Checks that every record is a trial of `batch`.
fn check_membership<T: Keyed>(
    path: &Path,
    records: &[T],
    batch: &BTreeSet<T::Key>,
) -> LogResult<()> {
    match records.iter().position(|r| !batch.contains(&r.key())) {
        None => Ok(()),
        Some(i) => Err(LogError::BadLine {
            path: path.to_path_buf(),
            line: i + 1,
            problem: format!(
                "trial {} is not one of this run's trials; give another --out, or delete the directory to start over",
                records[i].key()
            ),
        }),
    }
}

/// The open trial log of a run: appends one line per finished trial.
pub struct ResultsLog {
    path: PathBuf,
    file: Mutex<File>,
}

/// Takes an exclusive lock on `file` without waiting; `false` when another process holds it.
#[cfg(unix)]
fn try_lock(file: &File) -> bool {
    use std::os::fd::AsRawFd;
    // SAFETY: flock on a file descriptor we own; no memory is passed.
    unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) == 0 }
}

#[cfg(not(unix))]
fn try_lock(_file: &File) -> bool {
    true
}

impl ResultsLog {
    /// Opens the results directory `dir` for a run described by `manifest`, whose trials are
    /// `batch`: creates the directory, writes the manifest or checks it against the one there,
    /// locks `results.jsonl`, cuts off a torn last line and returns the trials already
    /// finished (in file order).
    ///
    /// Errors: [`LogError::OtherArguments`] when the directory's results were made with other
    /// arguments, [`LogError::Locked`] while another run writes there, [`LogError::BadLine`]
    /// for a damaged line, a trial twice, or a trial not in `batch`.
    pub fn open<T: DeserializeOwned + Keyed>(
        dir: &Path,
        manifest: &Manifest,
        batch: &BTreeSet<T::Key>,
    ) -> LogResult<(Self, Vec<T>)> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        match Manifest::read(dir)? {
            Some(there) if there != *manifest => {
                return Err(LogError::OtherArguments {
                    dir: dir.to_path_buf(),
                    kind: there.kind.clone(),
                    differences: there.differences(manifest),
                });
            }
            Some(_) => {}
            None => {
                let mut json = serde_json::to_string_pretty(manifest)
                    .expect("a manifest of JSON values serialises");
                json.push('\n');
                write_atomically(&dir.join(MANIFEST_FILE), json.as_bytes())?;
            }
        }
        let path = dir.join(RESULTS_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .open(&path)
            .map_err(io(&path))?;
        if !try_lock(&file) {
            return Err(LogError::Locked {
                dir: dir.to_path_buf(),
            });
        }
        let mut text = String::new();
        file.read_to_string(&mut text).map_err(io(&path))?;
        let (records, complete) = parse_lines::<T>(&path, &text)?;
        check_membership(&path, &records, batch)?;
        if complete < text.len() {
            // A torn last line: its trial was not finished. Cut it off; appends go after.
            file.set_len(complete as u64).map_err(io(&path))?;
            file.seek(SeekFrom::End(0)).map_err(io(&path))?;
        }
        Ok((
            Self {
                path,
                file: Mutex::new(file),
            },
            records,
        ))
    }

    /// Appends `record` as one line and flushes it to the disk.
    pub fn append<T: Serialize>(&self, record: &T) -> LogResult<()> {
        let mut line = serde_json::to_string(record).map_err(|e| LogError::BadLine {
            path: self.path.clone(),
            line: 0,
            problem: format!("a record does not serialise: {e}"),
        })?;
        line.push('\n');
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(line.as_bytes()).map_err(io(&self.path))?;
        file.flush().map_err(io(&self.path))?;
        file.sync_data().map_err(io(&self.path))
    }
}

/// Reads a finished results directory (for a merge): its manifest and its records. A torn last
/// line is an error here: the run that wrote it has not finished.
pub fn read_results<T: DeserializeOwned + Keyed>(dir: &Path) -> LogResult<(Manifest, Vec<T>)> {
    let manifest = Manifest::read(dir)?.ok_or_else(|| LogError::BadLine {
        path: dir.join(MANIFEST_FILE),
        line: 0,
        problem: "missing: this is not a results directory of `inspect study` or `inspect ablate`"
            .to_string(),
    })?;
    let path = dir.join(RESULTS_FILE);
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    let (records, complete) = parse_lines::<T>(&path, &text)?;
    if complete < text.len() {
        return Err(LogError::BadLine {
            path,
            line: records.len() + 1,
            problem: "cut short: the run that writes this shard has not finished; run it again to finish it".into(),
        });
    }
    Ok((manifest, records))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, Serialize, serde::Deserialize)]
    struct Rec {
        k: u32,
        v: f64,
    }

    impl Keyed for Rec {
        type Key = u32;
        fn key(&self) -> u32 {
            self.k
        }
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("results_log_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_torn_line_is_cut_and_the_rest_kept() {
        let dir = tmp("torn");
        let m = Manifest::new("test", serde_json::json!({"n": 3}), Shard::ALL);
        let batch: BTreeSet<u32> = (0..3).collect();
        {
            let (log, old) = ResultsLog::open::<Rec>(&dir, &m, &batch).unwrap();
            assert!(old.is_empty());
            log.append(&Rec { k: 0, v: 1.5 }).unwrap();
            log.append(&Rec { k: 2, v: 2.5 }).unwrap();
        }
        let path = dir.join(RESULTS_FILE);
        let full = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, &full[..full.len() - 5]).unwrap();
        assert!(
            read_results::<Rec>(&dir).is_err(),
            "a torn shard is not merged"
        );
        let (log, old) = ResultsLog::open::<Rec>(&dir, &m, &batch).unwrap();
        assert_eq!(old, vec![Rec { k: 0, v: 1.5 }]);
        log.append(&Rec { k: 2, v: 2.5 }).unwrap();
        drop(log);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), full);
        let (_, all) = read_results::<Rec>(&dir).unwrap();
        assert_eq!(all.len(), 2);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn other_arguments_locks_and_strangers_are_refused() {
        let dir = tmp("refuse");
        let m = Manifest::new("test", serde_json::json!({"n": 3, "seeds": 2}), Shard::ALL);
        let batch: BTreeSet<u32> = (0..3).collect();
        let (log, _) = ResultsLog::open::<Rec>(&dir, &m, &batch).unwrap();
        assert!(matches!(
            ResultsLog::open::<Rec>(&dir, &m, &batch),
            Err(LogError::Locked { .. })
        ));
        log.append(&Rec { k: 1, v: 0.0 }).unwrap();
        drop(log);
        let other = Manifest::new("test", serde_json::json!({"n": 4, "seeds": 2}), Shard::ALL);
        let e = ResultsLog::open::<Rec>(&dir, &other, &batch).err().unwrap();
        let text = e.to_string();
        assert!(
            text.contains("n: there 3, now 4") && text.contains("another --out"),
            "{text}"
        );
        let small: BTreeSet<u32> = [0].into();
        assert!(matches!(
            ResultsLog::open::<Rec>(&dir, &m, &small),
            Err(LogError::BadLine { line: 1, .. })
        ));
        let path = dir.join(RESULTS_FILE);
        let line = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, format!("{line}{line}")).unwrap();
        let e = ResultsLog::open::<Rec>(&dir, &m, &batch).err().unwrap();
        assert!(e.to_string().contains("second time"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
