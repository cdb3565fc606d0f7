//! Exact selection by enumeration for small instances (at most [`MAX_CANDIDATES`]): a
//! Held-Karp dynamic program over every subset of candidates gives the cheapest ordering of each
//! subset from the start to the end; the best covering subset is the optimum.

use super::{Selection, SelectionInstance};
use crate::error::Error;

/// Largest instance the enumeration accepts.
pub const MAX_CANDIDATES: usize = 16;

/// The optimum of `inst` by enumeration.
pub fn solve(inst: &SelectionInstance) -> Result<Selection, Error> {
    inst.validate()?;
    let m = inst.m();
    if m > MAX_CANDIDATES {
        return Err(Error::Instance(format!(
            "brute force takes at most {MAX_CANDIDATES} candidates, got {m}"
        )));
    }
    let full = 1usize << m;
    // dp[s * m + j]: cheapest path from the start through exactly set s, ending at candidate j.
    let mut dp = vec![f64::INFINITY; full * m];
    let mut parent = vec![usize::MAX; full * m];
    for j in 0..m {
        dp[(1 << j) * m + j] = inst.travel_s(0, j + 1) + inst.stop_cost(j);
    }
    for s in 1..full {
        for j in 0..m {
            let cur = dp[s * m + j];
            if s & (1 << j) == 0 || !cur.is_finite() {
                continue;
            }
            for k in 0..m {
                if s & (1 << k) != 0 {
                    continue;
                }
                let t = s | (1 << k);
                let c = cur + inst.travel_s(j + 1, k + 1) + inst.stop_cost(k);
                if c < dp[t * m + k] {
                    dp[t * m + k] = c;
                    parent[t * m + k] = j;
                }
            }
        }
    }
    let masks: Vec<u64> = inst
        .cover
        .iter()
        .map(|c| c.iter().fold(0u64, |a, &t| a | (1u64 << (t % 64))))
        .collect();
    let mut best = (f64::INFINITY, 0usize, 0usize);
    for s in 1..full {
        let route_candidates: Vec<usize> = (0..m).filter(|&j| s & (1 << j) != 0).collect();
        let covers = if inst.n_targets <= 64 {
            let got = route_candidates.iter().fold(0u64, |a, &j| a | masks[j]);
            got.count_ones() as usize == inst.n_targets
        } else {
            inst.covers_all(&route_candidates)
        };
        if !covers {
            continue;
        }
        for j in route_candidates {
            let c = dp[s * m + j] + inst.travel_s(j + 1, m + 1);
            if c < best.0 {
                best = (c, s, j);
            }
        }
    }
    if !best.0.is_finite() {
        return Err(Error::Instance("no covering route".into()));
    }
    let (_, mut s, mut j) = best;
    let mut route = Vec::new();
    loop {
        route.push(j);
        let p = parent[s * m + j];
        s &= !(1 << j);
        if p == usize::MAX {
            break;
        }
        j = p;
    }
    route.reverse();
    let obj = inst.objective(&route);
    Ok(Selection::new(route, obj, obj, true, "brute_force"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::selection::testing::random_instance;

    /// Enumerates every ordered covering route (permutations of subsets) for tiny instances.
    fn permutations_optimum(inst: &SelectionInstance) -> f64 {
        fn rec(
            inst: &SelectionInstance,
            route: &mut Vec<usize>,
            used: &mut Vec<bool>,
            best: &mut f64,
        ) {
            if inst.covers_all(route) {
                *best = best.min(inst.objective(route));
            }
            for k in 0..inst.m() {
                if !used[k] {
                    used[k] = true;
                    route.push(k);
                    rec(inst, route, used, best);
                    route.pop();
                    used[k] = false;
                }
            }
        }
        let mut best = f64::INFINITY;
        rec(inst, &mut Vec::new(), &mut vec![false; inst.m()], &mut best);
        best
    }

    #[test]
    fn held_karp_matches_plain_enumeration() {
        for seed in 0..6 {
            let inst = random_instance(6, 5, seed);
            let s = solve(&inst).unwrap();
            assert!(inst.covers_all(&s.route));
            let p = permutations_optimum(&inst);
            assert!(
                (s.objective - p).abs() < 1e-9,
                "seed {seed}: {} vs {p}",
                s.objective
            );
        }
    }
}
