//! Fuzz harness over the planner: mutated versions of the shipped scenarios, cut down to one to
//! three targets so that each plan is short, mostly nudged (a number scaled by 0.5-2, a setting
//! at the end of its range) and sometimes mutated structurally as in `fuzz_scenario.rs`. Every
//! scenario the checker accepts is planned (MIP, heuristic or naive, unreachable targets skipped
//! or not) under a time and a memory budget (a counting global allocator): the planner must
//! return a plan or explain the unreachable targets, never panic, never run over the budget.
//!
//! CI runs 60 inputs; `INSPECT_FUZZ_INPUTS=10000 cargo test --release --test fuzz_planner --
//! --nocapture` runs 10,000 (`scenarios/README.md`, "Fuzzing").

mod fuzzing;

use fuzzing::{
    Tally, base_seed, inputs, keep_some_targets, mutate, nudge, rng_for, scratch, sources,
    write_mesh,
};
use planner::{Method, PlanOptions};
use rand::Rng;
use scenario::Scenario;
use std::time::Duration;

#[global_allocator]
static ALLOCATOR: fuzzing::CountingAllocator = fuzzing::CountingAllocator;

/// Inputs in CI.
const CI_INPUTS: usize = 60;
/// Most CPU time a plan may take, s (a 3-target plan takes about 0.1 s; three targets at the
/// finest lattice allowed, 5 mm, that no heading reaches take 11 s: stage 1 tries eight headings).
const TIME_BUDGET: Duration = Duration::from_secs(20);
/// Most memory a plan may hold at once, bytes.
const MEMORY_BUDGET: usize = 2 << 30;

/// The robot models loaded so far, by URDF path (the harness plans thousands of scenarios
/// with the same robot).
type Models = std::collections::HashMap<std::path::PathBuf, robot::Model>;

fn plan_one(
    s: &Scenario,
    models: &mut Models,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<bool, String> {
    let problem = scenario::planning::planning_problem(s);
    let path = &s.robot.urdf_path;
    if !models.contains_key(path) {
        let model = robot::Model::from_urdf_file(path)
            .map_err(|e| format!("accepted, but its URDF does not load: {e}"))?;
        models.insert(path.clone(), model);
    }
    let model = &models[path];
    let method = [Method::Mip, Method::Heuristic, Method::Naive][rng.gen_range(0..3)];
    let options = PlanOptions {
        skip_unreachable: rng.gen_bool(0.5),
    };
    match planner::plan_with_options(&problem, model, method, &options, &|_| {}) {
        Ok(plan) => {
            if plan.targets.len() + plan.skipped.len() != problem.targets.len() {
                return Err(format!(
                    "{} planned and {} skipped of {} targets",
                    plan.targets.len(),
                    plan.skipped.len(),
                    problem.targets.len()
                ));
            }
            let served: usize = plan.stances.stances.iter().map(|st| st.targets.len()).sum();
            if served < plan.targets.len() {
                return Err(format!("{served} of {} targets served", plan.targets.len()));
            }
            Ok(true)
        }
        Err(planner::Error::Unreachable(targets)) if !targets.is_empty() => Ok(false),
        Err(e) => Err(format!("accepted, but the planner failed: {e}")),
    }
}

#[test]
fn accepted_scenarios_are_planned_within_the_budget() {
    let sources = sources();
    let dir = scratch("planner");
    let seed = base_seed() ^ 0x00FF_00FF;
    let file = dir.join("fuzz.toml");
    let mut models = Models::new();
    let tally = Tally::run(inputs(CI_INPUTS), TIME_BUDGET, MEMORY_BUDGET, |k| {
        let mut rng = rng_for(seed, k);
        let mesh = write_mesh(&mut rng, &dir);
        let base = &sources[rng.gen_range(0..sources.len())];
        let mut text = keep_some_targets(&mut rng, base, 3);
        for _ in 0..rng.gen_range(1..=2) {
            text = nudge(&mut rng, &text);
        }
        let bytes = if rng.gen_bool(0.2) {
            mutate(&mut rng, &[text], 1, &mesh.display().to_string())
        } else {
            text.into_bytes()
        };
        std::fs::write(&file, &bytes).map_err(|e| e.to_string())?;
        if let Some(dump) = std::env::var_os("INSPECT_FUZZ_DUMP") {
            std::fs::write(dump, &bytes).map_err(|e| e.to_string())?;
        }
        match Scenario::load(&file) {
            Ok(s) => plan_one(&s, &mut models, &mut rng).map(|planned| (true, planned)),
            Err(_) => Ok((false, false)),
        }
    });
    eprintln!("{}", tally.summary("planner fuzz"));
    let _ = std::fs::remove_dir_all(&dir);
    tally.assert_clean("planner fuzz");
    if fuzzing::only().is_none() {
        // Most inputs reach the planner, and most of those are planned.
        assert!(
            tally.accepted * 2 > tally.inputs,
            "{}",
            tally.summary("planner fuzz")
        );
        assert!(
            tally.planned * 2 > tally.accepted,
            "{}",
            tally.summary("planner fuzz")
        );
    }
}
