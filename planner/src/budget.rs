//! Resource bounds, checked before anything is allocated: how many base cells the IK sampling
//! (stage 1) visits, how many IK attempts that is at most and how much memory it holds, from the
//! number of targets, the arm's reach disc and the lattice cell; and the most targets a problem
//! may have. [`check`] refuses a problem above the caps with a message that says how to fix it;
//! the scenario checker runs it with [`NOMINAL_REACH_M`] before the robot model is loaded, the
//! planner with the model's own reach.

use crate::error::Error;
use crate::settings::PlannerSettings;
use robot::number::compact;
use std::f64::consts::PI;

/// Most targets one problem may have (the paper plans up to 50; the MIP's size grows with the
/// square of the candidates, and each unreachable target's diagnosis takes about 0.3 s).
pub const MAX_TARGETS: usize = 200;
/// Most base cells in one target's reach disc: the Kuavo's at a 5 mm lattice. A region's
/// sampling time grows faster than its cells (its margin and circle queries measure each cell's
/// distance to the region's boundary): 14 targets take 0.1 s at the default 20 mm, 2 s at 5 mm,
/// and three take 12 s at 2.4 mm (two cores).
pub const MAX_CELLS_PER_TARGET: f64 = 6.6e4;
/// Most base cells in the reach discs of all targets together: 15 targets at a 5 mm lattice
/// (the sedan's 14 take 2 s on two cores), or the 200 allowed at the default 20 mm (8e5), and
/// 160 MB of regions. A target no heading reaches costs the sampling up to eight times its
/// disc (every heading tried, densely seeded): 15 s on two cores at this limit.
pub const MAX_SAMPLED_CELLS: f64 = 1e6;
/// Shoulder-to-flange reach of the Kuavo 4Pro's arm (long arm, biped_s45), m, rounded up: the
/// radius of every reach disc, used for the estimate before the robot model is loaded.
pub const NOMINAL_REACH_M: f64 = 0.72;
/// Headings the sampling may try per target (the side's, the facing one, five around the
/// vehicle-facing one, and the first again densely seeded).
const HEADINGS_PER_TARGET: f64 = 8.0;
/// IK solves a cell may get (its first try and two warm-started retries).
const SOLVES_PER_CELL: f64 = 3.0;
/// Bytes a feasible cell holds until the plan is done: the mask entry, seven arm angles and the
/// map nodes that hold them.
const RETAINED_BYTES_PER_CELL: f64 = 160.0;
/// Bytes per cell of a region's work arrays while it is sampled (state, tries, solution slot).
const WORK_BYTES_PER_CELL: f64 = 26.0;

/// What stage 1 costs at most.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Base cells inside the reach discs, summed over targets (one heading each).
    pub cells: f64,
    /// IK solves at most (every heading tried, every retry).
    pub ik_attempts: f64,
    /// Peak memory of the regions and one region's work arrays per thread, bytes.
    pub memory_bytes: f64,
}

/// The estimate for `n_targets` targets, reach discs of radius `reach_m` and lattice cell
/// `cell_m`, with `threads` sampling in parallel.
pub fn estimate(n_targets: usize, reach_m: f64, cell_m: f64, threads: usize) -> Estimate {
    let per_target = PI * reach_m * reach_m / (cell_m * cell_m);
    let cells = n_targets as f64 * per_target;
    let side = 2.0 * reach_m / cell_m + 1.0;
    Estimate {
        cells,
        ik_attempts: cells * HEADINGS_PER_TARGET * SOLVES_PER_CELL,
        memory_bytes: cells * RETAINED_BYTES_PER_CELL
            + threads.max(1) as f64 * side * side * WORK_BYTES_PER_CELL,
    }
}

/// Refuses a problem above the caps: too many targets, or a lattice so fine that the sampling
/// would visit more than [`MAX_SAMPLED_CELLS`]. The error names the field (`targets` or
/// `grid_cell_m`), the estimate, the limit and the value that fits.
pub fn check(
    settings: &PlannerSettings,
    n_targets: usize,
    reach_m: f64,
) -> Result<Estimate, Error> {
    if n_targets > MAX_TARGETS {
        return Err(Error::TooLarge {
            field: "targets",
            problem: format!(
                "{n_targets} targets; the limit is {MAX_TARGETS}: split the inspection into scenarios of at most {MAX_TARGETS} targets"
            ),
        });
    }
    let cell_m = settings.grid_cell_m;
    let e = estimate(n_targets, reach_m, cell_m, rayon::current_num_threads());
    let per_target = estimate(1, reach_m, cell_m, 1).cells;
    // A NaN estimate (a NaN cell or reach) is refused too.
    if per_target.is_nan() || per_target > MAX_CELLS_PER_TARGET {
        let fits = (PI * reach_m * reach_m / MAX_CELLS_PER_TARGET).sqrt();
        return Err(Error::TooLarge {
            field: "grid_cell_m",
            problem: format!(
                "{} m gives {} base cells in each target's reach disc ({} m); the limit is {}: use grid_cell_m >= {}",
                compact(cell_m),
                compact(round_sig(per_target, 2)),
                compact(reach_m),
                compact(MAX_CELLS_PER_TARGET),
                compact(round_up_sig(fits, 2)),
            ),
        });
    }
    if e.cells > MAX_SAMPLED_CELLS {
        let fits = (n_targets as f64 * PI * reach_m * reach_m / MAX_SAMPLED_CELLS).sqrt();
        return Err(Error::TooLarge {
            field: "grid_cell_m",
            problem: format!(
                "{} m gives {} base cells to sample ({n_targets} target{}, reach disc {} m, about {} of memory); the limit is {}: use grid_cell_m >= {} or fewer targets",
                compact(cell_m),
                compact(round_sig(e.cells, 2)),
                if n_targets == 1 { "" } else { "s" },
                compact(reach_m),
                bytes(e.memory_bytes),
                compact(MAX_SAMPLED_CELLS),
                compact(round_up_sig(fits, 2)),
            ),
        });
    }
    Ok(e)
}

/// `x` to `digits` significant digits.
fn round_sig(x: f64, digits: i32) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.log10().floor() as i32);
    (x * scale).round() / scale
}

/// `x` rounded up to `digits` significant digits (so that the advice always fits).
fn round_up_sig(x: f64, digits: i32) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.log10().floor() as i32);
    (x * scale).ceil() / scale
}

/// A byte count for people: `1.6 TB`, `640 MB`.
fn bytes(b: f64) -> String {
    if !b.is_finite() {
        return compact(b);
    }
    let units = [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)];
    for (name, size) in units {
        if b >= size {
            return format!("{} {name}", compact(round_sig(b / size, 2)));
        }
    }
    format!("{} B", b.round())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nominal_reach_bounds_the_shipped_arm() {
        let model = robot::kuavo_4pro().unwrap();
        let problem = crate::synthetic::box_car_problem(1, 1, PlannerSettings::default());
        let arm = crate::ik_sampling::ArmModel::new(&model, &problem).unwrap();
        assert!(
            arm.reach_m() <= NOMINAL_REACH_M && arm.reach_m() > 0.95 * NOMINAL_REACH_M,
            "reach {}",
            arm.reach_m()
        );
    }

    #[test]
    fn a_fine_grid_is_refused_with_the_cell_that_fits() {
        let at = |grid_cell_m| PlannerSettings {
            grid_cell_m,
            ..Default::default()
        };
        let e = check(&at(1e-6), 14, NOMINAL_REACH_M)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "grid_cell_m: 1e-6 m gives 1.6e12 base cells in each target's reach disc (0.72 m); the limit is 66000: use grid_cell_m >= 0.005"
        );
        assert!(check(&at(0.0005), 1, NOMINAL_REACH_M).is_err());
        // The advice fits; many targets at that cell do not.
        assert!(check(&at(0.005), 14, NOMINAL_REACH_M).is_ok());
        let e = check(&at(0.005), 100, NOMINAL_REACH_M)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("the limit is 1e6: use grid_cell_m >= 0.013 or fewer targets"),
            "{e}"
        );
        // The default lattice fits the most targets.
        assert!(check(&PlannerSettings::default(), MAX_TARGETS, NOMINAL_REACH_M).is_ok());
        let e = check(
            &PlannerSettings::default(),
            MAX_TARGETS + 1,
            NOMINAL_REACH_M,
        );
        assert!(e.unwrap_err().to_string().contains("the limit is 200"));
    }

    #[test]
    fn byte_counts_and_rounding_read_well() {
        assert_eq!(bytes(1.6e12), "1.6 TB");
        assert_eq!(bytes(640e6), "640 MB");
        assert_eq!(round_up_sig(0.002_31, 2), 0.0024);
        assert_eq!(round_sig(2.345e13, 2), 2.3e13);
    }
}
