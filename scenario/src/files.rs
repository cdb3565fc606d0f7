//! Bounded reads of the files a scenario names (itself, its mesh, its URDF): only regular files,
//! no larger than a cap, and never more than the cap read, so that a device (`/dev/zero`), a
//! FIFO or a file that grows while it is read cannot hang or exhaust memory.

use std::io::Read;
use std::path::Path;

/// Largest scenario file, bytes (the shipped sedan is 10 kB; 200 targets take about 60 kB, 10,000
/// primitives 1.5 MB).
pub const MAX_SCENARIO_FILE_BYTES: u64 = 4 << 20;
/// Largest mesh file, bytes.
pub const MAX_MESH_FILE_BYTES: u64 = 256 << 20;
/// Largest URDF file, bytes (the shipped robot's is 26 kB).
pub const MAX_URDF_FILE_BYTES: u64 = 16 << 20;

/// Why a file is refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FileProblem {
    /// No such file.
    Missing,
    /// Not readable.
    Unreadable(String),
    /// A directory, device, FIFO or socket.
    NotRegular(&'static str),
    /// Larger than the cap.
    TooLarge {
        /// Its size, bytes.
        bytes: u64,
        /// The cap, bytes.
        limit: u64,
    },
}

impl std::fmt::Display for FileProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FileProblem::Missing => write!(f, "not found"),
            FileProblem::Unreadable(e) => write!(f, "cannot be read: {e}"),
            FileProblem::NotRegular(kind) => {
                write!(f, "is {kind}, not a regular file: name a file on disk")
            }
            FileProblem::TooLarge { bytes, limit } => write!(
                f,
                "is {}; the limit is {}: use a smaller file",
                size(*bytes),
                size(*limit)
            ),
        }
    }
}

/// `n` bytes for people (`256 MiB`, `3.2 GiB`).
pub fn size(n: u64) -> String {
    const UNITS: [(&str, u64); 3] = [("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    for (name, unit) in UNITS {
        if n >= unit {
            let v = n as f64 / unit as f64;
            return if n.is_multiple_of(unit) {
                format!("{} {name}", n / unit)
            } else {
                format!("{v:.1} {name}")
            };
        }
    }
    format!("{n} bytes")
}

fn kind_of(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a file"
    }
}

/// Checks that `path` is a regular file of at most `limit` bytes, without opening it (opening a
/// FIFO would block); returns its size.
pub fn check_regular(path: &Path, limit: u64) -> Result<u64, FileProblem> {
    let meta = std::fs::metadata(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => FileProblem::Missing,
        _ => FileProblem::Unreadable(e.to_string()),
    })?;
    if !meta.file_type().is_file() {
        return Err(FileProblem::NotRegular(kind_of(&meta.file_type())));
    }
    if meta.len() > limit {
        return Err(FileProblem::TooLarge {
            bytes: meta.len(),
            limit,
        });
    }
    Ok(meta.len())
}

/// Reads the regular file `path` whole if it holds at most `limit` bytes. The file is checked
/// before it is opened, opened without blocking, checked again on the open handle, and read
/// through a `limit + 1`-byte window.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, FileProblem> {
    let expected = check_regular(path, limit)?;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options
        .open(path)
        .map_err(|e| FileProblem::Unreadable(e.to_string()))?;
    let meta = file
        .metadata()
        .map_err(|e| FileProblem::Unreadable(e.to_string()))?;
    if !meta.file_type().is_file() {
        return Err(FileProblem::NotRegular(kind_of(&meta.file_type())));
    }
    let mut bytes = Vec::with_capacity(expected.min(limit) as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| FileProblem::Unreadable(e.to_string()))?;
    if bytes.len() as u64 > limit {
        return Err(FileProblem::TooLarge {
            bytes: bytes.len() as u64,
            limit,
        });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_directories_and_large_files_are_refused_without_reading() {
        #[cfg(unix)]
        assert_eq!(
            read_bounded(Path::new("/dev/zero"), 1 << 20),
            Err(FileProblem::NotRegular("a device"))
        );
        let dir = std::env::temp_dir();
        assert_eq!(
            read_bounded(&dir, 1 << 20),
            Err(FileProblem::NotRegular("a directory"))
        );
        let file = dir.join(format!("inspect_files_test_{}", std::process::id()));
        std::fs::write(&file, vec![b'x'; 2048]).unwrap();
        assert_eq!(read_bounded(&file, 4096).map(|b| b.len()), Ok(2048));
        let too_large = read_bounded(&file, 1024).unwrap_err();
        assert_eq!(
            too_large.to_string(),
            "is 2 KiB; the limit is 1 KiB: use a smaller file"
        );
        std::fs::remove_file(&file).unwrap();
        assert_eq!(read_bounded(&file, 1024), Err(FileProblem::Missing));
    }
}
