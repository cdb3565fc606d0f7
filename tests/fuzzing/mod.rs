//! Shared parts of the fuzz harnesses (`tests/fuzz_scenario.rs`, `tests/fuzz_planner.rs`): a
//! deterministic structural mutator of the shipped scenarios driven by a seed, the mesh files it
//! points scenarios at, a counting global allocator for the memory budget, and the run loop that
//! counts panics and over-budget inputs.
//!
//! Each input `k` of a run with base seed `S` is generated from `ChaCha8Rng::seed_from_u64(S ^
//! k * GOLDEN)` alone, so any input is reproduced with `INSPECT_FUZZ_SEED=S INSPECT_FUZZ_ONLY=k`.

#![allow(dead_code)] // Each harness uses its own part.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// A global allocator that counts the bytes in use and their peak.
pub struct CountingAllocator;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to the system allocator; the counters only observe.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller upholds `alloc`'s contract, which `System` shares.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) };
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for `alloc` and `dealloc`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let grow = new_size - layout.size();
                let now = IN_USE.fetch_add(grow, Ordering::Relaxed) + grow;
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                IN_USE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

/// CPU time of this process so far (every thread, user and system), s.
pub fn cpu_s() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `u` is a valid, writable rusage.
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return 0.0;
    }
    let t = |tv: libc::timeval| tv.tv_sec as f64 + tv.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

/// Starts measuring one input's peak: returns the bytes in use now.
pub fn start_peak() -> usize {
    let now = IN_USE.load(Ordering::Relaxed);
    PEAK.store(now, Ordering::Relaxed);
    now
}

/// The peak bytes in use since [`start_peak`] above its starting level.
pub fn peak_since(start: usize) -> usize {
    PEAK.load(Ordering::Relaxed).saturating_sub(start)
}

/// Inputs of a run: `INSPECT_FUZZ_INPUTS`, else `default`.
pub fn inputs(default: usize) -> usize {
    std::env::var("INSPECT_FUZZ_INPUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Base seed of a run: `INSPECT_FUZZ_SEED`, else 0.
pub fn base_seed() -> u64 {
    std::env::var("INSPECT_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// The only input to run (`INSPECT_FUZZ_ONLY`), to reproduce one.
pub fn only() -> Option<usize> {
    std::env::var("INSPECT_FUZZ_ONLY")
        .ok()
        .and_then(|v| v.parse().ok())
}

/// The generator of input `k`.
pub fn rng_for(seed: u64, k: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The shipped scenarios, with the URDF path made absolute (so they load from any directory).
pub fn sources() -> Vec<String> {
    let dir = scenario::sedan_dts14_path().parent().unwrap().to_path_buf();
    let urdf = robot::kuavo_urdf_path();
    let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    assert!(!names.is_empty(), "no scenario in {}", dir.display());
    names
        .iter()
        .map(|p| {
            std::fs::read_to_string(p)
                .unwrap()
                .replace("../robots/kuavo_4pro.urdf", &urdf.display().to_string())
        })
        .collect()
}

/// A scratch directory for this harness's mesh files.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("inspect_fuzz_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A closed box mesh as OBJ text: the sedan's lower body, 4.6 x 1.85 x 0.55 m at z 0.30..0.85.
pub fn box_obj() -> String {
    let (x, y, z0, z1) = (2.3, 0.925, 0.30, 0.85);
    let mut s = String::new();
    for (px, py, pz) in [
        (-x, -y, z0),
        (x, -y, z0),
        (x, y, z0),
        (-x, y, z0),
        (-x, -y, z1),
        (x, -y, z1),
        (x, y, z1),
        (-x, y, z1),
    ] {
        s += &format!("v {px} {py} {pz}\n");
    }
    for f in [
        [1, 3, 2],
        [1, 4, 3],
        [5, 6, 7],
        [5, 7, 8],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 4, 8],
        [3, 8, 7],
        [4, 1, 5],
        [4, 5, 8],
    ] {
        s += &format!("f {} {} {}\n", f[0], f[1], f[2]);
    }
    s
}

/// The same box as a binary STL.
pub fn box_stl() -> Vec<u8> {
    let obj = box_obj();
    let v: Vec<[f32; 3]> = obj
        .lines()
        .filter(|l| l.starts_with("v "))
        .map(|l| {
            let c: Vec<f32> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
            [c[0], c[1], c[2]]
        })
        .collect();
    let faces: Vec<[usize; 3]> = obj
        .lines()
        .filter(|l| l.starts_with("f "))
        .map(|l| {
            let c: Vec<usize> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
            [c[0] - 1, c[1] - 1, c[2] - 1]
        })
        .collect();
    let mut b = vec![0u8; 80];
    b.extend((faces.len() as u32).to_le_bytes());
    for f in faces {
        b.extend([0f32; 3].iter().flat_map(|x| x.to_le_bytes()));
        for i in f {
            b.extend(v[i].iter().flat_map(|x| x.to_le_bytes()));
        }
        b.extend([0u8; 2]);
    }
    b
}

/// Numbers a mutation puts in place of a number.
const EXTREMES: [&str; 22] = [
    "nan",
    "inf",
    "-inf",
    "+inf",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "5e-324",
    "-0.0",
    "0",
    "0.0",
    "1e-6",
    "-1",
    "1e6",
    "9223372036854775807",
    "-9223372036854775808",
    "99999999999999999999",
    "18446744073709551615",
    "1e-300",
    "0.0005",
    "2.5",
    "100.0001",
];

/// Keys (with hostile values) a mutation inserts into a section.
const INSERTS: [&str; 24] = [
    "grid_cell_m = 1e-6",
    "grid_cell_m = 0.0005",
    "grid_cell_m = 0.0024",
    "max_vx_mps = 40",
    "walking_speed_mps = 0.4",
    "mpc_horizon_nodes = 1000000",
    "mpc_horizon_nodes = 18446744073709551615",
    "mip_time_limit_s = 1e308",
    "dwell_s = 1e308",
    "standoff_m = 0.5",
    "seed = 18446744073709551615",
    "seed = -1",
    "reach_margin_m = 0.1",
    "leg_clearance_m = 0.3",
    "base_height_m = 0.66",
    "travel_distance = \"straight_line\"",
    "scanner_arm = \"left\"",
    "roll_free = false",
    "[vehicle.mesh]\nfile = \"/dev/zero\"",
    "[vehicle.mesh]\nfile = \"/\"",
    "[vehicle.mesh]\nfile = \"MESH\"",
    "[vehicle.mesh]\nfile = \"MESH\"\nscale = 1e308",
    "[[targets]]\nid = \"extra\"\nkind = \"flush\"\nposition = [0.0, 0.925, 0.7]\nnormal = [0.0, 1.0, 0.0]",
    "urdf = \"/dev/zero\"",
];

/// Strings a mutation puts in place of a string.
const STRINGS: [&str; 8] = [
    "",
    "/dev/zero",
    "/",
    "no_such_file.urdf",
    "../../../../../../etc/passwd",
    "gap",
    "right",
    "\u{0}\u{7f}\u{fffd}",
];

/// One mutation of `text` (which may yield invalid UTF-8 bytes, hence `Vec<u8>`).
fn mutate_once(rng: &mut ChaCha8Rng, text: &[u8], mesh: &str) -> Vec<u8> {
    let s = String::from_utf8_lossy(text).to_string();
    let lines: Vec<&str> = s.split_inclusive('\n').collect();
    let pick_line = |rng: &mut ChaCha8Rng| rng.gen_range(0..lines.len().max(1));
    match rng.gen_range(0..12) {
        // A number replaced by an extreme, or scaled.
        0 | 1 => replace_number(rng, text, &s),
        // A section (from its header to the next) dropped or duplicated.
        2 | 3 => drop_or_double_section(rng, text, &lines),
        // A byte flipped or replaced.
        4 => {
            let mut b = text.to_vec();
            if !b.is_empty() {
                let i = rng.gen_range(0..b.len());
                if rng.gen_bool(0.5) {
                    b[i] ^= 1 << rng.gen_range(0..8);
                } else {
                    b[i] = rng.r#gen();
                }
            }
            b
        }
        // Truncated.
        5 => {
            let cut = rng.gen_range(0..=text.len());
            text[..cut].to_vec()
        }
        // A line deleted, duplicated or swapped with another.
        6 => {
            let mut l: Vec<&str> = lines.clone();
            if l.is_empty() {
                return text.to_vec();
            }
            let i = pick_line(rng);
            match rng.gen_range(0..3) {
                0 => {
                    l.remove(i);
                }
                1 => l.insert(i, l[i]),
                _ => {
                    let j = pick_line(rng);
                    l.swap(i, j);
                }
            }
            l.concat().into_bytes()
        }
        // A hostile key inserted after a line.
        7 | 8 => {
            let i = pick_line(rng);
            let insert = INSERTS[rng.gen_range(0..INSERTS.len())].replace("MESH", mesh);
            let mut l: Vec<String> = lines.iter().map(|x| x.to_string()).collect();
            l.insert((i + 1).min(l.len()), format!("{insert}\n"));
            l.concat().into_bytes()
        }
        // A string value replaced.
        9 => replace_string(rng, text, &s),
        // An array grown or shrunk by one element.
        10 => resize_array(rng, text, &s),
        // The body given as the fuzzed mesh.
        _ => {
            let i = lines
                .iter()
                .position(|l| l.starts_with("name = "))
                .unwrap_or(0);
            let mut l: Vec<String> = lines.iter().map(|x| x.to_string()).collect();
            l.insert(
                (i + 1).min(l.len()),
                format!("[vehicle.mesh]\nfile = \"{mesh}\"\n"),
            );
            l.concat().into_bytes()
        }
    }
}

/// A number replaced by an extreme, or scaled.
fn replace_number(rng: &mut ChaCha8Rng, text: &[u8], s: &str) -> Vec<u8> {
    let starts: Vec<usize> = s
        .char_indices()
        .filter(|&(i, c)| {
            (c.is_ascii_digit() || c == '-')
                && (i == 0 || !s.as_bytes()[i - 1].is_ascii_alphanumeric())
        })
        .map(|(i, _)| i)
        .collect();
    if starts.is_empty() {
        return text.to_vec();
    }
    let a = starts[rng.gen_range(0..starts.len())];
    let len = s[a..]
        .find(|c: char| !(c.is_ascii_digit() || "+-.eE_".contains(c)))
        .unwrap_or(s.len() - a);
    let old: f64 = s[a..a + len].parse().unwrap_or(1.0);
    let new = if rng.gen_bool(0.5) {
        EXTREMES[rng.gen_range(0..EXTREMES.len())].to_string()
    } else {
        let k: i32 = rng.gen_range(-12..=12);
        format!(
            "{:?}",
            old * 10f64.powi(k) * if rng.gen_bool(0.2) { -1.0 } else { 1.0 }
        )
    };
    format!("{}{}{}", &s[..a], new, &s[a + len..]).into_bytes()
}

/// A section (from its header to the next) dropped or duplicated.
fn drop_or_double_section(rng: &mut ChaCha8Rng, text: &[u8], lines: &[&str]) -> Vec<u8> {
    let heads: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].trim_start().starts_with('['))
        .collect();
    if heads.is_empty() {
        return text.to_vec();
    }
    let h = rng.gen_range(0..heads.len());
    let (a, b) = (heads[h], heads.get(h + 1).copied().unwrap_or(lines.len()));
    let section: String = lines[a..b].concat();
    let mut out: String = lines[..a].concat();
    if rng.gen_bool(0.5) {
        out += &section;
        out += &section;
    }
    out += &lines[b..].concat();
    out.into_bytes()
}

/// A string value replaced.
fn replace_string(rng: &mut ChaCha8Rng, text: &[u8], s: &str) -> Vec<u8> {
    let quotes: Vec<usize> = s.match_indices('"').map(|(i, _)| i).collect();
    if quotes.len() < 2 {
        return text.to_vec();
    }
    let q = rng.gen_range(0..quotes.len() / 2) * 2;
    let (a, b) = (quotes[q], quotes[q + 1]);
    let new = STRINGS[rng.gen_range(0..STRINGS.len())];
    format!("{}\"{}\"{}", &s[..a], new.escape_default(), &s[b + 1..]).into_bytes()
}

/// An array grown or shrunk by one element.
fn resize_array(rng: &mut ChaCha8Rng, text: &[u8], s: &str) -> Vec<u8> {
    let opens: Vec<usize> = s.match_indices("= [").map(|(i, _)| i + 2).collect();
    if opens.is_empty() {
        return text.to_vec();
    }
    let a = opens[rng.gen_range(0..opens.len())];
    let Some(close) = s[a..].find(']').map(|c| a + c) else {
        return text.to_vec();
    };
    let inner = &s[a + 1..close];
    let mut items: Vec<String> = inner.split(',').map(|x| x.trim().to_string()).collect();
    if rng.gen_bool(0.5) && items.len() > 1 {
        items.pop();
    } else {
        items.push(EXTREMES[rng.gen_range(0..EXTREMES.len())].to_string());
    }
    format!("{}[{}]{}", &s[..a], items.join(", "), &s[close + 1..]).into_bytes()
}

/// `text` with only `1..=max_targets` of its `[[targets]]` entries (a random choice, in order).
pub fn keep_some_targets(rng: &mut ChaCha8Rng, text: &str, max_targets: usize) -> String {
    let mut parts = text.split("\n[[targets]]\n");
    let head = parts.next().unwrap_or_default().to_string();
    let entries: Vec<&str> = parts.collect();
    if entries.is_empty() {
        return text.to_string();
    }
    let n = rng.gen_range(1..=max_targets.min(entries.len()));
    let mut chosen = rand::seq::index::sample(rng, entries.len(), n).into_vec();
    chosen.sort_unstable();
    let mut out = head;
    for i in chosen {
        out += "\n[[targets]]\n";
        out += entries[i];
        if !out.ends_with('\n') {
            out.push('\n');
        }
    }
    out
}

/// A mild mutation of `text`: a number scaled by a factor in [0.5, 2] (a target's position moved
/// by up to 0.1 m; unit vectors left alone), so that most such scenarios are accepted and reach
/// the planner, or a planner setting set at the end of its range.
pub fn nudge(rng: &mut ChaCha8Rng, text: &str) -> String {
    const EDGES: [&str; 11] = [
        "grid_cell_m = 0.005",
        "grid_cell_m = 0.2",
        "walking_speed_mps = 0.4",
        "min_tolerance_radius_m = 0.5",
        "reach_margin_m = 0.1",
        "leg_clearance_m = 0.3",
        "collision_margin_m = 0.2",
        "base_height_m = 0.66",
        "base_height_m = 0.86",
        "seed = 18446744073709551615",
        "travel_distance = \"straight_line\"",
    ];
    if rng.gen_bool(0.3) {
        let key = EDGES[rng.gen_range(0..EDGES.len())];
        return text.replacen("[planner]\n", &format!("[planner]\n{key}\n"), 1);
    }
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let candidates: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let l = lines[i].trim_start();
            !l.starts_with('#')
                && l.contains('=')
                && l.contains(|c: char| c.is_ascii_digit())
                && ![
                    "normal",
                    "gap_direction",
                    "rpy_rad",
                    "pose",
                    "size_m",
                    "yaw_rad",
                ]
                .iter()
                .any(|k| l.contains(k))
        })
        .collect();
    if candidates.is_empty() {
        return text.to_string();
    }
    let i = candidates[rng.gen_range(0..candidates.len())];
    let line = lines[i];
    let eq = line.find('=').unwrap_or(0);
    let numbers: Vec<(usize, usize)> = {
        let b = line.as_bytes();
        let mut out = Vec::new();
        let mut k = eq;
        while k < b.len() {
            if b[k].is_ascii_digit()
                || (b[k] == b'-' && b.get(k + 1).is_some_and(u8::is_ascii_digit))
            {
                let start = k;
                k += 1;
                while k < b.len() && (b[k].is_ascii_digit() || b[k] == b'.') {
                    k += 1;
                }
                out.push((start, k));
            } else {
                k += 1;
            }
        }
        out
    };
    if numbers.is_empty() {
        return text.to_string();
    }
    let (a, b) = numbers[rng.gen_range(0..numbers.len())];
    let Ok(old) = line[a..b].parse::<f64>() else {
        return text.to_string();
    };
    let new = if line.trim_start().starts_with("position") {
        old + rng.gen_range(-0.1..0.1)
    } else if line[a..b].contains('.') {
        old * rng.gen_range(0.5..2.0)
    } else {
        // An integer stays one (seed, horizon nodes).
        (old * rng.gen_range(0.5..2.0)).round()
    };
    let new = if line[a..b].contains('.') || line.trim_start().starts_with("position") {
        format!("{new:?}")
    } else {
        format!("{}", new as i64)
    };
    let mut out: String = lines[..i].concat();
    out += &line[..a];
    out += &new;
    out += &line[b..];
    out += &lines[i + 1..].concat();
    out
}

/// A mutated scenario: one of `sources`, with 1 to `max_ops` mutations.
pub fn mutate(rng: &mut ChaCha8Rng, sources: &[String], max_ops: usize, mesh: &str) -> Vec<u8> {
    let mut b = sources[rng.gen_range(0..sources.len())]
        .clone()
        .into_bytes();
    for _ in 0..rng.gen_range(1..=max_ops) {
        b = mutate_once(rng, &b, mesh);
    }
    b
}

/// Writes the fuzzed mesh of one input to `dir`: the box as OBJ or STL, mutated at the byte
/// level (or left valid); returns its path.
pub fn write_mesh(rng: &mut ChaCha8Rng, dir: &Path) -> PathBuf {
    let stl = rng.gen_bool(0.5);
    let mut bytes = if stl {
        box_stl()
    } else {
        box_obj().into_bytes()
    };
    for _ in 0..rng.gen_range(0..3) {
        match rng.gen_range(0..4) {
            0 if !bytes.is_empty() => {
                let i = rng.gen_range(0..bytes.len());
                bytes[i] ^= 1 << rng.gen_range(0..8);
            }
            1 => {
                let cut = rng.gen_range(0..=bytes.len());
                bytes.truncate(cut);
            }
            // A binary STL announcing a huge triangle count.
            2 if stl && bytes.len() >= 84 => {
                let n: u32 = rng.r#gen();
                bytes[80..84].copy_from_slice(&n.to_le_bytes());
            }
            _ => {}
        }
    }
    let path = dir.join(if stl { "fuzz.stl" } else { "fuzz.obj" });
    std::fs::write(&path, bytes).unwrap();
    path
}

/// The wall-clock allowance of an input, in multiples of its CPU budget.
pub const WALL_FACTOR: f64 = 6.0;

/// What a run found.
#[derive(Debug, Default)]
pub struct Tally {
    /// Inputs run.
    pub inputs: usize,
    /// Inputs accepted by the checker.
    pub accepted: usize,
    /// Inputs the planner produced a plan for (planner harness).
    pub planned: usize,
    /// Panics (each input's index).
    pub panics: Vec<usize>,
    /// Inputs over the time budget (index, CPU seconds, wall seconds).
    pub over_time: Vec<(usize, f64, f64)>,
    /// Inputs over the memory budget (index, bytes).
    pub over_memory: Vec<(usize, usize)>,
    /// Inputs whose result broke a property (index, what).
    pub broken: Vec<(usize, String)>,
    /// Slowest input (index, CPU seconds).
    pub slowest: (usize, f64),
    /// Slowest input by the wall clock (index, seconds).
    pub slowest_wall: (usize, f64),
    /// Largest peak memory (index, bytes).
    pub largest: (usize, usize),
    /// Wall time, s.
    pub wall_s: f64,
}

impl Tally {
    /// Runs `inputs` inputs through `one` (which returns whether the input was accepted and
    /// planned, or a broken property), under a time and a memory budget each. The time budget
    /// is CPU time (every thread), which other work on the machine does not inflate; the wall
    /// clock gets [`WALL_FACTOR`] times as much, which catches an input blocked without working.
    pub fn run(
        inputs: usize,
        time_budget: Duration,
        memory_budget: usize,
        mut one: impl FnMut(usize) -> Result<(bool, bool), String>,
    ) -> Tally {
        let mut t = Tally::default();
        let t0 = Instant::now();
        let range: Vec<usize> = match only() {
            Some(k) => vec![k],
            None => (0..inputs).collect(),
        };
        let quiet = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        // Progress on long runs: a line every 5 %.
        let report_every = if range.len() >= 10_000 {
            range.len() / 20
        } else {
            usize::MAX
        };
        let total = range.len();
        for k in range {
            if t.inputs > 0 && t.inputs % report_every == 0 {
                eprintln!(
                    "{}/{total} inputs, {} accepted, {} failing so far, {:.0} s",
                    t.inputs,
                    t.accepted,
                    t.panics.len() + t.over_time.len() + t.over_memory.len() + t.broken.len(),
                    t0.elapsed().as_secs_f64()
                );
            }
            t.inputs += 1;
            let start = start_peak();
            let begun = Instant::now();
            let cpu0 = cpu_s();
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| one(k)));
            let wall = begun.elapsed().as_secs_f64();
            let s = cpu_s() - cpu0;
            let peak = peak_since(start);
            if std::env::var_os("INSPECT_FUZZ_LOG").is_some() {
                eprintln!(
                    "input {k}: {s:.3} s CPU, {wall:.3} s wall, {peak} bytes, {:?}",
                    result.as_ref().ok()
                );
            }
            match result {
                Ok(Ok((accepted, planned))) => {
                    t.accepted += usize::from(accepted);
                    t.planned += usize::from(planned);
                }
                Ok(Err(what)) => t.broken.push((k, what)),
                Err(_) => t.panics.push(k),
            }
            let budget = time_budget.as_secs_f64();
            if s > budget || wall > WALL_FACTOR * budget {
                t.over_time.push((k, s, wall));
            }
            if peak > memory_budget {
                t.over_memory.push((k, peak));
            }
            if s > t.slowest.1 {
                t.slowest = (k, s);
            }
            if wall > t.slowest_wall.1 {
                t.slowest_wall = (k, wall);
            }
            if peak > t.largest.1 {
                t.largest = (k, peak);
            }
        }
        std::panic::set_hook(quiet);
        t.wall_s = t0.elapsed().as_secs_f64();
        t
    }

    /// The one-line summary.
    pub fn summary(&self, name: &str) -> String {
        format!(
            "{name}: {} inputs, {} accepted, {} planned; {} panics, {} over the time budget, {} over the memory budget, {} broken properties; slowest input {} ({:.3} s CPU), slowest by the clock {} ({:.3} s), largest peak {} ({:.1} MB); wall {:.1} s",
            self.inputs,
            self.accepted,
            self.planned,
            self.panics.len(),
            self.over_time.len(),
            self.over_memory.len(),
            self.broken.len(),
            self.slowest.0,
            self.slowest.1,
            self.slowest_wall.0,
            self.slowest_wall.1,
            self.largest.0,
            self.largest.1 as f64 / 1e6,
            self.wall_s
        )
    }

    /// Panics with the failing inputs when there are any.
    pub fn assert_clean(&self, name: &str) {
        let clean = self.panics.is_empty()
            && self.over_time.is_empty()
            && self.over_memory.is_empty()
            && self.broken.is_empty();
        assert!(
            clean,
            "{}\npanics {:?}\nover time {:?}\nover memory {:?}\nbroken {:?}\nreproduce one with INSPECT_FUZZ_SEED={} INSPECT_FUZZ_ONLY=<index>",
            self.summary(name),
            &self.panics[..self.panics.len().min(20)],
            &self.over_time[..self.over_time.len().min(20)],
            &self.over_memory[..self.over_memory.len().min(20)],
            &self.broken[..self.broken.len().min(5)],
            base_seed()
        );
    }
}
