//! One physics step of the standing Kuavo 4Pro (26 joints, 32-DoF multibody, two box feet on the
//! ground, static feed-forward + implicit PD on every joint), at 1 ms and 2 ms steps.
//!
//! The real-time factor is `dt / (time per step)`. `inspect sim stand` prints the same figure for a
//! whole run.
//!
//! Closing note, measured 2026-12-14 on the shared 2-core VM under load average 5.6-6.4 (other
//! builds running; expect better on a quiet core), criterion medians:
//! - dt 1 ms, 1 substep: 313 us per step, real-time factor 3.2
//! - dt 2 ms, 1 substep: 239 us per step, real-time factor 8.4
//! - dt 1 ms, 2 substeps: 408 us per step, real-time factor 2.5
//!
//! A perf profile of a stand puts 57 % of the time in Rapier's dense multibody mass matrix
//! (`update_mass_matrix` and its `quadform`), 19 % in LU solves (one per motor, limit and contact
//! row), and the simulator's own actuation and sensing below 1 %.

use criterion::{Criterion, criterion_group, criterion_main};
use sim::stand::{HoldGains, hold_commands};
use sim::{
    NOMINAL_BASE_HEIGHT_M, SimSettings, SimWorld, standing_configuration, static_standing_torques,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let m = robot::kuavo_4pro().expect("shipped URDF loads");
    let q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).expect("standing pose");
    let stance = static_standing_torques(&m, q.as_slice()).expect("static torques");
    let cmds = hold_commands(&m, q.as_slice(), &stance, &HoldGains::default());
    let mut group = c.benchmark_group("sim");
    for (dt_s, substeps) in [(0.001, 1), (0.002, 1), (0.001, 2)] {
        let settings = SimSettings {
            dt_s,
            substeps,
            ..Default::default()
        };
        let mut w = SimWorld::new(&m, &settings).expect("world");
        w.set_configuration(q.as_slice(), &vec![0.0; m.nv])
            .expect("q");
        // Settle the contacts first: the benchmark measures a standing robot.
        for _ in 0..200 {
            w.step(&cmds).expect("step");
        }
        let name = format!(
            "step standing, dt {} ms x {} substep(s)",
            dt_s * 1e3,
            substeps
        );
        group.bench_function(name, |b| {
            b.iter(|| black_box(w.step(black_box(&cmds)).expect("step").t_s))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
