//! Stage 3 of [`crate::plan_with_model`]: the tolerance circles of the arrangement's pieces and
//! of each target's whole region, the targets each circle's centre serves (checked by exact IK
//! and collision), one candidate stance per circle, and the naive baseline's stance of each
//! target.

use crate::collision::ParryVehicle;
use crate::error::Error;
use crate::ik_sampling::{ArmModel, ArmSolution, IkAttempts};
use crate::overlap::{Arrangement, Region};
use crate::plan::mix;
use crate::region::{EdgePolygon, Lattice};
use crate::select_stage::NaiveStance;
use crate::target::PlanningProblem;
use crate::tolerance_circle::{Candidate, CandidateOrigin, pole_of_inaccessibility};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use robot::math::Isometry3;
use std::collections::BTreeMap;

/// Random IK attempts at a circle centre during the exact verification.
const VERIFY_ATTEMPTS: usize = 30;
/// Iterations per IK attempt during verification.
const VERIFY_ITERATIONS: usize = 100;
/// Cells of a region tried, deepest first, when its own circle fails the exact check.
const FALLBACK_CELLS: usize = 16;

/// A circle before verification: (group, heading, centre, radius, label, origin).
type RawCircle = (usize, f64, [f64; 2], f64, Vec<usize>, CandidateOrigin);

/// The targets a circle's centre serves, the arm angles of each, and the claims dropped.
type Verified = (Vec<usize>, Vec<Vec<f64>>, usize);

/// What stage 3 needs from the earlier stages.
pub(crate) struct CircleInput<'a> {
    pub problem: &'a PlanningProblem,
    pub arm: &'a ArmModel,
    pub env: &'a ParryVehicle,
    pub lattice: Lattice,
    pub regions: &'a [Region],
    /// Whether each target's stances must hold the reach margin.
    pub holding: &'a [bool],
    pub arrangements: &'a [Arrangement],
    /// Each region's boundary polygon, in target order.
    pub polygons: &'a [EdgePolygon],
}

/// What stage 3 gives back.
pub(crate) struct Circles {
    pub candidates: Vec<Candidate>,
    /// Each target's candidate at its own region's circle (or a verified cell of it), if any.
    pub naive_candidate: Vec<Option<usize>>,
    /// Each target's own region's circle (centre, radius before the half-cell shrink), m.
    pub naive_circles: Vec<([f64; 2], f64)>,
    /// Claims the exact check dropped.
    pub claims_dropped: usize,
    /// The half-cell the circles are shrunk by, m.
    pub half_cell_m: f64,
}

impl CircleInput<'_> {
    /// Precision of the poles of inaccessibility, m.
    fn precision_m(&self) -> f64 {
        0.05 * self.problem.settings.grid_cell_m
    }

    /// The sampled boundary is known to half a cell: circles are shrunk by that much, so every
    /// point of a tolerance circle lies inside the true region (barring sub-cell holes).
    fn half_cell_m(&self) -> f64 {
        0.5 * self.problem.settings.grid_cell_m
    }

    /// The largest inscribed circle of each component of each piece label's intersection that
    /// keeps the minimum tolerance radius after the shrink.
    fn piece_circles(&self) -> Vec<RawCircle> {
        let s = &self.problem.settings;
        let (precision, half_cell, r_min) = (
            self.precision_m(),
            self.half_cell_m(),
            s.min_tolerance_radius_m,
        );
        let min_cells = (std::f64::consts::PI * r_min * r_min / (s.grid_cell_m * s.grid_cell_m))
            .floor() as usize;
        let mut raw = Vec::new();
        for a in self.arrangements {
            let yaw = self
                .regions
                .iter()
                .find(|r| r.group == a.group)
                .map_or(0.0, |r| r.yaw_rad);
            let mut labels: Vec<&Vec<usize>> = a.pieces.iter().map(|(p, _)| &p.targets).collect();
            labels.sort();
            labels.dedup();
            let found: Vec<Vec<([f64; 2], f64)>> = labels
                .par_iter()
                .map(|label| {
                    a.intersection(label, self.lattice)
                        .components()
                        .into_iter()
                        .filter(|c| c.len() >= min_cells.max(1))
                        .filter_map(|c| {
                            pole_of_inaccessibility(&EdgePolygon::of_mask(&c), precision)
                        })
                        .filter(|(_, r)| *r - half_cell >= r_min)
                        .collect()
                })
                .collect();
            for (label, circles) in labels.iter().zip(found) {
                for (c, r) in circles {
                    raw.push((a.group, yaw, c, r, (*label).clone(), CandidateOrigin::Piece));
                }
            }
        }
        raw
    }

    /// The naive baseline's circles: each target's whole region.
    fn region_circles(&self) -> Vec<([f64; 2], f64)> {
        let precision = self.precision_m();
        self.regions
            .par_iter()
            .zip(self.polygons.par_iter())
            .map(|(r, poly)| {
                pole_of_inaccessibility(poly, precision).unwrap_or_else(|| {
                    let (i, j) = r.mask.cells().next().expect("non-empty region");
                    (self.lattice.centre(i, j), 0.0)
                })
            })
            .collect()
    }

    /// Claims: every target of the group whose region contains the whole circle, and the
    /// circle's own label.
    fn claims(&self, raw: &[RawCircle]) -> Vec<Vec<usize>> {
        raw.par_iter()
            .map(|(g, _, c, r, label, _)| {
                let mut out: Vec<usize> = self
                    .regions
                    .iter()
                    .filter(|reg| reg.group == *g)
                    .filter(|reg| {
                        let p = &self.polygons[reg.target];
                        p.contains(*c) && p.boundary_distance(*c) >= *r - 1e-9
                    })
                    .map(|reg| reg.target)
                    .collect();
                out.extend(label.iter().copied());
                out.sort_unstable();
                out.dedup();
                out
            })
            .collect()
    }

    /// The exact check of target `t` from `base`: IK at the exact tolerances from `warm` (the
    /// sampled cell's angles) and [`VERIFY_ATTEMPTS`] random starts, clear of the vehicle and,
    /// with `margin`, holding the reach margin.
    fn verify_at(
        &self,
        t: usize,
        base: &Isometry3<f64>,
        warm: Option<&[f64]>,
        margin: bool,
        rng: &mut ChaCha8Rng,
    ) -> Option<ArmSolution> {
        let attempts = IkAttempts {
            warm,
            random: VERIFY_ATTEMPTS,
            iterations: VERIFY_ITERATIONS,
            margin,
        };
        let mut counts = Default::default();
        self.arm.solve_at(
            self.env,
            &self.problem.targets[t],
            base,
            &attempts,
            rng,
            &mut counts,
        )
    }

    /// Exact IK + collision at each centre for each claim.
    fn verify(&self, raw: &[RawCircle], claimed: &[Vec<usize>]) -> Vec<Verified> {
        let seed = self.problem.settings.seed;
        raw.par_iter()
            .zip(claimed.par_iter())
            .enumerate()
            .map(|(k, ((_, yaw, c, _, _, _), claims))| {
                let base = self.arm.world_from_base(*c, *yaw);
                let (mut ok, mut qs, mut dropped) = (Vec::new(), Vec::new(), 0);
                for &t in claims {
                    let cell = self.lattice.index_of(*c);
                    let warm = self.regions[t].solutions.get(&cell).map(|q| q.as_slice());
                    let mut rng = ChaCha8Rng::seed_from_u64(mix(seed, k as u64, 1000 + t as u64));
                    match self.verify_at(t, &base, warm, self.holding[t], &mut rng) {
                        Some(sol) => {
                            ok.push(t);
                            qs.push(sol.q_rad);
                        }
                        None => dropped += 1,
                    }
                }
                (ok, qs, dropped)
            })
            .collect()
    }

    /// One candidate per circle: the same circle found twice (a target's region circle and the
    /// circle of its piece that does not overlap, when the overlaps are far from its centre)
    /// comes out with centres within the poles' precision, and two copies of a stop would only
    /// let the MIP's relaxation split the visit between them.
    fn candidates(&self, raw: Vec<RawCircle>, verified: Vec<Verified>, out: &mut Circles) {
        let same_circle_m = 2.0 * self.precision_m();
        let mut seen: BTreeMap<Vec<usize>, Vec<usize>> = BTreeMap::new();
        let candidates = &mut out.candidates;
        for ((g, yaw, c, r, label, origin), (ok, qs, dropped)) in raw.into_iter().zip(verified) {
            out.claims_dropped += dropped;
            if ok.is_empty() {
                continue;
            }
            let twin = seen.get(&ok).and_then(|ks| {
                ks.iter().copied().find(|&k| {
                    let d = &candidates[k];
                    d.group == g
                        && (d.centre_m[0] - c[0]).hypot(d.centre_m[1] - c[1]) <= same_circle_m
                })
            });
            let idx = if let Some(i) = twin {
                i
            } else {
                let in_overlap = ok.len() >= 2;
                candidates.push(Candidate {
                    centre_m: c,
                    yaw_rad: yaw,
                    radius_m: (r - out.half_cell_m).max(0.0),
                    group: g,
                    targets: ok.clone(),
                    arm_q_rad: qs,
                    in_overlap,
                    origin,
                });
                seen.entry(ok).or_default().push(candidates.len() - 1);
                candidates.len() - 1
            };
            if origin == CandidateOrigin::Region && candidates[idx].targets.contains(&label[0]) {
                out.naive_candidate[label[0]] = Some(idx);
            }
        }
    }

    /// A target whose own circle failed the exact check falls back on its sampled cells,
    /// deepest first: each cell centre was solved while sampling, so one of them verifies. With
    /// the reach margin first; a target none of whose deepest cells holds it takes one without
    /// (the margin is a preference here, a stance is not). Returns the candidate and its circle.
    fn cell_fallback(&self, t: usize) -> Option<(Candidate, ([f64; 2], f64))> {
        let (region, poly) = (&self.regions[t], &self.polygons[t]);
        let mut cells: Vec<((i32, i32), f64)> = region
            .mask
            .cells()
            .map(|(i, j)| ((i, j), poly.boundary_distance(self.lattice.centre(i, j))))
            .collect();
        cells.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let modes: &[bool] = if self.holding[t] {
            &[true, false]
        } else {
            &[false]
        };
        let tries = modes.iter().flat_map(|&m| {
            cells
                .iter()
                .take(FALLBACK_CELLS)
                .enumerate()
                .map(move |(k, c)| (k, c, m))
        });
        let seed = self.problem.settings.seed;
        for (k, &((i, j), d), margin) in tries {
            let c = self.lattice.centre(i, j);
            let base = self.arm.world_from_base(c, region.yaw_rad);
            let warm = region.solutions.get(&(i, j)).map(|q| q.as_slice());
            let mut rng = ChaCha8Rng::seed_from_u64(mix(seed, 77 + k as u64, t as u64));
            if let Some(sol) = self.verify_at(t, &base, warm, margin, &mut rng) {
                let candidate = Candidate {
                    centre_m: c,
                    yaw_rad: region.yaw_rad,
                    radius_m: (d - self.half_cell_m()).max(0.0),
                    group: region.group,
                    targets: vec![t],
                    arm_q_rad: vec![sol.q_rad],
                    in_overlap: false,
                    origin: CandidateOrigin::Region,
                };
                return Some((candidate, (c, d)));
            }
        }
        None
    }

    /// Runs the stage.
    pub fn run(self) -> Circles {
        let n = self.regions.len();
        let mut raw = self.piece_circles();
        let naive_circles = self.region_circles();
        for (t, &(c, r)) in naive_circles.iter().enumerate() {
            let region = &self.regions[t];
            raw.push((
                region.group,
                region.yaw_rad,
                c,
                r,
                vec![t],
                CandidateOrigin::Region,
            ));
        }
        let claimed = self.claims(&raw);
        let verified = self.verify(&raw, &claimed);
        let mut out = Circles {
            candidates: Vec::new(),
            naive_candidate: vec![None; n],
            naive_circles,
            claims_dropped: 0,
            half_cell_m: self.half_cell_m(),
        };
        self.candidates(raw, verified, &mut out);
        for t in 0..n {
            if out.naive_candidate[t].is_some() {
                continue;
            }
            if let Some((candidate, circle)) = self.cell_fallback(t) {
                out.candidates.push(candidate);
                out.naive_candidate[t] = Some(out.candidates.len() - 1);
                out.naive_circles[t] = circle;
            }
        }
        out
    }
}

impl Circles {
    /// The candidates of the selection instance: those that keep the minimum tolerance radius,
    /// and for a target none of them serves, its own region's circle however small. Fails with
    /// [`Error::NoFeasibleStance`] for a target with no candidate at all.
    pub fn instance_members(&self, problem: &PlanningProblem) -> Result<Vec<usize>, Error> {
        let r_min = problem.settings.min_tolerance_radius_m;
        let mut in_instance: Vec<usize> = (0..self.candidates.len())
            .filter(|&k| self.candidates[k].radius_m >= r_min)
            .collect();
        for (t, naive_k) in self.naive_candidate.iter().enumerate() {
            if !in_instance
                .iter()
                .any(|&k| self.candidates[k].targets.contains(&t))
            {
                match *naive_k {
                    Some(k) => in_instance.push(k),
                    None => {
                        return Err(Error::NoFeasibleStance {
                            target: problem.targets[t].id.clone(),
                        });
                    }
                }
            }
        }
        in_instance.sort_unstable();
        in_instance.dedup();
        Ok(in_instance)
    }

    /// The naive baseline's stances, one per target in target order, at its own region's
    /// circle with the arm angles verified there (else the sampled cell's, else none).
    pub fn naive_stances(&self, regions: &[Region], lattice: Lattice) -> Vec<NaiveStance> {
        (0..regions.len())
            .map(|t| {
                let (c, r) = self.naive_circles[t];
                let arm_q_rad = self.naive_candidate[t]
                    .and_then(|k| {
                        let cand = &self.candidates[k];
                        cand.targets
                            .iter()
                            .position(|&x| x == t)
                            .map(|p| cand.arm_q_rad[p].clone())
                    })
                    .or_else(|| regions[t].solutions.get(&lattice.index_of(c)).cloned())
                    .unwrap_or_default();
                NaiveStance {
                    centre_m: c,
                    yaw_rad: regions[t].yaw_rad,
                    radius_m: (r - self.half_cell_m).max(0.0),
                    arm_q_rad,
                }
            })
            .collect()
    }
}
