//! The MIP of paper section III.C, modelled with good_lp and solved by CBC (built from source
//! by `cbc-src`).
//!
//! Variables: `z_i` (stop at candidate i), `o_ij` (walk from node i to node j). Constraints,
//! as in the paper: terminal (`z_0 = z_{m+1} = 1`, one arc out of the start, one into the end),
//! coverage `W z >= 1`, flow conservation `sum_j o_ij = sum_j o_ji = z_i`, total flow
//! `sum o = sum z + 1`, and one of two sub-tour eliminations:
//! - [`Formulation::Mtz`], the paper's order variables `gamma`:
//!   `gamma_0 = 0, gamma_{m+1} = m + 1, z_i <= gamma_i <= m z_i`,
//!   `gamma_i - gamma_j + (m + 2) o_ij <= m + 1`;
//! - [`Formulation::CutLoop`], stronger: generalized sub-tour elimination cuts found by
//!   minimum-cut separation, first on the linear relaxation and then on each integer solution
//!   that still holds a sub-tour, over undirected edges when the travel times are symmetric
//!   ([`cut_loop`]).
//!
//! Objective `alpha sum z + (1/v) sum o_ij d_ij - lambda sum_{i in O} z_i`. The paper's warm
//! start sets `z_i = 1` in `O`; here the start is a complete feasible route from
//! [`super::heuristic`]. Its objective is given to CBC as the cutoff (nodes that cannot beat it
//! are pruned) rather than as a MIP start: CBC 2.10's C-interface `Cbc_setInitialSolution` can
//! return wrong optima (coin-or/Cbc#203), which the brute-force tests reproduced.

use super::{Selection, SelectionInstance};
use crate::error::Error;

mod cut_loop;
mod cuts;
mod model;
mod routes;
mod subtour;
use good_lp::{
    Expression, ProblemVariables, Solution, SolverModel, Variable, coin_cbc, constraint, variable,
};
use std::collections::BTreeMap;

/// Which sub-tour elimination to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// The paper's MTZ order constraints.
    Mtz,
    /// Generalized sub-tour cuts separated on the relaxation, then on each integer solution.
    CutLoop,
}

/// Solver limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MipLimits {
    /// Wall-clock limit over all rounds, s.
    pub time_limit_s: f64,
    /// Relative gap at which CBC stops.
    pub relative_gap: f64,
}

struct Built {
    z: Vec<Variable>,
    o: BTreeMap<(usize, usize), Variable>,
}

fn arcs(inst: &SelectionInstance) -> Vec<(usize, usize)> {
    let m = inst.m();
    let mut out = Vec::new();
    for i in 0..=m {
        for j in 1..=m + 1 {
            if i != j && !(i == 0 && j == m + 1 && inst.n_targets > 0) {
                out.push((i, j));
            }
        }
    }
    out
}

/// Solves the MIP. `start` is a feasible route used as the first incumbent.
pub fn solve(
    inst: &SelectionInstance,
    formulation: Formulation,
    start: Option<&[usize]>,
    limits: &MipLimits,
) -> Result<Selection, Error> {
    inst.validate()?;
    match formulation {
        Formulation::CutLoop => cut_loop::solve(inst, start, limits),
        Formulation::Mtz => solve_mtz(inst, start, limits),
    }
}

/// The paper's formulation, MTZ order constraints, in one CBC solve.
fn solve_mtz(
    inst: &SelectionInstance,
    start: Option<&[usize]>,
    limits: &MipLimits,
) -> Result<Selection, Error> {
    let m = inst.m();
    let end = m + 1;
    // The start route's objective, used as CBC's cutoff.
    let start = start.filter(|r| inst.covers_all(r) && r.iter().all(|&k| k < m));
    let start_obj = start.map(|r| inst.objective(r));
    let mut vars = ProblemVariables::new();
    let z: Vec<Variable> = (0..m).map(|_| vars.add(variable().binary())).collect();
    let mut o = BTreeMap::new();
    for (i, j) in arcs(inst) {
        o.insert((i, j), vars.add(variable().binary()));
    }
    let gamma: Vec<Variable> = (0..=end)
        .map(|_| vars.add(variable().min(0.0).max((m + 1) as f64)))
        .collect();
    let b = Built { z, o };
    // Objective: alpha sum z - lambda sum_{O} z + (1/v) sum o d.
    let mut obj = Expression::from(0.0);
    for k in 0..m {
        obj += inst.stop_cost(k) * b.z[k];
    }
    for (&(i, j), &v) in &b.o {
        obj += inst.travel_s(i, j) * v;
    }
    let mut model = vars.minimise(obj).using(coin_cbc);
    model.set_parameter("log", "0");
    model.set_parameter("sec", &format!("{}", limits.time_limit_s.max(1.0).ceil()));
    model.set_parameter("ratioGap", &format!("{}", limits.relative_gap));
    if let Some(c) = start_obj {
        model.set_parameter("cutoff", &format!("{}", c + 1e-6 * (1.0 + c.abs())));
    }
    // Terminal constraints.
    let out0: Expression = (1..=end).filter_map(|j| b.o.get(&(0, j))).copied().sum();
    model.add_constraint(constraint!(out0 == 1.0));
    let in_end: Expression = (0..=m).filter_map(|i| b.o.get(&(i, end))).copied().sum();
    model.add_constraint(constraint!(in_end == 1.0));
    // Coverage W z >= 1.
    for t in 0..inst.n_targets {
        let e: Expression = (0..m)
            .filter(|&k| inst.cover[k].contains(&t))
            .map(|k| b.z[k])
            .sum();
        model.add_constraint(constraint!(e >= 1.0));
    }
    // Flow conservation.
    for k in 0..m {
        let n = k + 1;
        let out: Expression = (1..=end).filter_map(|j| b.o.get(&(n, j))).copied().sum();
        let inn: Expression = (0..=m).filter_map(|i| b.o.get(&(i, n))).copied().sum();
        model.add_constraint(constraint!(out - b.z[k] == 0.0));
        model.add_constraint(constraint!(inn - b.z[k] == 0.0));
    }
    // Total flow: sum o = sum z + 1 (start and end counted as visited).
    let all_o: Expression = b.o.values().copied().sum();
    let all_z: Expression = b.z.iter().copied().sum();
    model.add_constraint(constraint!(all_o - all_z == 1.0));
    let big = (m + 2) as f64;
    model.add_constraint(constraint!(gamma[0] == 0.0));
    model.add_constraint(constraint!(gamma[end] == (m + 1) as f64));
    for k in 0..m {
        model.add_constraint(constraint!(gamma[k + 1] - b.z[k] >= 0.0));
        model.add_constraint(constraint!(gamma[k + 1] - (m as f64) * b.z[k] <= 0.0));
    }
    for (&(i, j), &v) in &b.o {
        model.add_constraint(constraint!(gamma[i] - gamma[j] + big * v <= (m + 1) as f64));
    }
    let sol = match model.solve() {
        Ok(sol) => sol,
        // Nothing beats the cutoff: the start route is optimal.
        Err(good_lp::ResolutionError::Infeasible) if start_obj.is_some() => {
            let route = start.unwrap_or_default().to_vec();
            let obj = inst.objective(&route);
            let mut s = Selection::new(route, obj, obj, true, "mip_start");
            s.solves = 1;
            return Ok(s);
        }
        Err(e) => return Err(Error::Solver(format!("CBC: {e}"))),
    };
    let raw = sol.model();
    let proven = raw.is_proven_optimal();
    let bound = raw.best_possible_value();
    let succ: BTreeMap<usize, usize> =
        b.o.iter()
            .filter(|(_, v)| sol.value(**v) > 0.5)
            .map(|(&(i, j), _)| (i, j))
            .collect();
    let mut on_path = vec![false; end + 1];
    let mut route = Vec::new();
    let mut at = 0;
    on_path[0] = true;
    while let Some(&nx) = succ.get(&at) {
        if on_path[nx] {
            break;
        }
        on_path[nx] = true;
        if nx == end {
            break;
        }
        route.push(nx - 1);
        at = nx;
    }
    if !inst.covers_all(&route) {
        return Err(Error::Solver(
            "CBC returned a route that misses targets".into(),
        ));
    }
    let objective = inst.objective(&route);
    let mut s = Selection::new(route, objective, bound, proven, "mip-mtz");
    s.solves = 1;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::selection::{brute_force, heuristic, testing::random_instance};

    const LIMITS: MipLimits = MipLimits {
        time_limit_s: 30.0,
        relative_gap: 1e-9,
    };

    #[test]
    fn both_formulations_match_brute_force_on_small_instances() {
        for seed in 0..8 {
            let inst = random_instance(7, 6, seed);
            let b = brute_force::solve(&inst).unwrap();
            for f in [Formulation::Mtz, Formulation::CutLoop] {
                let s = solve(&inst, f, None, &LIMITS).unwrap();
                assert!(
                    (s.objective - b.objective).abs() < 1e-6,
                    "seed {seed} {f:?}: {} vs {}",
                    s.objective,
                    b.objective
                );
                assert!(s.gap <= 1e-6, "{}", s.gap);
            }
            let h = heuristic::solve(&inst).unwrap();
            let w = solve(&inst, Formulation::CutLoop, Some(&h.route), &LIMITS).unwrap();
            assert!(
                (w.objective - b.objective).abs() < 1e-6,
                "seed {seed}: warm {w:?} vs {b:?} heuristic {h:?}"
            );
        }
    }

    /// The instance with its travel times made direction-dependent (each way between two nodes
    /// lengthened by its own random factor: the cut loop then models arcs, not edges) and a stop
    /// time of its own at each candidate, as the route's time model gives them.
    fn asymmetric(mut inst: SelectionInstance, seed: u64) -> SelectionInstance {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        for t in inst.travel_time_s.iter_mut().flatten() {
            *t *= rng.gen_range(1.0..1.8);
        }
        for t in inst.stop_time_s.iter_mut() {
            *t = rng.gen_range(4.0..16.0);
        }
        inst
    }

    #[test]
    fn the_arc_model_matches_brute_force_on_asymmetric_travel() {
        for seed in 0..12 {
            let inst = asymmetric(random_instance(8, 6, seed), seed);
            assert!(inst.travel_s(1, 2) != inst.travel_s(2, 1));
            let b = brute_force::solve(&inst).unwrap();
            let h = heuristic::solve(&inst).unwrap();
            for start in [None, Some(h.route.as_slice())] {
                let s = solve(&inst, Formulation::CutLoop, start, &LIMITS).unwrap();
                assert!(inst.covers_all(&s.route));
                assert!(
                    (s.objective - b.objective).abs() < 1e-6,
                    "seed {seed}: {} vs {}",
                    s.objective,
                    b.objective
                );
                assert!(s.proven_optimal && s.bound <= b.objective + 1e-6);
            }
        }
    }

    #[test]
    fn cut_loop_matches_mtz_beyond_enumeration() {
        for seed in 0..3 {
            for inst in [
                random_instance(16, 12, 100 + seed),
                asymmetric(random_instance(14, 10, 200 + seed), seed),
            ] {
                let mtz = solve(&inst, Formulation::Mtz, None, &LIMITS).unwrap();
                let h = heuristic::solve(&inst).unwrap();
                let cut = solve(&inst, Formulation::CutLoop, Some(&h.route), &LIMITS).unwrap();
                assert!(mtz.proven_optimal && cut.proven_optimal);
                assert!(
                    (mtz.objective - cut.objective).abs() < 1e-6,
                    "seed {seed}: MTZ {} vs cut loop {}",
                    mtz.objective,
                    cut.objective
                );
            }
        }
    }

    #[test]
    fn with_a_gap_allowed_the_route_is_within_it_of_the_optimum_and_the_bound_below() {
        for seed in 0..8 {
            let inst = asymmetric(random_instance(9, 7, 300 + seed), seed);
            let exact = brute_force::solve(&inst).unwrap();
            let h = heuristic::solve(&inst).unwrap();
            for gap in [1e-3, 2e-2] {
                let limits = MipLimits {
                    time_limit_s: 30.0,
                    relative_gap: gap,
                };
                let s = solve(&inst, Formulation::CutLoop, Some(&h.route), &limits).unwrap();
                assert!(inst.covers_all(&s.route) && s.proven_optimal);
                assert!(
                    s.objective <= exact.objective * (1.0 + gap) + 1e-9,
                    "seed {seed}"
                );
                assert!(
                    s.bound <= exact.objective + 1e-6 && s.gap <= gap,
                    "seed {seed}"
                );
            }
        }
    }

    #[test]
    fn out_of_time_the_start_route_comes_back_unproven() {
        let inst = random_instance(30, 24, 5);
        let h = heuristic::solve(&inst).unwrap();
        let none = MipLimits {
            time_limit_s: 0.0,
            relative_gap: 1e-9,
        };
        let s = solve(&inst, Formulation::CutLoop, Some(&h.route), &none).unwrap();
        assert_eq!(s.route, h.route);
        assert!(!s.proven_optimal);
        assert!(solve(&inst, Formulation::CutLoop, None, &none).is_err());
    }
}
