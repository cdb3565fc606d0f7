//! A fast feasible start: greedy cover with cheapest insertion, then local search (2-opt,
//! or-opt moves, dropping and swapping stops) until no move improves the objective.

use super::{Selection, SelectionInstance};
use crate::error::Error;

mod local_search;

fn insertion(inst: &SelectionInstance, route: &[usize], k: usize) -> (f64, usize) {
    let end = inst.m() + 1;
    let node = |p: usize| if p == 0 { 0 } else { route[p - 1] + 1 };
    let mut best = (f64::INFINITY, 0);
    for pos in 0..=route.len() {
        let a = node(pos);
        let b = if pos == route.len() {
            end
        } else {
            route[pos] + 1
        };
        let c = inst.travel_s(a, k + 1) + inst.travel_s(k + 1, b) - inst.travel_s(a, b);
        if c < best.0 {
            best = (c, pos);
        }
    }
    best
}

/// Greedy cover: repeatedly insert the candidate with the lowest cost per newly served target.
pub fn greedy(inst: &SelectionInstance) -> Vec<usize> {
    let mut covered = vec![false; inst.n_targets];
    let mut route: Vec<usize> = Vec::new();
    while covered.iter().any(|c| !c) {
        let mut best: Option<(f64, usize, usize)> = None;
        for k in 0..inst.m() {
            if route.contains(&k) {
                continue;
            }
            let new = inst.cover[k].iter().filter(|&&t| !covered[t]).count();
            if new == 0 {
                continue;
            }
            let (ins, pos) = insertion(inst, &route, k);
            let ratio = (inst.stop_cost(k) + ins) / new as f64;
            if best.is_none_or(|b| ratio < b.0) {
                best = Some((ratio, k, pos));
            }
        }
        let Some((_, k, pos)) = best else { break };
        route.insert(pos, k);
        for &t in &inst.cover[k] {
            covered[t] = true;
        }
    }
    route
}

/// Local search from `route` until no move improves it: drop a stop, 2-opt, move one stop, move
/// a run of two or three stops (either way round), swap a stop for an unused candidate; each
/// move's change of the objective is evaluated from the links it replaces.
pub fn improve(inst: &SelectionInstance, route: Vec<usize>) -> Vec<usize> {
    local_search::improve(inst, route)
}

/// A local search's current route and its objective.
#[cfg(test)]
struct Current<'a> {
    inst: &'a SelectionInstance,
    route: Vec<usize>,
    cost: f64,
    improved: bool,
}

#[cfg(test)]
impl Current<'_> {
    /// Takes `r` when it covers every target and lowers the objective; returns whether it did.
    fn offer(&mut self, r: Vec<usize>) -> bool {
        if !self.inst.covers_all(&r) {
            return false;
        }
        let c = self.inst.objective(&r);
        if c >= self.cost - 1e-9 {
            return false;
        }
        self.route = r;
        self.cost = c;
        self.improved = true;
        true
    }
}

/// [`improve`] evaluating the whole objective of every neighbour (the reference it is tested
/// against).
#[cfg(test)]
fn improve_by_full_evaluation(inst: &SelectionInstance, route: Vec<usize>) -> Vec<usize> {
    let mut cur = Current {
        inst,
        cost: inst.objective(&route),
        route,
        improved: false,
    };
    loop {
        cur.improved = false;
        // Drop a stop.
        for p in 0..cur.route.len() {
            let mut r = cur.route.clone();
            r.remove(p);
            if cur.offer(r) {
                break;
            }
        }
        // 2-opt: reverse a segment.
        for a in 0..cur.route.len() {
            for b in a + 1..cur.route.len() {
                let mut r = cur.route.clone();
                r[a..=b].reverse();
                cur.offer(r);
            }
        }
        // Or-opt: move one stop elsewhere.
        for p in 0..cur.route.len() {
            let k = cur.route[p];
            let mut r = cur.route.clone();
            r.remove(p);
            let (_, pos) = insertion(inst, &r, k);
            r.insert(pos, k);
            cur.offer(r);
        }
        // Or-opt: move a run of two or three stops elsewhere, either way round: the best of its
        // places.
        for len in 2..=3usize {
            let mut p = 0;
            while p + len <= cur.route.len() {
                let seg: Vec<usize> = cur.route[p..p + len].to_vec();
                let mut rest = cur.route.clone();
                rest.drain(p..p + len);
                let mut best: Option<(f64, Vec<usize>)> = None;
                for pos in 0..=rest.len() {
                    for rev in [false, true] {
                        let mut r = rest.clone();
                        let mut s = seg.clone();
                        if rev {
                            s.reverse();
                        }
                        r.splice(pos..pos, s);
                        let c = inst.objective(&r);
                        if c < best.as_ref().map_or(cur.cost, |b| b.0) - 1e-9 {
                            best = Some((c, r));
                        }
                    }
                }
                if let Some((_, r)) = best {
                    cur.offer(r);
                }
                p += 1;
            }
        }
        // Swap a stop for an unused candidate at its cheapest position.
        'swap: for p in 0..cur.route.len() {
            for k in 0..inst.m() {
                if cur.route.contains(&k) {
                    continue;
                }
                let mut r = cur.route.clone();
                r.remove(p);
                let (_, pos) = insertion(inst, &r, k);
                r.insert(pos, k);
                if cur.offer(r) {
                    break 'swap;
                }
            }
        }
        if !cur.improved {
            return cur.route;
        }
    }
}

/// The same stops reordered by nearest neighbour from the start.
fn nearest_neighbour_order(inst: &SelectionInstance, stops: &[usize]) -> Vec<usize> {
    let mut left: Vec<usize> = stops.to_vec();
    let mut out = Vec::with_capacity(left.len());
    let mut at = 0;
    while !left.is_empty() {
        let (p, _) = left
            .iter()
            .enumerate()
            .map(|(p, &k)| (p, inst.travel_s(at, k + 1)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("non-empty");
        let k = left.remove(p);
        out.push(k);
        at = k + 1;
    }
    out
}

/// A route through `stops` (each inserted where it costs least, in the given order), then
/// improved by local search ([`improve`]), which may drop, add or swap stops.
pub fn route_through(inst: &SelectionInstance, stops: &[usize]) -> Vec<usize> {
    let mut route: Vec<usize> = Vec::with_capacity(stops.len());
    for &k in stops {
        if !route.contains(&k) {
            let (_, pos) = insertion(inst, &route, k);
            route.insert(pos, k);
        }
    }
    improve(inst, route)
}

/// Greedy cover + local search, from the greedy insertion order and from the nearest-neighbour
/// order of the same stops; the better one. The bound is the trivial one (no proof).
pub fn solve(inst: &SelectionInstance) -> Result<Selection, Error> {
    inst.validate()?;
    let g = greedy(inst);
    let a = improve(inst, g.clone());
    let b = improve(inst, nearest_neighbour_order(inst, &g));
    let route = if inst.objective(&b) < inst.objective(&a) {
        b
    } else {
        a
    };
    if !inst.covers_all(&route) {
        return Err(Error::Instance("greedy cover failed".into()));
    }
    let obj = inst.objective(&route);
    Ok(Selection::new(
        route,
        obj,
        f64::NEG_INFINITY,
        false,
        "heuristic",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::selection::{brute_force, testing::random_instance};

    #[test]
    fn delta_evaluation_makes_the_moves_of_full_evaluation() {
        let mut differ = 0;
        for seed in 0..200 {
            let mut inst = random_instance(14, 10, seed);
            if seed % 2 == 1 {
                // Direction-dependent travel: the 2-opt delta sums the reversed run both ways.
                use rand::{Rng, SeedableRng};
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                for t in inst.travel_time_s.iter_mut().flatten() {
                    *t *= rng.gen_range(1.0..1.8);
                }
                for t in inst.stop_time_s.iter_mut() {
                    *t = rng.gen_range(4.0..16.0);
                }
            }
            let start = greedy(&inst);
            let fast = improve(&inst, start.clone());
            let full = improve_by_full_evaluation(&inst, start);
            assert!(inst.covers_all(&fast));
            if fast != full {
                differ += 1;
                // Only a tie broken the other way by rounding may part them.
                let (a, b) = (inst.objective(&fast), inst.objective(&full));
                assert!((a - b).abs() < 1e-6, "seed {seed}: {a} vs {b}");
            }
        }
        assert!(differ <= 2, "{differ} of 200 routes differ");
    }

    #[test]
    fn heuristic_is_feasible_and_never_below_the_optimum() {
        for seed in 0..10 {
            let inst = random_instance(8, 6, seed);
            let h = solve(&inst).unwrap();
            let b = brute_force::solve(&inst).unwrap();
            assert!(inst.covers_all(&h.route));
            assert!(h.objective >= b.objective - 1e-9);
        }
    }
}
