//! [`super::Formulation::CutLoop`]: the MIP of paper section III.C with its sub-tours
//! eliminated by generalized sub-tour elimination constraints (GSEC) added as they are needed,
//! built directly on CBC's model (`coin_cbc`).
//!
//! When the travel times between candidates are symmetric the route is modelled by undirected
//! edges `x_e` with degree `2 z_k` at each candidate and 1 at the start and the end (half the
//! variables of the arc model, and a tighter relaxation); otherwise by arcs `o_ij` with one arc
//! in and one out of each stop. The solve has three stages:
//! 1. the linear relaxation, cut until it violates no GSEC ([`super::subtour::separate`]): a
//!    lower bound and the reduced costs of every link and stop;
//! 2. reduced-cost fixing against the start route's objective `U`: a link or stop whose reduced
//!    cost lifts the bound above `U` is in no route better than the start, and leaves the model
//!    (Nemhauser and Wolsey, "Integer and Combinatorial Optimization", 1988, II.2.3);
//! 3. the MIP over what is left, with the cuts, `U` as CBC's cutoff, and a re-solve with more
//!    cuts while the integer solution holds a sub-tour.
//!
//! Every bound is valid for the full problem (the cuts are valid, and a route better than `U`
//! uses no fixed-out link). At the time limit the best route found so far is returned with it.

use super::MipLimits;
use super::cuts::{Cut, cut_slack, link_values, separate_blossoms, separate_pairs};
use super::model::{Links, Live, Solved, build, fix_by_reduced_cost, run};
use super::routes::{patched_route, rounded_route, route_of};
use super::subtour::{SubtourCut, separate, subtours};
use crate::error::Error;
use crate::selection::{Selection, SelectionInstance};
use coin_cbc::raw::{SecondaryStatus, Status};
use std::collections::{BTreeMap, BTreeSet};
use std::time::Instant;

/// Rounds of the relaxation's cut loop at most.
const LP_ROUNDS: usize = 200;
/// A cut slack for more rounds in a row than this leaves the relaxation.
const CUT_AGE_LIMIT: usize = 3;

/// The state of one solve: the model's live part, the cut pool, the incumbent, the bound.
struct Search<'a> {
    inst: &'a SelectionInstance,
    links: Links,
    limits: &'a MipLimits,
    t0: Instant,
    live: Live,
    cuts: BTreeSet<Cut>,
    /// Rounds in a row each cut of the pool has been slack.
    ages: BTreeMap<Cut, usize>,
    incumbent: Option<(Vec<usize>, f64)>,
    bound: f64,
    solves: usize,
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
            self.bound = self.bound.max(obj);
            self.offer(rounded_route(self.inst, &solved.z, &solved.vals));
            if self.closed() {
                return LpEnd::Closed;
            }
            if let Some((_, upper)) = &self.incumbent {
                fix_by_reduced_cost(&self.links, &built, &solved, obj, *upper, &mut self.live);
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
                .collect();
            new.sort();
            new.dedup();
            new.retain(|c| !self.cuts.contains(c));
            self.age_cuts(&solved);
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
            let age = self.ages.entry(c.clone()).or_insert(0);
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

    /// Stage 3: the MIP over the live links with the pool's cuts, re-solved with each integer
    /// solution's sub-tours cut, until a route comes out or the incumbent (a sub-tour solution
    /// patched into a route counts) is within the gap of the bound.
    fn integer_rounds(&mut self) -> Result<Selection, Error> {
        let m = self.inst.m();
        let nodes = self.links.nodes;
        let out_of_time = |s: &Self| {
            s.selection(false, "mip")
                .ok_or_else(|| Error::Solver("time limit reached before any route".into()))
        };
        loop {
            if self.remaining_s() <= 0.0 {
                return out_of_time(self);
            }
            let built = build(self.inst, &self.links, &self.live, &self.cuts, true);
            let mut params = vec![
                ("log", "0".to_string()),
                ("sec", format!("{}", self.remaining_s().max(1.0).ceil())),
                ("ratioGap", format!("{}", self.limits.relative_gap)),
                // The incumbent is the cutoff; CBC's own heuristics only cost time here.
                ("heuristicsOnOff", "off".to_string()),
            ];
            if let Some((_, c)) = &self.incumbent {
                params.push(("cutoff", format!("{}", c + 1e-6 * (1.0 + c.abs()))));
            }
            let solved = run(&self.links, &built, &params);
            self.solves += 1;
            let raw = solved.sol.raw();
            if raw.is_proven_infeasible() {
                // Nothing beats the cutoff: the incumbent is optimal.
                return match self.incumbent.clone() {
                    Some((_, obj)) => {
                        self.bound = obj;
                        Ok(self.selection(true, "mip_start").expect("an incumbent"))
                    }
                    None => Err(Error::Solver("CBC: the MIP is infeasible".into())),
                };
            }
            let round_bound = raw.best_possible_value();
            if round_bound.is_finite() {
                self.bound = self.bound.max(round_bound);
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
                return Ok(self.selection(proven, "mip").expect("an incumbent"));
            }
            if integral && !tours.is_empty() {
                self.offer(patched_route(self.inst, vals, self.links.directed));
                if self.closed() {
                    return Ok(self.selection(true, "mip").expect("an incumbent"));
                }
            }
            if timed_out || tours.is_empty() {
                return out_of_time(self);
            }
            // Each sub-tour, cut at every one of its nodes.
            for t in tours {
                for &k in &t.set {
                    self.cuts.insert(Cut::Gsec(SubtourCut {
                        set: t.set.clone(),
                        k,
                    }));
                }
            }
        }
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
    };
    if let Some(r) = start.filter(|r| r.iter().all(|&k| k < m)) {
        search.offer(r.to_vec());
    }
    match search.relaxation() {
        LpEnd::Closed => Ok(search.selection(true, "mip").expect("an incumbent")),
        LpEnd::Done => search.integer_rounds(),
    }
}

/// Whether a route of objective `upper` is within the relative `gap` of the lower `bound`.
fn within_gap(upper: f64, bound: f64, gap: f64) -> bool {
    upper - bound <= gap * upper.abs().max(1e-9)
}
