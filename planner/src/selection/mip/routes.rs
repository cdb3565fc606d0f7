//! Routes from the cut-loop MIP's points ([`super::cut_loop`]): an integer point's path, the
//! same with its sub-tours spliced in, and a route rounded from a relaxation.

use super::subtour::LinkValue;
use crate::selection::{SelectionInstance, heuristic};

/// The route (candidates in order) of an integer solution without sub-tours.
pub(super) fn route_of(vals: &[LinkValue], m: usize, directed: bool) -> Vec<usize> {
    let end = m + 1;
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); end + 1];
    for l in vals.iter().filter(|l| l.value > 0.5) {
        adj[l.from].push(l.to);
        if !directed {
            adj[l.to].push(l.from);
        }
    }
    let mut route = Vec::new();
    let mut at = 0;
    let mut seen = vec![false; end + 1];
    seen[0] = true;
    while let Some(&nx) = adj[at].iter().find(|&&v| !seen[v]) {
        if nx == end {
            break;
        }
        seen[nx] = true;
        route.push(nx - 1);
        at = nx;
    }
    route
}

/// The route of an integer point with sub-tours: its path from the start, each sub-tour spliced
/// in where that costs least (broken at any of its links, walked either way), then improved by
/// local search ([`heuristic::improve`]).
pub(super) fn patched_route(
    inst: &SelectionInstance,
    vals: &[LinkValue],
    directed: bool,
) -> Vec<usize> {
    let m = inst.m();
    let end = m + 1;
    let mut route = route_of(vals, m, directed);
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); end + 1];
    for l in vals.iter().filter(|l| l.value > 0.5) {
        adj[l.from].push(l.to);
        if !directed {
            adj[l.to].push(l.from);
        }
    }
    let mut seen = vec![false; end + 1];
    route.iter().for_each(|&k| seen[k + 1] = true);
    for start in 1..end {
        if seen[start] || adj[start].is_empty() {
            continue;
        }
        // Walk the sub-tour through `start`.
        let mut cycle = vec![start];
        seen[start] = true;
        let mut at = start;
        while let Some(&nx) = adj[at].iter().find(|&&v| !seen[v] && v != 0 && v != end) {
            seen[nx] = true;
            cycle.push(nx);
            at = nx;
        }
        let len = cycle.len();
        let orders: Vec<Vec<usize>> = (0..len)
            .flat_map(|s| {
                let fwd: Vec<usize> = (0..len).map(|i| cycle[(s + i) % len]).collect();
                let bwd: Vec<usize> = fwd.iter().rev().copied().collect();
                [fwd, bwd]
            })
            .collect();
        let mut ext = vec![0];
        ext.extend(route.iter().map(|&k| k + 1));
        ext.push(end);
        let mut best: Option<(f64, usize, usize)> = None;
        for (o, seq) in orders.iter().enumerate() {
            let inner: f64 = seq.windows(2).map(|w| inst.travel_s(w[0], w[1])).sum();
            for p in 0..ext.len() - 1 {
                let (a, b) = (ext[p], ext[p + 1]);
                let d = inst.travel_s(a, seq[0]) + inner + inst.travel_s(seq[len - 1], b)
                    - inst.travel_s(a, b);
                if best.is_none_or(|x| d < x.0) {
                    best = Some((d, o, p));
                }
            }
        }
        if let Some((_, o, p)) = best {
            let ins: Vec<usize> = orders[o].iter().map(|&v| v - 1).collect();
            route.splice(p..p, ins);
        }
    }
    heuristic::improve(inst, route)
}

/// A route from a relaxation: its stops with `z >= 1/2`, then for each target left uncovered its
/// candidate of largest `z`, ordered by walking the relaxation's links from the start (to the
/// unvisited stop of largest link value, else the nearest), then improved by local search
/// ([`heuristic::improve`]).
pub(super) fn rounded_route(inst: &SelectionInstance, z: &[f64], vals: &[LinkValue]) -> Vec<usize> {
    let m = inst.m();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| z[b].total_cmp(&z[a]).then(a.cmp(&b)));
    let mut stop: Vec<bool> = (0..m).map(|k| z[k] >= 0.5).collect();
    let mut covered = vec![false; inst.n_targets];
    for k in (0..m).filter(|&k| stop[k]) {
        inst.cover[k].iter().for_each(|&t| covered[t] = true);
    }
    for t in 0..inst.n_targets {
        if !covered[t]
            && let Some(&k) = order.iter().find(|&&k| inst.cover[k].contains(&t))
        {
            stop[k] = true;
            inst.cover[k].iter().for_each(|&u| covered[u] = true);
        }
    }
    let mut weight = vec![vec![0.0; m + 2]; m + 2];
    for l in vals {
        weight[l.from][l.to] += l.value;
        weight[l.to][l.from] += l.value;
    }
    let mut route = Vec::new();
    let mut at = 0;
    while let Some(k) = (0..m).filter(|&k| stop[k]).min_by(|&a, &b| {
        weight[at][b + 1].total_cmp(&weight[at][a + 1]).then(
            inst.travel_s(at, a + 1)
                .total_cmp(&inst.travel_s(at, b + 1)),
        )
    }) {
        stop[k] = false;
        route.push(k);
        at = k + 1;
    }
    heuristic::improve(inst, route)
}
