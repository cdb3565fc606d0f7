//! [`super::Formulation::CutLoop`]: the MIP of paper section III.C with its sub-tours
//! eliminated by generalized sub-tour elimination constraints (GSEC) added as they are needed,
//! built directly on CBC's model (`coin_cbc`).
//!
//! When the travel times between candidates are symmetric the route is modelled by undirected
//! edges `x_e` with degree `2 z_k` at each candidate and 1 at the start and the end (half the
//! variables of the arc model, and a tighter relaxation); otherwise by arcs `o_ij` with one arc
//! in and one out of each stop. The solve has three stages:
//! 1. the linear relaxation, cut until it violates no GSEC and no cover cut
//!    ([`super::subtour::separate`], [`super::subtour::separate_covers`]): a lower bound and the
//!    reduced costs of every link and stop;
//! 2. reduced-cost fixing against the target `T`, the incumbent's objective `U` less
//!    [`TARGET_SHARE`] of the relative gap the solve may leave: a link or stop whose reduced
//!    cost lifts the bound above `T` is in no route that beats `T`, and leaves the model
//!    (Nemhauser and Wolsey, "Integer and Combinatorial Optimization", 1988, II.2.3);
//! 3. the MIP over what is left, with the cuts and `T` as CBC's cutoff. While its integer
//!    solution holds a sub-tour, that sub-tour is cut, the solution patched into a route (often a
//!    better incumbent, so a lower target), and stages 1 to 3 run again: the relaxation with the
//!    new cuts fixes more links against the lower target before the next MIP.
//!
//! A route below `T` uses no fixed-out link, so the least of a solve's bound over the live
//! links and `T` bounds the full problem; when nothing beats the cutoff, `T` is the bound, and
//! the incumbent is within the gap. At the time limit the best route found so far is returned
//! with its bound.

use super::MipLimits;
use super::cuts::{Cut, cut_slack, link_values, separate_blossoms, separate_pairs};
use super::model::{Links, Live, Solved, build, fix_by_reduced_cost, run};
use super::routes::{patched_route, rounded_route, route_of};
use super::subtour::{SubtourCut, separate, separate_covers, subtours};
use crate::error::Error;
use crate::selection::{Selection, SelectionInstance};
use coin_cbc::raw::{SecondaryStatus, Status};
use std::collections::{BTreeMap, BTreeSet};
use std::time::Instant;

/// Rounds of the relaxation's cut loop at most.
const LP_ROUNDS: usize = 200;
/// A cut slack for more rounds in a row than this leaves the relaxation.
const CUT_AGE_LIMIT: usize = 3;
/// The share of the allowed relative gap by which a route must beat the incumbent to matter
/// (the rest keeps the returned gap clear of the limit after rounding).
const TARGET_SHARE: f64 = 0.99;

/// The state of one solve: the model's live part, the cut pool, the incumbent, the bound.
struct Search<'a> {
    inst: &'a SelectionInstance,
    links: Links,
    limits: &'a MipLimits,
    t0: Instant,
    live: Live,
    cuts: BTreeSet<Cut>,
    /// Rounds in a row each cut of the pool has been slack (the sub-tour cuts of integer
    /// solutions have none: they stay, or the MIP would find the same sub-tour again).
    ages: BTreeMap<Cut, usize>,
    incumbent: Option<(Vec<usize>, f64)>,
    bound: f64,
    solves: usize,
    /// Each target's candidate nodes, for the cover cuts.
    covers: Vec<Vec<usize>>,
}

/// How the relaxation's cut loop ended.
enum LpEnd {
    /// The incumbent is within the gap of the bound.
    Closed,
    /// No more violated cuts (or rounds, or time).
    Done,
}

impl Search<'_> {
    fn remaining_s(&self) -> f64 {
        self.limits.time_limit_s - self.t0.elapsed().as_secs_f64()
    }

    /// Takes `route` as the incumbent when it covers every target and beats it.
    fn offer(&mut self, route: Vec<usize>) {
        let obj = self.inst.objective(&route);
        if self.inst.covers_all(&route)
            && self.incumbent.as_ref().is_none_or(|(_, c)| obj < *c - 1e-9)
        {
            self.incumbent = Some((route, obj));
        }
    }

    /// The objective a route must beat to matter: the incumbent's less [`TARGET_SHARE`] of the
    /// allowed gap (infinite without an incumbent).
    fn target(&self) -> f64 {
        self.incumbent.as_ref().map_or(f64::INFINITY, |(_, u)| {
            u - TARGET_SHARE * self.limits.relative_gap * u.abs()
        })
    }

    /// Raises the bound to `bound`, a solve's bound over the live links: valid for the full
    /// problem up to the target, which every route through a fixed-out link exceeds.
    fn raise_bound(&mut self, bound: f64) {
        self.bound = self.bound.max(bound.min(self.target()));
    }

    fn closed(&self) -> bool {
        self.incumbent
            .as_ref()
            .is_some_and(|(_, c)| within_gap(*c, self.bound, self.limits.relative_gap))
    }

    fn selection(&self, proven: bool, method: &str) -> Option<Selection> {
        let (route, obj) = self.incumbent.clone()?;
        let mut s = Selection::new(route, obj, self.bound, proven, method);
        s.solves = self.solves;
        Some(s)
    }

    /// Stages 1 and 2: the relaxation's cut loop, a rounded route and fixing by reduced cost
    /// after every round (the bound rises and the model shrinks as it goes).
    fn relaxation(&mut self) -> LpEnd {
        let nodes = self.links.nodes;
        for _ in 0..LP_ROUNDS {
            if self.remaining_s() <= 0.0 {
                break;
            }
            let built = build(self.inst, &self.links, &self.live, &self.cuts, false);
            let solved = run(&self.links, &built, &[("log", "0".into())]);
            self.solves += 1;
            if !solved.sol.raw().is_proven_optimal() {
                break;
            }
            let obj = solved.sol.raw().obj_value();
            self.raise_bound(obj);
            self.offer(rounded_route(self.inst, &solved.z, &solved.vals));
            if self.closed() {
                return LpEnd::Closed;
            }
            let target = self.target();
            if target.is_finite() {
                fix_by_reduced_cost(&self.links, &built, &solved, obj, target, &mut self.live);
            }
            let mut new: Vec<Cut> = separate_pairs(&self.links, &solved.z, &solved.vals)
                .into_iter()
                .chain(separate(
                    nodes,
                    &solved.z,
                    &solved.vals,
                    self.links.directed,
                ))
                .map(Cut::Gsec)
                .chain(separate_blossoms(&self.links, &solved.z, &solved.vals))
                .chain(
                    separate_covers(nodes, &self.covers, &solved.vals, self.links.directed)
                        .into_iter()
                        .map(Cut::Cover),
                )
                .collect();
            new.sort();
            new.dedup();
            new.retain(|c| !self.cuts.contains(c));
            self.age_cuts(&solved);
            self.ages.extend(new.iter().map(|c| (c.clone(), 0)));
            if new.is_empty() {
                break;
            }
            self.cuts.extend(new);
        }
        LpEnd::Done
    }

    /// Cuts slack for more than [`CUT_AGE_LIMIT`] rounds in a row leave the model (separation
    /// brings one back when it is violated again): the relaxation stays small as its point
    /// moves on.
    fn age_cuts(&mut self, solved: &Solved) {
        let xv = link_values(&self.links, &solved.vals);
        let mut dropped = Vec::new();
        for c in &self.cuts {
            let Some(age) = self.ages.get_mut(c) else {
                continue;
            };
            if cut_slack(c, &self.links, &solved.z, &xv) > 1e-6 {
                *age += 1;
                if *age > CUT_AGE_LIMIT {
                    dropped.push(c.clone());
                }
            } else {
                *age = 0;
            }
        }
        for c in dropped {
            self.cuts.remove(&c);
            self.ages.remove(&c);
        }
    }

    /// Stage 3: the MIP over the live links with the pool's cuts. The selection when that ends
    /// the solve (a route came out, nothing beats the target, the incumbent is within the gap,
    /// or time is up); `None` when the integer solution's sub-tours were cut for another round.
    fn integer_round(&mut self) -> Result<Option<Selection>, Error> {
        let m = self.inst.m();
        let nodes = self.links.nodes;
        let out_of_time = |s: &Self| {
            s.selection(false, "mip")
                .map(Some)
                .ok_or_else(|| Error::Solver("time limit reached before any route".into()))
        };
        if self.remaining_s() <= 0.0 {
            return out_of_time(self);
        }
        let built = build(self.inst, &self.links, &self.live, &self.cuts, true);
        let mut params = vec![
            ("log", "0".to_string()),
            ("sec", format!("{}", self.remaining_s().max(1.0).ceil())),
            ("ratioGap", format!("{}", self.limits.relative_gap)),
            // The target is the cutoff; CBC's own heuristics only cost time here. Its
            // preprocessing and its general cuts too: with the pool's cuts and the links fixed
            // out, they rarely move the bound (on random sets of 50 to 100 targets, the MIP's
            // rounds took about half as long without them).
            ("heuristicsOnOff", "off".to_string()),
            ("preprocess", "off".to_string()),
            ("cuts", "off".to_string()),
            // With the incumbent as the cutoff the tree is there to prove, not to find: diving
            // keeps each node's LP a small change from its parent's, and on random sets of 50
            // and 100 targets the proof took about 40 % less time than best-bound order.
            ("nodeStrategy", "depth".to_string()),
        ];
        let target = self.target();
        if target.is_finite() {
            let c = target + 1e-6 * (1.0 + target.abs());
            params.push(("cutoff", format!("{c}")));
        }
        let solved = run(&self.links, &built, &params);
        self.solves += 1;
        let raw = solved.sol.raw();
        if raw.is_proven_infeasible() {
            // Nothing beats the cutoff: the incumbent is within the gap of the optimum.
            return match self.incumbent {
                Some(_) => {
                    self.bound = self.bound.max(target);
                    Ok(self.selection(true, "mip_start"))
                }
                None => Err(Error::Solver("CBC: the MIP is infeasible".into())),
            };
        }
        let round_bound = raw.best_possible_value();
        if round_bound.is_finite() {
            self.raise_bound(round_bound);
        }
        let timed_out = raw.status() == Status::Stopped
            && raw.secondary_status() == SecondaryStatus::StoppedOnTime;
        let proven = raw.is_proven_optimal() && !timed_out;
        let vals = &solved.vals;
        let integral = vals.iter().all(|l| l.value < 1e-6 || l.value > 1.0 - 1e-6);
        let tours = if integral {
            subtours(nodes, vals)
        } else {
            Vec::new()
        };
        if integral && !vals.is_empty() && tours.is_empty() {
            let route = route_of(vals, m, self.links.directed);
            if !self.inst.covers_all(&route) {
                return Err(Error::Solver(
                    "CBC returned a route that misses targets".into(),
                ));
            }
            self.offer(route);
            return Ok(self.selection(proven, "mip"));
        }
        if integral && !tours.is_empty() {
            self.offer(patched_route(self.inst, vals, self.links.directed));
            if self.closed() {
                return Ok(self.selection(true, "mip"));
            }
        }
        if timed_out || tours.is_empty() {
            return out_of_time(self);
        }
        // Each sub-tour, cut at every one of its nodes, for good.
        for t in tours {
            for &k in &t.set {
                let cut = Cut::Gsec(SubtourCut {
                    set: t.set.clone(),
                    k,
                });
                self.ages.remove(&cut);
                self.cuts.insert(cut);
            }
        }
        Ok(None)
    }
}

/// Solves the MIP by the cut loop; `start` is a feasible route (the first incumbent).
pub(super) fn solve(
    inst: &SelectionInstance,
    start: Option<&[usize]>,
    limits: &MipLimits,
) -> Result<Selection, Error> {
    let m = inst.m();
    let links = Links::of(inst);
    let mut search = Search {
        inst,
        live: Live {
            link: vec![true; links.pairs.len()],
            stop: vec![true; m],
            stop_on: vec![false; m],
        },
        links,
        limits,
        t0: Instant::now(),
        cuts: BTreeSet::new(),
        ages: BTreeMap::new(),
        incumbent: None,
        bound: f64::NEG_INFINITY,
        solves: 0,
        covers: (0..inst.n_targets)
            .map(|t| {
                (0..m)
                    .filter(|&k| inst.cover[k].contains(&t))
                    .map(|k| k + 1)
                    .collect()
            })
            .collect(),
    };
    if let Some(r) = start.filter(|r| r.iter().all(|&k| k < m)) {
        search.offer(r.to_vec());
    }
    loop {
        if let LpEnd::Closed = search.relaxation() {
            return Ok(search.selection(true, "mip").expect("an incumbent"));
        }
        if let Some(selection) = search.integer_round()? {
            return Ok(selection);
        }
    }
}

/// Whether a route of objective `upper` is within the relative `gap` of the lower `bound`.
fn within_gap(upper: f64, bound: f64, gap: f64) -> bool {
    upper - bound <= gap * upper.abs().max(1e-9)
}
