//! Planner stages against the number of targets (10..50), on random target sets made by the
//! scenario generator around the sedan (fixed seeds), beside the paper's Table I.
//!
//! Criterion times the whole `plan` call; the per-stage medians (IK, overlap, circles, MIP,
//! overall) over the same runs are printed at the end with the MIP gap and the region IoU.

use criterion::{Criterion, criterion_group, criterion_main};
use inspect::planning::planning_problem;
use inspect::scenario::{Scenario, random, sedan_dts14_path};
use planner::{Method, PlannerStats, plan_with_model};
use std::cell::RefCell;
use std::time::Duration;

const PAPER_OVERALL_S: [f64; 5] = [11.36, 18.62, 25.26, 32.13, 48.24];
const SIZES: [usize; 5] = [10, 20, 30, 40, 50];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench(c: &mut Criterion) {
    let template = Scenario::load(sedan_dts14_path()).expect("sedan scenario loads");
    let model = robot::Model::from_urdf_file(&template.robot.urdf_path).expect("URDF loads");
    let mut table = Vec::new();
    let mut group = c.benchmark_group("planner");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(100));
    group.measurement_time(Duration::from_secs(3));
    for (k, &n) in SIZES.iter().enumerate() {
        let scenario = random::generate(&template, n, 1000 + n as u64).expect("random targets");
        let problem = planning_problem(&scenario);
        let runs: RefCell<Vec<(PlannerStats, f64)>> = RefCell::new(Vec::new());
        group.bench_function(format!("plan_mip_{n}_targets"), |b| {
            b.iter(|| {
                let p = plan_with_model(&problem, &model, Method::Mip, &|_| {}).expect("plan");
                runs.borrow_mut().push((p.stats.clone(), p.gap));
            })
        });
        let runs = runs.into_inner();
        let col =
            |f: &dyn Fn(&PlannerStats) -> f64| median(runs.iter().map(|(s, _)| f(s)).collect());
        let (iou, _, _) = planner::region_iou(&problem, &model, 0, 5).expect("iou");
        table.push((
            n,
            col(&|s| s.ik_s),
            col(&|s| s.overlap_s),
            col(&|s| s.circles_s),
            col(&|s| s.mip_s),
            col(&|s| s.overall_s),
            runs.iter().map(|(_, g)| *g).fold(0.0, f64::max),
            runs[0].0.candidates,
            iou,
            PAPER_OVERALL_S[k],
        ));
    }
    group.finish();
    println!(
        "\ntargets  IK (s)  overlap (s)  circles (s)  MIP (s)  overall (s)  max gap  candidates  IoU(t0)  paper overall (s)"
    );
    for (n, ik, ov, ci, mip, all, gap, cands, iou, paper) in table {
        println!(
            "{n:>7}  {ik:>6.3}  {ov:>11.3}  {ci:>11.3}  {mip:>7.3}  {all:>11.3}  {gap:>7.1e}  {cands:>10}  {iou:>7.3}  {paper:>17.2}"
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
