//! One physics step of the standing Kuavo 4Pro (26 joints, 32-DoF multibody, two box feet on the
//! ground, static feed-forward + implicit PD on every joint), at 1 ms and 2 ms steps; and the
//! whole walking loop (controller with its MPC, physics, the trial's checks) over 3 s of walking.
//!
//! The real-time factor is `dt / (time per step)` for the step, `3 s / (time per sample)` for the
//! loop. `inspect sim stand`, `inspect walk` and `inspect run` print the same figure for a whole
//! run.
//!
//! Closing note, measured 2026-12-14 on the shared 2-core VM under load average 5.6-6.4 (other
//! builds running; expect better on a quiet core), criterion medians:
//! - dt 1 ms, 1 substep: 313 us per step, real-time factor 3.2
//! - dt 2 ms, 1 substep: 239 us per step, real-time factor 8.4
//! - dt 1 ms, 2 substeps: 408 us per step, real-time factor 2.5
//!
//! Re-measured 2026-12-15 under load average 2.6-4.1: step 225 / 240 / 428 us (the same three);
//! walking loop 1.007 s per 3 s sample at the default 1 ms (real-time factor 2.98), 0.616 s with
//! physics and control at 2 ms (4.87; every walking trial still passes).
//!
//! A perf profile of 10 s of walking at 1 ms: Rapier's multibody takes about 58 % (the mass
//! matrix's `update_mass_matrix` and `quadform` 40 %, LU solves, one per motor, limit and contact
//! row, 10 %, the two LU factorisations 2.5 %, forward kinematics 3 %), the MPC's Clarabel solves
//! about 24 %; collision detection, the simulator's actuation and sensing, and the rest of the
//! controller are each below 1-2 %. The mass-matrix products run over all 32 columns of every
//! link's body Jacobian although only the columns of the link's own and ancestor DoFs (12 of 32
//! for a foot) are non-zero.
//!
//! With Rapier patched to run those products on the non-zero columns only (vendor/rapier3d-f64,
//! bit-identical results) and the MPC's iterative refinement at 1e-8: step 129-131 us at 1 ms and
//! 143-145 us at 2 ms; walking loop 0.590 s per 3 s sample at 1 ms (real-time factor 5.1).
//!
//! With the mass matrix also factored along the kinematic tree and its inverse formed once per
//! step (the constraint rows' solves become sums of a few of its columns), one quadform per link
//! and block adds (vendor/rapier3d-f64/PATCHED.md): step 94.3 us at 1 ms and 105 us at 2 ms;
//! walking loop 0.514 s per 3 s sample (real-time factor 5.8).

use controller::VelocityCommand;
use criterion::{Criterion, criterion_group, criterion_main};
use sim::stand::{HoldGains, hold_commands};
use sim::{
    NOMINAL_BASE_HEIGHT_M, SimSettings, SimWorld, standing_configuration, static_standing_torques,
};
use std::hint::black_box;
use testbed::trial::{WalkTask, WalkTrialConfig, run_walk_trial};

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

/// Simulated time of one walking-loop sample, s.
const WALK_SAMPLE_S: f64 = 3.0;

/// The whole control loop as the trials run it (controller tick with its 50 Hz MPC, physics step,
/// the trial's checks): 3 s of walking forward at 0.3 m/s from the standing start. The real-time
/// factor of the loop is 3 s over the time per sample.
fn bench_walk_loop(c: &mut Criterion) {
    let mut cfg = WalkTrialConfig::new(WalkTask::Velocity(VelocityCommand {
        vx_mps: 0.3,
        vy_mps: 0.0,
        yaw_rate_radps: 0.0,
    }));
    cfg.seed = 1;
    cfg.max_time_s = WALK_SAMPLE_S;
    let mut group = c.benchmark_group("walk_loop");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(20));
    group.bench_function("walk 3 s at 0.3 m/s (controller + physics)", |b| {
        b.iter(|| {
            let r = run_walk_trial(black_box(&cfg)).expect("trial runs");
            assert!(!r.fell, "the benchmark walk fell");
            black_box(r.time_s)
        })
    });
    group.finish();
}

criterion_group!(benches, bench, bench_walk_loop);
criterion_main!(benches);
