//! Planner stages against the number of targets (10..50, and 100), on random target sets made
//! by the scenario generator around the sedan: two seeds per size (`1000 + n` and 4242), beside
//! the paper's Table I.
//!
//! Criterion times the whole `plan` call; at the end the per-stage medians (IK, overlap,
//! circles, MIP, overall) over the same runs are printed per set, with the MIP's largest gap
//! and whether every run was proven optimal, then the region fidelity of the first targets of
//! each 10..50 set: the area IoU of the working region against a reference sampled on a lattice
//! five times finer with a far more thorough search, by the planner's own sampler and by the
//! independent numeric sampler, and the ceiling any mask on the working lattice reaches against
//! the first (the reference itself decided at the coarse cell centres); and the IoU of the
//! search alone: the working region against every cell of the same lattice decided by the same
//! per-cell test (what the flood fill, its seeds and its early rejection lose).

use criterion::{Criterion, criterion_group, criterion_main};
use planner::fidelity::{Reference, region_iou_against, region_iou_exhaustive};
use planner::region::{CellMask, Lattice};
use planner::{Method, PlannerStats, PlanningProblem, plan_with_model};
use scenario::planning::planning_problem;
use scenario::{Scenario, random, sedan_dts14_path};
use std::cell::RefCell;
use std::time::Duration;

const PAPER_OVERALL_S: [(usize, f64); 5] = [
    (10, 11.36),
    (20, 18.62),
    (30, 25.26),
    (40, 32.13),
    (50, 48.24),
];
const SIZES: [usize; 6] = [10, 20, 30, 40, 50, 100];
/// Seeds of each size's sets: the size's own and one shared by all.
fn seeds(n: usize) -> [u64; 2] {
    [1000 + n as u64, 4242]
}
/// Targets of each 10..50 set whose region fidelity is measured (spread over the set: the
/// sets of one seed share their first targets).
const IOU_TARGETS: usize = 4;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

struct Row {
    n: usize,
    seed: u64,
    stage_s: [f64; 5],
    max_gap: f64,
    all_proven: bool,
    candidates: usize,
    stances: usize,
}

/// Region IoU of targets `k n / IOU_TARGETS` against both references, the lattice's ceiling,
/// and against the exhaustive evaluation of the same lattice.
fn fidelity(problem: &PlanningProblem, model: &robot::Model) -> [Vec<f64>; 4] {
    let mut out = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
    let n = problem.targets.len();
    for t in (0..IOU_TARGETS).map(|k| k * n / IOU_TARGETS) {
        let (iou, coarse, fine) =
            region_iou_against(problem, model, t, 5, Reference::Planner).expect("region fidelity");
        let (iou_numeric, _, _) =
            region_iou_against(problem, model, t, 5, Reference::Numeric).expect("region fidelity");
        out[0].push(iou);
        out[1].push(iou_numeric);
        out[2].push(at_centres_of(&fine, coarse.lattice).iou_against(&fine));
        let (same_lattice, _, _) =
            region_iou_exhaustive(problem, model, t).expect("region fidelity");
        out[3].push(same_lattice);
    }
    out
}

/// The mask on the coarser `lattice` whose cells have their centres in `fine`.
fn at_centres_of(fine: &CellMask, lattice: Lattice) -> CellMask {
    let mut out = CellMask::empty(lattice);
    for (i, j) in fine.cells() {
        let (ci, cj) = lattice.index_of(fine.lattice.centre(i, j));
        if fine.contains_point(lattice.centre(ci, cj)) {
            out.insert(ci, cj);
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let template = Scenario::load(sedan_dts14_path()).expect("sedan scenario loads");
    let model = robot::Model::from_urdf_file(&template.robot.urdf_path).expect("URDF loads");
    let mut rows = Vec::new();
    let mut ious = Vec::new();
    let mut group = c.benchmark_group("planner");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(100));
    group.measurement_time(Duration::from_secs(3));
    for &n in &SIZES {
        for seed in seeds(n) {
            let scenario = random::generate(&template, n, seed).expect("random targets");
            let problem = planning_problem(&scenario);
            let runs: RefCell<Vec<(PlannerStats, f64, bool, usize)>> = RefCell::new(Vec::new());
            group.bench_function(format!("plan_mip_{n}_targets_seed_{seed}"), |b| {
                b.iter(|| {
                    let p = plan_with_model(&problem, &model, Method::Mip, &|_| {}).expect("plan");
                    runs.borrow_mut().push((
                        p.stats.clone(),
                        p.gap,
                        p.proven_optimal,
                        p.stances.stances.len(),
                    ));
                })
            });
            let runs = runs.into_inner();
            let col = |f: &dyn Fn(&PlannerStats) -> f64| {
                median(runs.iter().map(|(s, ..)| f(s)).collect())
            };
            rows.push(Row {
                n,
                seed,
                stage_s: [
                    col(&|s| s.ik_s),
                    col(&|s| s.overlap_s),
                    col(&|s| s.circles_s),
                    col(&|s| s.mip_s),
                    col(&|s| s.overall_s),
                ],
                max_gap: runs.iter().map(|r| r.1).fold(0.0, f64::max),
                all_proven: runs.iter().all(|r| r.2),
                candidates: runs[0].0.candidates,
                stances: runs[0].3,
            });
            if n <= 50 {
                ious.push((n, seed, fidelity(&problem, &model)));
            }
        }
    }
    group.finish();
    println!(
        "\ntargets  seed  IK (s)  overlap (s)  circles (s)  MIP (s)  overall (s)  max gap (%)  proven  candidates  stances  paper overall (s)"
    );
    for r in &rows {
        let [ik, ov, ci, mip, all] = r.stage_s;
        let paper = PAPER_OVERALL_S
            .iter()
            .find(|(n, _)| *n == r.n)
            .map_or("-".to_string(), |(_, p)| format!("{p:.2}"));
        println!(
            "{:>7}  {:>4}  {ik:>6.3}  {ov:>11.3}  {ci:>11.3}  {mip:>7.3}  {all:>11.3}  {:>11.4}  {:>6}  {:>10}  {:>7}  {paper:>17}",
            r.n,
            r.seed,
            100.0 * r.max_gap,
            if r.all_proven { "yes" } else { "no" },
            r.candidates,
            r.stances
        );
    }
    println!(
        "\nregion IoU of {IOU_TARGETS} targets per set against the 5x finer reference, and against the exhaustive same lattice (mean / min)"
    );
    println!(
        "targets  seed  planner reference  numeric reference  lattice ceiling  same lattice, exhaustive"
    );
    let stat = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        format!("{mean:.3} / {:.3}", v.iter().copied().fold(1.0, f64::min))
    };
    for (n, seed, [own, numeric, ceiling, same]) in &ious {
        println!(
            "{n:>7}  {seed:>4}  {:>17}  {:>17}  {:>15}  {:>24}",
            stat(own),
            stat(numeric),
            stat(ceiling),
            stat(same)
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
