//! The cut-loop MIP's model on CBC ([`super::cut_loop`]): the route's links (edges or arcs),
//! the rows, one solve, and fixing by reduced cost.

use super::cuts::{Cut, add_blossom, add_cover, add_cut};
use super::subtour::LinkValue;
use crate::selection::SelectionInstance;
use coin_cbc::{Col, Model, Sense};
use std::collections::BTreeSet;

/// A link or stop is fixed out when its reduced cost lifts the bound this far above the start
/// route's objective, s (rounding in the LP solution).
const FIXING_SLACK_S: f64 = 1e-6;

/// The route's links: edges `(i, j)` with `i < j` when undirected, arcs otherwise.
pub(super) struct Links {
    pub(super) directed: bool,
    pub(super) nodes: usize,
    pub(super) pairs: Vec<(usize, usize)>,
    /// Link index of node pair `(a, b)` at `a * nodes + b` (both orders for an edge).
    pub(super) at: Vec<Option<usize>>,
}

impl Links {
    pub(super) fn of(inst: &SelectionInstance) -> Self {
        let m = inst.m();
        let (nodes, end) = (m + 2, m + 1);
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
        let directed =
            (1..=m).any(|i| (i + 1..=m).any(|j| !same(inst.travel_s(i, j), inst.travel_s(j, i))));
        let mut pairs = Vec::new();
        let mut at = vec![None; nodes * nodes];
        for i in 0..=m {
            for j in 1..=end {
                let keep = if directed { i != j } else { i < j };
                if keep && (inst.n_targets == 0 || !(i == 0 && j == end)) {
                    at[i * nodes + j] = Some(pairs.len());
                    if !directed {
                        at[j * nodes + i] = Some(pairs.len());
                    }
                    pairs.push((i, j));
                }
            }
        }
        Self {
            directed,
            nodes,
            pairs,
            at,
        }
    }

    pub(super) fn link(&self, a: usize, b: usize) -> Option<usize> {
        self.at[a * self.nodes + b]
    }
}

/// What is left of the model after fixing: live links and stops, and stops fixed on.
pub(super) struct Live {
    pub(super) link: Vec<bool>,
    pub(super) stop: Vec<bool>,
    pub(super) stop_on: Vec<bool>,
}

/// A built model with its columns.
pub(super) struct Built {
    pub(super) model: Model,
    pub(super) z: Vec<Option<Col>>,
    pub(super) x: Vec<Option<Col>>,
    /// Column positions (creation order) of `z` and `x`, for the solution's arrays.
    pub(super) z_at: Vec<Option<usize>>,
    pub(super) x_at: Vec<Option<usize>>,
}

pub(super) fn build(
    inst: &SelectionInstance,
    links: &Links,
    live: &Live,
    cuts: &BTreeSet<Cut>,
    integer: bool,
) -> Built {
    let m = inst.m();
    let end = m + 1;
    let mut model = Model::default();
    model.set_log_level(0);
    model.set_obj_sense(Sense::Minimize);
    let new_col = |model: &mut Model, cost: f64, lower: f64| {
        let c = if integer {
            model.add_binary()
        } else {
            let c = model.add_col();
            model.set_col_upper(c, 1.0);
            c
        };
        model.set_col_lower(c, lower);
        model.set_obj_coeff(c, cost);
        c
    };
    let mut next_col = 0usize;
    let mut z_at = vec![None; m];
    let mut x_at = vec![None; links.pairs.len()];
    let z: Vec<Option<Col>> = (0..m)
        .map(|k| {
            live.stop[k].then(|| {
                z_at[k] = Some(next_col);
                next_col += 1;
                new_col(
                    &mut model,
                    inst.stop_cost(k),
                    if live.stop_on[k] { 1.0 } else { 0.0 },
                )
            })
        })
        .collect();
    let x: Vec<Option<Col>> = (0..links.pairs.len())
        .map(|l| {
            let (i, j) = links.pairs[l];
            live.link[l].then(|| {
                x_at[l] = Some(next_col);
                next_col += 1;
                new_col(&mut model, inst.travel_s(i, j), 0.0)
            })
        })
        .collect();
    // Degrees: 1 at the start and the end; a stop has one link in and one out.
    let start_row = model.add_row();
    model.set_row_equal(start_row, 1.0);
    let end_row = model.add_row();
    model.set_row_equal(end_row, 1.0);
    let in_rows: Vec<_> = (0..m)
        .map(|_| {
            let r = model.add_row();
            model.set_row_equal(r, 0.0);
            r
        })
        .collect();
    let out_rows: Vec<_> = if links.directed {
        (0..m)
            .map(|_| {
                let r = model.add_row();
                model.set_row_equal(r, 0.0);
                r
            })
            .collect()
    } else {
        in_rows.clone()
    };
    for (l, &(i, j)) in links.pairs.iter().enumerate() {
        let Some(c) = x[l] else { continue };
        if i == 0 {
            model.set_weight(start_row, c, 1.0);
        } else {
            model.set_weight(out_rows[i - 1], c, 1.0);
        }
        if j == end {
            model.set_weight(end_row, c, 1.0);
        } else {
            model.set_weight(in_rows[j - 1], c, 1.0);
        }
    }
    let per_stop = if links.directed { -1.0 } else { -2.0 };
    for k in 0..m {
        if let Some(c) = z[k] {
            model.set_weight(in_rows[k], c, per_stop);
            if links.directed {
                model.set_weight(out_rows[k], c, -1.0);
            }
        }
    }
    // Coverage W z >= 1.
    for t in 0..inst.n_targets {
        let r = model.add_row();
        model.set_row_lower(r, 1.0);
        for k in (0..m).filter(|&k| inst.cover[k].contains(&t)) {
            if let Some(c) = z[k] {
                model.set_weight(r, c, 1.0);
            }
        }
    }
    for cut in cuts {
        match cut {
            Cut::Gsec(c) => add_cut(&mut model, links, &z, &x, c),
            Cut::Blossom { handle, teeth } => add_blossom(&mut model, links, &z, &x, handle, teeth),
            Cut::Cover(set) => add_cover(&mut model, links, &z, &x, set),
        }
    }
    Built {
        model,
        z,
        x,
        z_at,
        x_at,
    }
}

/// The outcome of one CBC solve.
pub(super) struct Solved {
    pub(super) sol: coin_cbc::Solution,
    pub(super) z: Vec<f64>,
    pub(super) vals: Vec<LinkValue>,
}

pub(super) fn run(links: &Links, built: &Built, params: &[(&str, String)]) -> Solved {
    let mut model = built.model.clone();
    for (k, v) in params {
        model.set_parameter(k, v);
    }
    let sol = model.solve();
    let z = built
        .z
        .iter()
        .map(|c| c.map_or(0.0, |c| sol.col(c)))
        .collect();
    let vals = values_of(links, built, &sol);
    Solved { sol, z, vals }
}

/// The positive link values of a solution, with the links' pairs.
pub(super) fn values_of(links: &Links, built: &Built, sol: &coin_cbc::Solution) -> Vec<LinkValue> {
    links
        .pairs
        .iter()
        .zip(&built.x)
        .filter_map(|(&(from, to), c)| {
            let value = sol.col((*c)?);
            (value > 1e-9).then_some(LinkValue { from, to, value })
        })
        .collect()
}

/// Stage 2: fixes out every live link and stop whose reduced cost at the relaxation's optimum
/// `bound` lifts it above `upper`, and fixes on the stops whose removal would. Returns how many
/// were fixed.
pub(super) fn fix_by_reduced_cost(
    links: &Links,
    built: &Built,
    solved: &Solved,
    bound: f64,
    upper: f64,
    live: &mut Live,
) -> usize {
    // One call for the whole array (the C interface counts the integer columns on each).
    let rc = solved.sol.raw().reduced_cost();
    let col = solved.sol.raw().col_solution();
    let gap = upper - bound + FIXING_SLACK_S;
    let mut fixed = 0;
    for (l, c) in built.x_at.iter().enumerate() {
        if let Some(c) = *c
            && col[c] < 1e-9
            && rc[c] > gap
        {
            live.link[l] = false;
            fixed += 1;
        }
    }
    for (k, c) in built.z_at.iter().enumerate() {
        let Some(c) = *c else { continue };
        let v = col[c];
        if v < 1e-9 && rc[c] > gap {
            live.stop[k] = false;
            fixed += 1;
        } else if v > 1.0 - 1e-9 && -rc[c] > gap && !live.stop_on[k] {
            live.stop_on[k] = true;
            fixed += 1;
        }
    }
    // A link to a stop fixed out goes with it.
    for (l, &(i, j)) in links.pairs.iter().enumerate() {
        let gone = |v: usize| v >= 1 && v < built.z.len() + 1 && !live.stop[v - 1];
        if live.link[l] && (gone(i) || gone(j)) {
            live.link[l] = false;
        }
    }
    fixed
}
