//! Every exact formulation's optimum equals brute-force enumeration on small random instances
//! (at most 9 candidates); the heuristic is feasible and never below the optimum.

use planner::selection::mip::{self, Formulation, MipLimits};
use planner::selection::{brute_force, heuristic, testing::random_instance};
use proptest::prelude::*;

const LIMITS: MipLimits = MipLimits {
    time_limit_s: 30.0,
    relative_gap: 1e-9,
};

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]
    #[test]
    fn formulations_match_enumeration(m in 2usize..=9, n in 1usize..=7, seed in 0u64..10_000) {
        let inst = random_instance(m, n, seed);
        let exact = brute_force::solve(&inst).unwrap();
        prop_assert!(inst.covers_all(&exact.route));
        let h = heuristic::solve(&inst).unwrap();
        prop_assert!(inst.covers_all(&h.route));
        prop_assert!(h.objective >= exact.objective - 1e-9);
        for f in [Formulation::Mtz, Formulation::CutLoop] {
            for start in [None, Some(h.route.as_slice())] {
                let s = mip::solve(&inst, f, start, &LIMITS).unwrap();
                prop_assert!(inst.covers_all(&s.route));
                prop_assert!((s.objective - exact.objective).abs() < 1e-6,
                    "{:?} start {}: {} vs {}", f, start.is_some(), s.objective, exact.objective);
                prop_assert!(s.bound <= exact.objective + 1e-6);
                prop_assert!(s.gap <= 1e-6);
            }
        }
    }
}
