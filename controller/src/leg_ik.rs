//! Leg inverse kinematics: the 6-joint chains from `base_link` to each sole frame, solved by the
//! robot crate's damped least squares warm-started from the previous answer (a few iterations per
//! control tick, no random restarts).

use crate::types::Foot;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::math::Isometry3;
use robot::{IkChain, IkSettings, IkTarget, Model};

/// The sole frames, left then right (the robot crate's).
pub use robot::standing::SOLE_FRAMES;

/// Both legs' IK chains.
#[derive(Clone, Debug)]
pub(crate) struct LegIk {
    chains: [IkChain; 2],
    settings: IkSettings,
    rng: ChaCha8Rng,
    /// Indices into `q` of each leg's six joints, chain order.
    pub idx_q: [[usize; 6]; 2],
    /// Indices into `v` of each leg's six joints, chain order.
    pub idx_v: [[usize; 6]; 2],
}

impl LegIk {
    /// Builds the chains; fails if the model lacks the sole frames or a leg is not 6 joints.
    pub fn new(model: &Model) -> crate::Result<Self> {
        let chains = [
            IkChain::new(model, "base_link", SOLE_FRAMES[0])?,
            IkChain::new(model, "base_link", SOLE_FRAMES[1])?,
        ];
        let mut idx_q = [[0; 6]; 2];
        let mut idx_v = [[0; 6]; 2];
        for (leg, chain) in chains.iter().enumerate() {
            if chain.joints.len() != 6 {
                return Err(crate::Error::DimensionMismatch {
                    what: "leg chain joints",
                    expected: 6,
                    got: chain.joints.len(),
                });
            }
            for (k, &j) in chain.joints.iter().enumerate() {
                idx_q[leg][k] = model.joints[j].idx_q;
                idx_v[leg][k] = model.joints[j].idx_v;
            }
        }
        let settings = IkSettings {
            max_iterations: 12,
            max_restarts: 0,
            position_tolerance_m: 2e-5,
            orientation_tolerance_rad: 2e-4,
            orientation_weight_m: 1.0,
            damping: 1e-3,
            ..IkSettings::default()
        };
        Ok(Self {
            chains,
            settings,
            rng: ChaCha8Rng::seed_from_u64(0),
            idx_q,
            idx_v,
        })
    }

    /// Joint angles that put `foot`'s sole at `base_from_sole`, starting from `q_init` (chain
    /// order). Returns the best iterate even when the target is out of reach.
    pub fn solve(
        &mut self,
        foot: Foot,
        base_from_sole: &Isometry3<f64>,
        q_init: &[f64; 6],
    ) -> [f64; 6] {
        let target = IkTarget::pose(base_from_sole);
        let chain = &self.chains[foot.index()];
        match chain.solve(&target, q_init, None, &self.settings, &mut self.rng) {
            Ok(r) => {
                let mut out = [0.0; 6];
                out.copy_from_slice(&r.q);
                out
            }
            Err(_) => *q_init,
        }
    }

    /// The sole pose in the base frame for leg angles `q_leg` (chain order).
    #[cfg(test)]
    fn forward(&self, foot: Foot, q_leg: &[f64; 6]) -> Isometry3<f64> {
        self.chains[foot.index()].forward(q_leg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot::math::{Translation3, UnitQuaternion};

    #[test]
    fn reaches_a_standing_pose_from_a_warm_start() {
        let model = robot::kuavo_4pro().unwrap();
        let mut ik = LegIk::new(&model).unwrap();
        let q0 = [0.0, 0.0, -0.3, 0.6, -0.3, 0.0];
        let start = ik.forward(Foot::Left, &q0);
        let target = Isometry3::from_parts(
            Translation3::from(
                start.translation.vector + robot::math::Vector3::new(0.05, 0.01, 0.03),
            ),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 0.1),
        );
        let mut q = q0;
        for _ in 0..5 {
            q = ik.solve(Foot::Left, &target, &q);
        }
        let reached = ik.forward(Foot::Left, &q);
        assert!((reached.translation.vector - target.translation.vector).norm() < 1e-4);
        assert!(reached.rotation.angle_to(&target.rotation) < 1e-3);
    }
}
