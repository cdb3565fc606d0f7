//! Rigid-body algorithms on the Kuavo 4Pro: reading its URDF, FK, frame Jacobian, RNEA, CRBA, CMM and
//! one IK solve.

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::math::{DVector, Isometry3};
use robot::{
    AnalyticArm, Data, IkChain, IkSettings, IkTarget, Model, ReferenceFrame,
    centroidal_momentum_matrix, crba, forward_kinematics, frame_jacobian, kuavo_4pro,
    kuavo_urdf_path, random_configuration, rnea,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let m = kuavo_4pro().expect("shipped URDF loads");
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let q = random_configuration(&m, &mut rng);
    let v = DVector::from_fn(m.nv, |_, _| rng.gen_range(-1.0..1.0));
    let a = DVector::from_fn(m.nv, |_, _| rng.gen_range(-1.0..1.0));
    let hand = m.frame_id("zarm_r7_end_effector").unwrap();

    let urdf = std::fs::read_to_string(kuavo_urdf_path()).unwrap();
    c.bench_function("Model::from_urdf_str (Kuavo 4Pro, 26 kB)", |b| {
        b.iter(|| Model::from_urdf_str(black_box(&urdf), "kuavo_4pro.urdf").unwrap())
    });

    c.bench_function("forward_kinematics (27 bodies, 48 frames)", |b| {
        b.iter(|| forward_kinematics(&m, &mut d, black_box(q.as_slice())).unwrap())
    });
    forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
    c.bench_function("frame_jacobian (right hand)", |b| {
        b.iter(|| {
            frame_jacobian(&m, &d, black_box(hand), ReferenceFrame::LocalWorldAligned).unwrap()
        })
    });
    c.bench_function("rnea", |b| {
        b.iter(|| {
            rnea(
                &m,
                &mut d,
                black_box(q.as_slice()),
                v.as_slice(),
                a.as_slice(),
            )
            .unwrap();
        })
    });
    c.bench_function("crba", |b| {
        b.iter(|| {
            crba(&m, &mut d, black_box(q.as_slice())).unwrap();
        })
    });
    c.bench_function("centroidal_momentum_matrix", |b| {
        b.iter(|| {
            centroidal_momentum_matrix(&m, &mut d, black_box(q.as_slice())).unwrap();
        })
    });

    let chain = IkChain::new(&m, "base_link", "zarm_r7_end_effector").unwrap();
    let goals: Vec<IkTarget> = (0..256)
        .map(|_| {
            let qg: Vec<f64> = (0..7)
                .map(|k| rng.gen_range(chain.lower_rad[k]..=chain.upper_rad[k]))
                .collect();
            IkTarget::pose(&chain.forward(&qg))
        })
        .collect();
    let once = IkSettings {
        max_restarts: 0,
        ..IkSettings::default()
    };
    let mut k = 0;
    c.bench_function("ik attempt (7-DoF arm, one start, <= 80 iterations)", |b| {
        b.iter(|| {
            k = (k + 1) % goals.len();
            chain
                .solve(&goals[k], &[0.0; 7], None, &once, &mut rng)
                .unwrap()
        })
    });
    let analytic = AnalyticArm::new(&chain).expect("the Kuavo arm has a closed-form solver");
    let poses: Vec<Isometry3<f64>> = (0..256)
        .map(|_| {
            let qg: Vec<f64> = (0..7)
                .map(|k| rng.gen_range(chain.lower_rad[k]..=chain.upper_rad[k]))
                .collect();
            chain.forward(&qg)
        })
        .collect();
    let mut sols = Vec::with_capacity(8);
    c.bench_function(
        "analytic ik (7-DoF arm, every branch at one last angle)",
        |b| {
            b.iter(|| {
                k = (k + 1) % poses.len();
                sols.clear();
                analytic.solve_with_last(black_box(&poses[k]), 0.1, &mut sols);
                sols.len()
            })
        },
    );
    c.bench_function("ik solve (7-DoF arm, with restarts)", |b| {
        b.iter(|| {
            k = (k + 1) % goals.len();
            chain
                .solve(&goals[k], &[0.0; 7], None, &IkSettings::default(), &mut rng)
                .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
