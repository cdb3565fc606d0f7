//! One centroidal-MPC solve at the walking horizon (20 x 0.05 s, Kuavo walk gait, 0.3 m/s), with the
//! persistent Clarabel instance updated in place, as the controller runs it at 50 Hz. Also a solve
//! that rebuilds the solver each time, and the standing case.

use controller::mpc::problem::fixture;
use controller::mpc::{MpcSettings, MpcSolver};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench_mpc(c: &mut Criterion) {
    let settings = MpcSettings::default();
    // 26 receding-horizon ticks (one gait cycle at 50 Hz), cycled.
    let walking: Vec<_> = (0..51)
        .map(|k| fixture(&settings, true, 0.3, k as f64 * 0.02))
        .collect();
    let standing = fixture(&settings, false, 0.0, 0.0);

    let mut solver = MpcSolver::new(settings.clone()).expect("settings");
    let mut k = 0;
    c.bench_function("mpc_walk_n20_in_place", |b| {
        b.iter(|| {
            let sol = solver
                .solve(black_box(&walking[k % walking.len()]))
                .expect("solve");
            k += 1;
            black_box(sol.status)
        })
    });
    let mut rebuild = MpcSolver::new(MpcSettings {
        rebuild_each_solve: true,
        ..settings.clone()
    })
    .expect("settings");
    let mut k = 0;
    c.bench_function("mpc_walk_n20_rebuild", |b| {
        b.iter(|| {
            let sol = rebuild
                .solve(black_box(&walking[k % walking.len()]))
                .expect("solve");
            k += 1;
            black_box(sol.status)
        })
    });
    let mut stand = MpcSolver::new(settings).expect("settings");
    c.bench_function("mpc_stand_n20_in_place", |b| {
        b.iter(|| black_box(stand.solve(black_box(&standing)).expect("solve").status))
    });
    eprintln!(
        "in-place walking solves: {} ({} failed), median {:.3} ms, p99 {:.3} ms",
        solver.stats.solves,
        solver.stats.failures,
        solver.stats.solve_time_quantile_s(0.5) * 1e3,
        solver.stats.solve_time_quantile_s(0.99) * 1e3
    );
}

criterion_group!(benches, bench_mpc);
criterion_main!(benches);
