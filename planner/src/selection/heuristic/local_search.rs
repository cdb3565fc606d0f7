//! The local search of [`super::improve`] with each move's change of the objective evaluated
//! from the links it replaces (the route's objective is not recomputed per move): the same
//! moves in the same order as a full evaluation of every neighbour, at `O(1)` per 2-opt, drop
//! or swap candidate and `O(n)` per reinsertion instead of `O(n)` more each.

use crate::selection::SelectionInstance;

/// A move must improve the objective by more than this, s.
const IMPROVEMENT_S: f64 = 1e-9;

/// The route with its node sequence (start, stops, end) and the coverage counts.
struct Tour<'a> {
    inst: &'a SelectionInstance,
    /// Travel times, `(m + 2)^2`, row-major.
    travel: Vec<f64>,
    nodes: usize,
    route: Vec<usize>,
    /// `[0, route[0] + 1, ..., m + 1]`.
    ext: Vec<usize>,
    /// How many stops of the route serve each target.
    count: Vec<u32>,
    in_route: Vec<bool>,
}

impl<'a> Tour<'a> {
    fn new(inst: &'a SelectionInstance, route: Vec<usize>) -> Self {
        let nodes = inst.m() + 2;
        let mut travel = vec![0.0; nodes * nodes];
        for a in 0..nodes {
            for b in 0..nodes {
                if a != b {
                    travel[a * nodes + b] = inst.travel_s(a, b);
                }
            }
        }
        let mut t = Self {
            inst,
            travel,
            nodes,
            route,
            ext: Vec::new(),
            count: vec![0; inst.n_targets],
            in_route: vec![false; inst.m()],
        };
        t.refresh();
        t
    }

    /// Rebuilds the node sequence and the counts after a move.
    fn refresh(&mut self) {
        self.ext.clear();
        self.ext.push(0);
        self.ext.extend(self.route.iter().map(|&k| k + 1));
        self.ext.push(self.nodes - 1);
        self.count.iter_mut().for_each(|c| *c = 0);
        self.in_route.iter_mut().for_each(|b| *b = false);
        for &k in &self.route {
            self.in_route[k] = true;
            for &t in &self.inst.cover[k] {
                self.count[t] += 1;
            }
        }
    }

    fn t(&self, a: usize, b: usize) -> f64 {
        self.travel[a * self.nodes + b]
    }

    /// Cheapest insertion of candidate `k` into the route with positions `skip` left out
    /// (`skip` a range of route indices): `(travel change, position in the shortened route)`.
    fn insertion(&self, k: usize, skip: std::ops::Range<usize>) -> (f64, usize) {
        let v = k + 1;
        // The shortened route's node sequence, walked without building it.
        let seq = |i: usize| -> usize {
            // i indexes [start, shortened route..., end].
            if i == 0 {
                return 0;
            }
            let p = i - 1;
            let q = if p < skip.start { p } else { p + skip.len() };
            if q < self.route.len() {
                self.route[q] + 1
            } else {
                self.nodes - 1
            }
        };
        let len = self.route.len() - skip.len();
        let mut best = (f64::INFINITY, 0);
        for pos in 0..=len {
            let (a, b) = (seq(pos), seq(pos + 1));
            let c = self.t(a, v) + self.t(v, b) - self.t(a, b);
            if c < best.0 {
                best = (c, pos);
            }
        }
        best
    }

    /// Travel change of removing route positions `p..p + len`.
    fn removal(&self, p: usize, len: usize) -> f64 {
        let (a, b) = (self.ext[p], self.ext[p + len + 1]);
        let mut d = self.t(a, b) - self.t(a, self.ext[p + 1]) - self.t(self.ext[p + len], b);
        for i in p + 1..p + len {
            d -= self.t(self.ext[i], self.ext[i + 1]);
        }
        d
    }

    fn drop_stop(&mut self) -> bool {
        for p in 0..self.route.len() {
            let k = self.route[p];
            if self.inst.cover[k].iter().any(|&t| self.count[t] < 2) {
                continue;
            }
            let d = self.removal(p, 1) - self.inst.stop_cost(k);
            if d < -IMPROVEMENT_S {
                self.route.remove(p);
                self.refresh();
                return true;
            }
        }
        false
    }

    fn two_opt(&mut self) -> bool {
        let mut improved = false;
        let n = self.route.len();
        for a in 0..n {
            // Travel along route[a..=b] forwards and backwards, grown with b.
            let (mut fwd, mut bwd) = (0.0, 0.0);
            for b in a + 1..n {
                let (i, j) = (a + 1, b + 1);
                fwd += self.t(self.ext[j - 1], self.ext[j]);
                bwd += self.t(self.ext[j], self.ext[j - 1]);
                let (before, after) = (self.ext[i - 1], self.ext[j + 1]);
                let d = self.t(before, self.ext[j]) + self.t(self.ext[i], after)
                    - self.t(before, self.ext[i])
                    - self.t(self.ext[j], after)
                    + bwd
                    - fwd;
                if d < -IMPROVEMENT_S {
                    self.route[a..=b].reverse();
                    self.refresh();
                    improved = true;
                    // The segment is reversed now: its sums swap.
                    std::mem::swap(&mut fwd, &mut bwd);
                }
            }
        }
        improved
    }

    fn move_one(&mut self) -> bool {
        let mut improved = false;
        for p in 0..self.route.len() {
            let k = self.route[p];
            let (ins, pos) = self.insertion(k, p..p + 1);
            let d = self.removal(p, 1) + ins;
            if d < -IMPROVEMENT_S {
                self.route.remove(p);
                self.route.insert(pos, k);
                self.refresh();
                improved = true;
            }
        }
        improved
    }

    /// Travel inside `seg` walked in order.
    fn internal(&self, seg: &[usize]) -> f64 {
        seg.windows(2).map(|w| self.t(w[0] + 1, w[1] + 1)).sum()
    }

    fn move_run(&mut self, len: usize) -> bool {
        let mut improved = false;
        let mut p = 0;
        while p + len <= self.route.len() {
            let seg: Vec<usize> = self.route[p..p + len].to_vec();
            let removal = self.removal(p, len);
            let rest: Vec<usize> = self.route[..p]
                .iter()
                .chain(&self.route[p + len..])
                .copied()
                .collect();
            let mut best: Option<(f64, usize, bool)> = None;
            for pos in 0..=rest.len() {
                let u = if pos == 0 { 0 } else { rest[pos - 1] + 1 };
                let v = if pos == rest.len() {
                    self.nodes - 1
                } else {
                    rest[pos] + 1
                };
                for rev in [false, true] {
                    let (first, last, inner) = if rev {
                        let r: Vec<usize> = seg.iter().rev().copied().collect();
                        (r[0], r[len - 1], self.internal(&r))
                    } else {
                        (seg[0], seg[len - 1], self.internal(&seg))
                    };
                    let d =
                        removal + self.t(u, first + 1) + inner + self.t(last + 1, v) - self.t(u, v);
                    if d < best.map_or(0.0, |b| b.0) - IMPROVEMENT_S {
                        best = Some((d, pos, rev));
                    }
                }
            }
            if let Some((_, pos, rev)) = best {
                let mut s = seg.clone();
                if rev {
                    s.reverse();
                }
                let mut r = rest;
                r.splice(pos..pos, s);
                self.route = r;
                self.refresh();
                improved = true;
            }
            p += 1;
        }
        improved
    }

    fn swap_stop(&mut self) -> bool {
        for p in 0..self.route.len() {
            let out = self.route[p];
            let removal = self.removal(p, 1) - self.inst.stop_cost(out);
            for k in 0..self.inst.m() {
                if self.in_route[k] {
                    continue;
                }
                let keeps = self.inst.cover[out]
                    .iter()
                    .all(|&t| self.count[t] >= 2 || self.inst.cover[k].contains(&t));
                if !keeps {
                    continue;
                }
                let (ins, pos) = self.insertion(k, p..p + 1);
                let d = removal + ins + self.inst.stop_cost(k);
                if d < -IMPROVEMENT_S {
                    self.route.remove(p);
                    self.route.insert(pos, k);
                    self.refresh();
                    return true;
                }
            }
        }
        false
    }
}

/// Local search from `route` until no move improves it: drop a stop, 2-opt, move one stop, move
/// a run of two or three (either way round), swap a stop for an unused candidate.
pub(super) fn improve(inst: &SelectionInstance, route: Vec<usize>) -> Vec<usize> {
    let mut tour = Tour::new(inst, route);
    loop {
        let mut improved = tour.drop_stop();
        improved |= tour.two_opt();
        improved |= tour.move_one();
        for len in 2..=3 {
            improved |= tour.move_run(len);
        }
        improved |= tour.swap_stop();
        if !improved {
            return tour.route;
        }
    }
}
