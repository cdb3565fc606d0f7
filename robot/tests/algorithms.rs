//! The rigid-body algorithms checked against each other and against finite differences.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::configuration::{integrate, random_configuration};
use robot::math::{DMatrix, DVector, Vector3, Vector6};
use robot::{
    Data, Model, ReferenceFrame, centroidal_momentum, com_jacobian, crba, forward_kinematics,
    frame_jacobian, kuavo_4pro, nonlinear_effects, rnea,
};

fn random_state(m: &Model, rng: &mut ChaCha8Rng) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let q = random_configuration(m, rng);
    let v = DVector::from_fn(m.nv, |_, _| rng.gen_range(-1.0..1.0));
    let a = DVector::from_fn(m.nv, |_, _| rng.gen_range(-1.0..1.0));
    (q, v, a)
}

fn unit(nv: usize, k: usize, eps: f64) -> DVector<f64> {
    let mut e = DVector::zeros(nv);
    e[k] = eps;
    e
}

#[test]
fn frame_jacobians_equal_finite_differences() {
    let m = kuavo_4pro().unwrap();
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let frames = [
        "zarm_r7_end_effector",
        "l_sole",
        "r_foot_toe",
        "camera",
        "base_link",
    ];
    for _ in 0..5 {
        let (q, _, _) = random_state(&m, &mut rng);
        forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
        for name in frames {
            let f = m.frame_id(name).unwrap();
            let jac = frame_jacobian(&m, &d, f, ReferenceFrame::LocalWorldAligned).unwrap();
            let jl = frame_jacobian(&m, &d, f, ReferenceFrame::Local).unwrap();
            let pose0 = d.world_from_frame[f];
            let mut d2 = Data::new(&m);
            let eps = 1e-6;
            for k in 0..m.nv {
                let qp = integrate(&m, q.as_slice(), unit(m.nv, k, eps).as_slice());
                let qm = integrate(&m, q.as_slice(), unit(m.nv, k, -eps).as_slice());
                forward_kinematics(&m, &mut d2, qp.as_slice()).unwrap();
                let pp = d2.world_from_frame[f];
                forward_kinematics(&m, &mut d2, qm.as_slice()).unwrap();
                let pm = d2.world_from_frame[f];
                let dp = (pp.translation.vector - pm.translation.vector) / (2.0 * eps);
                let dw = (pp.rotation * pm.rotation.inverse()).scaled_axis() / (2.0 * eps);
                for r in 0..3 {
                    assert!(
                        (jac[(r, k)] - dp[r]).abs() < 1e-6,
                        "{name} lin col {k}: {} vs {}",
                        jac[(r, k)],
                        dp[r]
                    );
                    assert!((jac[(3 + r, k)] - dw[r]).abs() < 1e-6, "{name} ang col {k}");
                }
                let rt = pose0.rotation.inverse();
                let dpl = rt * dp;
                let dwl = rt * dw;
                for r in 0..3 {
                    assert!(
                        (jl[(r, k)] - dpl[r]).abs() < 1e-6,
                        "{name} local lin col {k}"
                    );
                    assert!(
                        (jl[(3 + r, k)] - dwl[r]).abs() < 1e-6,
                        "{name} local ang col {k}"
                    );
                }
            }
        }
    }
}

#[test]
fn com_jacobian_equals_finite_differences() {
    let m = kuavo_4pro().unwrap();
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..5 {
        let (q, _, _) = random_state(&m, &mut rng);
        let jc = com_jacobian(&m, &mut d, q.as_slice()).unwrap().clone();
        let eps = 1e-6;
        for k in 0..m.nv {
            let cp = robot::center_of_mass(
                &m,
                &mut d,
                integrate(&m, q.as_slice(), unit(m.nv, k, eps).as_slice()).as_slice(),
            )
            .unwrap();
            let cm = robot::center_of_mass(
                &m,
                &mut d,
                integrate(&m, q.as_slice(), unit(m.nv, k, -eps).as_slice()).as_slice(),
            )
            .unwrap();
            let fd = (cp - cm) / (2.0 * eps);
            for r in 0..3 {
                assert!(
                    (jc[(r, k)] - fd[r]).abs() < 1e-6,
                    "col {k}: {} vs {}",
                    jc[(r, k)],
                    fd[r]
                );
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let m = kuavo_4pro().unwrap();
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let (q, _, _) = random_state(&m, &mut rng);
        let mm = crba(&m, &mut d, q.as_slice()).unwrap().clone();
        assert!((&mm - mm.transpose()).amax() < 1e-12);
        let eig = mm.clone().symmetric_eigenvalues();
        assert!(eig.min() > 0.0, "min eigenvalue {}", eig.min());
        assert!(
            (mm[(0, 0)] - 50.0).abs() < 1e-9,
            "base translational mass {}",
            mm[(0, 0)]
        );
    }
}

#[test]
fn rnea_equals_mass_matrix_times_acceleration_plus_bias() {
    let m = kuavo_4pro().unwrap();
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..50 {
        let (q, v, a) = random_state(&m, &mut rng);
        let tau = rnea(&m, &mut d, q.as_slice(), v.as_slice(), a.as_slice())
            .unwrap()
            .clone();
        let h = nonlinear_effects(&m, &mut d, q.as_slice(), v.as_slice())
            .unwrap()
            .clone();
        let mm = crba(&m, &mut d, q.as_slice()).unwrap().clone();
        let rhs = &mm * &a + h;
        let rel = (&tau - &rhs).amax() / tau.amax().max(1.0);
        assert!(rel < 1e-9, "relative mismatch {rel}");
    }
}

#[test]
fn centroidal_momentum_equals_sum_of_link_momenta() {
    let m = kuavo_4pro().unwrap();
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..20 {
        let (q, v, _) = random_state(&m, &mut rng);
        let hg = centroidal_momentum(&m, &mut d, q.as_slice(), v.as_slice()).unwrap();
        let com = d.com;
        // Direct sum over bodies: p = sum m_i v_ci, h = sum (I_i,world w_i + (c_i - com) x m_i v_ci).
        forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
        let mut p = Vector3::zeros();
        let mut h = Vector3::zeros();
        for (i, b) in m.bodies.iter().enumerate() {
            let pose = d.world_from_body[i];
            let c = pose.transform_point(&b.inertia.com_in_body.into()).coords;
            let fid = m
                .frames
                .iter()
                .position(|f| f.body == i && f.name == b.name)
                .unwrap();
            let jac = frame_jacobian(&m, &d, fid, ReferenceFrame::LocalWorldAligned).unwrap();
            let tw: Vector6<f64> = &jac * &v;
            let w = Vector3::new(tw[3], tw[4], tw[5]);
            let vo = Vector3::new(tw[0], tw[1], tw[2]);
            let vc = vo + w.cross(&(c - pose.translation.vector));
            let r = pose.rotation.to_rotation_matrix().into_inner();
            let iw = r * b.inertia.inertia_about_com * r.transpose();
            p += b.inertia.mass_kg * vc;
            h += iw * w + (c - com).cross(&(b.inertia.mass_kg * vc));
        }
        for k in 0..3 {
            assert!(
                (hg[k] - p[k]).abs() < 1e-9,
                "linear {k}: {} vs {}",
                hg[k],
                p[k]
            );
            assert!(
                (hg[3 + k] - h[k]).abs() < 1e-9,
                "angular {k}: {} vs {}",
                hg[3 + k],
                h[k]
            );
        }
    }
}

/// Energy balance under random joint torques, no contacts: dE/dt = tau_j . qd_j, integrated by RK4.
#[test]
fn energy_rate_equals_joint_power() {
    let m = kuavo_4pro().unwrap();
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let (mut q, v0, _) = random_state(&m, &mut rng);
    let mut v = v0 * 0.5;
    let mut tau = DVector::zeros(m.nv);
    for j in &m.joints {
        tau[j.idx_v] = rng.gen_range(-2.0..2.0);
    }
    let energy = |d: &mut Data, q: &DVector<f64>, v: &DVector<f64>| -> f64 {
        let mm = crba(&m, d, q.as_slice()).unwrap().clone();
        let ke = 0.5 * v.dot(&(&mm * v));
        let c = robot::center_of_mass(&m, d, q.as_slice()).unwrap();
        ke + m.total_mass_kg() * 9.81 * c.z
    };
    let accel = |d: &mut Data, q: &DVector<f64>, v: &DVector<f64>| -> DVector<f64> {
        let h = nonlinear_effects(&m, d, q.as_slice(), v.as_slice())
            .unwrap()
            .clone();
        let mm: DMatrix<f64> = crba(&m, d, q.as_slice()).unwrap().clone();
        mm.cholesky().unwrap().solve(&(&tau - h))
    };
    let dt = 1e-4;
    let steps = 1000;
    let e0 = energy(&mut d, &q, &v);
    let mut work = 0.0;
    let power = |v: &DVector<f64>| tau.dot(v);
    for _ in 0..steps {
        // RK4 on the Lie group: velocities are local, positions advance by integrate().
        let k1v = accel(&mut d, &q, &v);
        let k1q = v.clone();
        let q2 = integrate(&m, q.as_slice(), (&k1q * (dt / 2.0)).as_slice());
        let v2 = &v + &k1v * (dt / 2.0);
        let k2v = accel(&mut d, &q2, &v2);
        let k2q = v2.clone();
        let q3 = integrate(&m, q.as_slice(), (&k2q * (dt / 2.0)).as_slice());
        let v3 = &v + &k2v * (dt / 2.0);
        let k3v = accel(&mut d, &q3, &v3);
        let k3q = v3.clone();
        let q4 = integrate(&m, q.as_slice(), (&k3q * dt).as_slice());
        let v4 = &v + &k3v * dt;
        let k4v = accel(&mut d, &q4, &v4);
        let k4q = v4.clone();
        work += dt / 6.0 * (power(&v) + 2.0 * power(&v2) + 2.0 * power(&v3) + power(&v4));
        let dq = (&k1q + &k2q * 2.0 + &k3q * 2.0 + &k4q) * (dt / 6.0);
        q = integrate(&m, q.as_slice(), dq.as_slice());
        v += (&k1v + &k2v * 2.0 + &k3v * 2.0 + &k4v) * (dt / 6.0);
    }
    let e1 = energy(&mut d, &q, &v);
    let de = e1 - e0;
    eprintln!("energy change {de:.6e} J, joint work {work:.6e} J");
    assert!(
        work.abs() > 1e-3,
        "the test must exercise non-trivial power (work {work})"
    );
    assert!(
        (de - work).abs() < 1e-4 * (1.0 + work.abs()),
        "dE {de} vs work {work}"
    );
}
