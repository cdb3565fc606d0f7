//! One centroidal-MPC solve at the walking horizon (10 x 0.1 s, the controller's; and the finer
//! 20 x 0.05 s in the same process for the ratio), Kuavo walk gait at 0.3 m/s, with the persistent
//! Clarabel instance updated in place as the controller runs it at 50 Hz. Also a solve that
//! rebuilds the solver each time, and the standing case.
//!
//! Closing note (2-core machine shared with two parallel builds, load average 6.3, release):
//! - walking, N = 10 (240 variables), in place: criterion 1.94 ms; over the 4147 solves of the run
//!   the solver's own wall times give median 1.60 ms, p99 6.25 ms, no failure;
//! - walking, N = 20 (480 variables), in place: criterion 3.28 ms, median 3.23 ms, p99 4.97 ms:
//!   N = 10 takes 0.49x the time of N = 20;
//! - N = 10 rebuilt each solve: 1.97 ms (the setup costs little next to the factorisations);
//!   standing: 1.58 ms.
//!
//! The 2 ms median aim is met at N = 10 even on the loaded machine.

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
