//! One centroidal-MPC solve at the walking horizon (20 x 0.05 s, Kuavo walk gait, 0.3 m/s), with the
//! persistent Clarabel instance updated in place, as the controller runs it at 50 Hz. Also a solve
//! that rebuilds the solver each time, and the standing case.
//!
//! Closing note (2-core machine shared with other builds, load average about 5, release):
//! - walking, N = 20 (480 variables, 640 rows), in place: criterion mean 5.8 ms; over the 1055
//!   solves of the run the solver's own wall times give median 4.7 ms, p99 12.1 ms, no failure;
//!   about 10 interior-point iterations per solve;
//! - walking, rebuilt each solve: 5.9 ms (setup costs little next to the factorisations);
//! - standing: 4.4 ms.
//!
//! The aim of a 2 ms median is not met on this loaded machine. In the closed loop
//! (`inspect walk`, 155 solves) the median was 4.0 ms and p99 11.9 ms, and the whole loop ran at
//! 1.7x real time, bounded by the simulator step (about 0.4 s of wall time per simulated second)
//! rather than by the MPC (about 0.2 s per simulated second at 50 Hz); the 10x aim is not met.

use controller::mpc::problem::fixture;
use controller::mpc::{MpcSettings, MpcSolver};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// One gait cycle of receding-horizon problems at 50 Hz for `settings` (walking at 0.3 m/s).
fn walking_ticks(settings: &MpcSettings) -> Vec<controller::mpc::CentroidalProblem> {
    (0..51)
        .map(|k| fixture(settings, true, 0.3, k as f64 * 0.02))
        .collect()
}

fn bench_horizon(c: &mut Criterion, name: &str, settings: MpcSettings) {
    let walking = walking_ticks(&settings);
    let mut solver = MpcSolver::new(settings.clone()).expect("settings");
    let mut k = 0;
    c.bench_function(&format!("mpc_walk_{name}_in_place"), |b| {
        b.iter(|| {
            let sol = solver
                .solve(black_box(&walking[k % walking.len()]))
                .expect("solve");
            k += 1;
            black_box(sol.status)
        })
    });
    eprintln!(
        "{name}: in-place walking solves: {} ({} failed), median {:.3} ms, p99 {:.3} ms",
        solver.stats.solves,
        solver.stats.failures,
        solver.stats.solve_time_quantile_s(0.5) * 1e3,
        solver.stats.solve_time_quantile_s(0.99) * 1e3
    );
}

fn bench_mpc(c: &mut Criterion) {
    // The controller's horizon (10 x 0.1 s) and the finer 20 x 0.05 s one it replaced, same run.
    let settings = MpcSettings::default();
    bench_horizon(c, "n10", settings.clone());
    bench_horizon(
        c,
        "n20",
        MpcSettings {
            horizon_nodes: 20,
            dt_s: 0.05,
            ..settings.clone()
        },
    );
    let walking = walking_ticks(&settings);
    let mut rebuild = MpcSolver::new(MpcSettings {
        rebuild_each_solve: true,
        ..settings.clone()
    })
    .expect("settings");
    let mut k = 0;
    c.bench_function("mpc_walk_n10_rebuild", |b| {
        b.iter(|| {
            let sol = rebuild
                .solve(black_box(&walking[k % walking.len()]))
                .expect("solve");
            k += 1;
            black_box(sol.status)
        })
    });
    let standing = fixture(&settings, false, 0.0, 0.0);
    let mut stand = MpcSolver::new(settings).expect("settings");
    c.bench_function("mpc_stand_n10_in_place", |b| {
        b.iter(|| black_box(stand.solve(black_box(&standing)).expect("solve").status))
    });
}

criterion_group!(benches, bench_mpc);
criterion_main!(benches);
