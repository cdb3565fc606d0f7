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
//! - [`Formulation::CutLoop`], stronger: 2-cycle cuts `o_ij + o_ji <= z_i` up front, then solve,
//!   find the sub-tours of the solution, add generalized sub-tour elimination cuts
//!   `sum_{i,j in S} o_ij <= sum_{i in S} z_i - z_k` for each `k in S`, and re-solve until the
//!   solution is one path (each round's bound is valid for the full problem).
//!
//! Objective `alpha sum z + (1/v) sum o_ij d_ij - lambda sum_{i in O} z_i`. The paper's warm
//! start sets `z_i = 1` in `O`; here the start is a complete feasible route from
//! [`super::heuristic`]. Its objective is given to CBC as the cutoff (nodes that cannot beat it
//! are pruned) rather than as a MIP start: CBC 2.10's C-interface `Cbc_setInitialSolution` can
//! return wrong optima (coin-or/Cbc#203), which the brute-force tests reproduced.

use super::{Selection, SelectionInstance};
use crate::error::Error;
use good_lp::{
    Expression, ProblemVariables, Solution, SolverModel, Variable, coin_cbc, constraint, variable,
};
use std::collections::BTreeMap;
use std::time::Instant;

/// Which sub-tour elimination to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// The paper's MTZ order constraints.
    Mtz,
    /// 2-cycle cuts plus a solve / separate / re-solve loop of generalized sub-tour cuts.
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
    let m = inst.m();
    let end = m + 1;
    let t0 = Instant::now();
    // Sub-tours in the relaxation are mostly short loops of close stances: seed the cut pool
    // with the triangles of every candidate and its three nearest candidates.
    let mut cuts: Vec<Vec<usize>> = Vec::new();
    if formulation == Formulation::CutLoop && m >= 3 {
        let mut tri = std::collections::BTreeSet::new();
        for i in 1..=m {
            let mut near: Vec<usize> = (1..=m).filter(|&j| j != i).collect();
            near.sort_by(|&a, &b| inst.dist_m[i][a].total_cmp(&inst.dist_m[i][b]));
            near.truncate(3);
            for x in 0..near.len() {
                for y in x + 1..near.len() {
                    let mut t = [i, near[x], near[y]];
                    t.sort_unstable();
                    tri.insert(t);
                }
            }
        }
        cuts.extend(tri.into_iter().map(|t| t.to_vec()));
    }
    let mut rounds = 0;
    // The start route's objective, used as CBC's cutoff.
    let start = start.filter(|r| inst.covers_all(r) && r.iter().all(|&k| k < m));
    let start_obj = start.map(|r| inst.objective(r));
    loop {
        rounds += 1;
        let mut vars = ProblemVariables::new();
        let z: Vec<Variable> = (0..m)
            .map(|k| {
                let _ = k;
                vars.add(variable().binary())
            })
            .collect();
        let mut o = BTreeMap::new();
        for (i, j) in arcs(inst) {
            o.insert((i, j), vars.add(variable().binary()));
        }
        let gamma: Vec<Variable> = if formulation == Formulation::Mtz {
            (0..=end)
                .map(|_| vars.add(variable().min(0.0).max((m + 1) as f64)))
                .collect()
        } else {
            Vec::new()
        };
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
        let remaining = (limits.time_limit_s - t0.elapsed().as_secs_f64()).max(1.0);
        model.set_parameter("sec", &format!("{}", remaining.ceil()));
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
        match formulation {
            Formulation::Mtz => {
                let big = (m + 2) as f64;
                model.add_constraint(constraint!(gamma[0] == 0.0));
                model.add_constraint(constraint!(gamma[end] == (m + 1) as f64));
                for k in 0..m {
                    model.add_constraint(constraint!(gamma[k + 1] - b.z[k] >= 0.0));
                    model.add_constraint(constraint!(gamma[k + 1] - (m as f64) * b.z[k] <= 0.0));
                }
                for (&(i, j), &v) in &b.o {
                    model.add_constraint(constraint!(
                        gamma[i] - gamma[j] + big * v <= (m + 1) as f64
                    ));
                }
            }
            Formulation::CutLoop => {
                for i in 1..=m {
                    for j in i + 1..=m {
                        let (a, c) = (b.o[&(i, j)], b.o[&(j, i)]);
                        model.add_constraint(constraint!(a + c - b.z[i - 1] <= 0.0));
                        model.add_constraint(constraint!(a + c - b.z[j - 1] <= 0.0));
                    }
                }
                for s in &cuts {
                    let inside: Expression = s
                        .iter()
                        .flat_map(|&i| s.iter().map(move |&j| (i, j)))
                        .filter_map(|a| b.o.get(&a))
                        .copied()
                        .sum();
                    let zs: Expression = s.iter().map(|&n| b.z[n - 1]).sum();
                    for &k in s {
                        model.add_constraint(constraint!(
                            inside.clone() - zs.clone() + b.z[k - 1] <= 0.0
                        ));
                    }
                }
            }
        }
        let sol = match model.solve() {
            Ok(sol) => sol,
            // Nothing beats the cutoff: the start route is optimal.
            Err(good_lp::ResolutionError::Infeasible) if start_obj.is_some() => {
                let route = start.unwrap_or_default().to_vec();
                let obj = inst.objective(&route);
                let mut s = Selection::new(route, obj, obj, true, "mip_start");
                s.solves = rounds;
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
        let visited: Vec<usize> = (0..m)
            .filter(|&k| sol.value(b.z[k]) > 0.5)
            .map(|k| k + 1)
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
        let mut new_cuts = Vec::new();
        let mut seen = on_path.clone();
        for &n in &visited {
            if seen[n] {
                continue;
            }
            let mut cycle = Vec::new();
            let mut c = n;
            while !seen[c] {
                seen[c] = true;
                cycle.push(c);
                match succ.get(&c) {
                    Some(&x) => c = x,
                    None => break,
                }
            }
            cycle.retain(|&x| x >= 1 && x <= m);
            if !cycle.is_empty() {
                new_cuts.push(cycle);
            }
        }
        if new_cuts.is_empty() || formulation == Formulation::Mtz {
            if !inst.covers_all(&route) {
                return Err(Error::Solver(
                    "CBC returned a route that misses targets".into(),
                ));
            }
            let objective = inst.objective(&route);
            let method = match formulation {
                Formulation::Mtz => "mip_mtz",
                Formulation::CutLoop => "mip",
            };
            let mut s = Selection::new(route, objective, bound, proven, method);
            s.solves = rounds;
            return Ok(s);
        }
        if t0.elapsed().as_secs_f64() > limits.time_limit_s {
            return Err(Error::Solver(
                "time limit reached inside the sub-tour cut loop".into(),
            ));
        }
        cuts.extend(new_cuts);
    }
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
}
