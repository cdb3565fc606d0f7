//! Fuzz harness over `Scenario::load` and the settings validation: the shipped scenarios mutated
//! structurally (numbers replaced by nan, inf and extremes or scaled by 10^-12..10^12, sections
//! dropped or duplicated, bytes flipped, files truncated, lines deleted, doubled or swapped,
//! hostile keys and strings inserted, the body given as a fuzzed OBJ or STL mesh). Every input
//! must be accepted or refused within the time and memory budget, without a panic; a refused one
//! with located, short messages; an accepted one with settings in range, a planning problem the
//! planner's own checks accept and a lossless round trip through TOML.
//!
//! CI runs 2,000 inputs; `INSPECT_FUZZ_INPUTS=100000 cargo test --release --test fuzz_scenario
//! -- --nocapture` runs 100,000 (`scenarios/README.md`, "Fuzzing").

mod fuzzing;

use fuzzing::{Tally, base_seed, inputs, mutate, rng_for, scratch, sources, write_mesh};
use scenario::{Scenario, ScenarioErrors};
use std::time::Duration;

#[global_allocator]
static ALLOCATOR: fuzzing::CountingAllocator = fuzzing::CountingAllocator;

/// Inputs in CI.
const CI_INPUTS: usize = 2_000;
/// Most CPU time a load may take, s.
const TIME_BUDGET: Duration = Duration::from_secs(2);
/// Most memory a load may hold at once, bytes.
const MEMORY_BUDGET: usize = 512 << 20;

/// Longest run of digits a message may print (a 1e308 printed in full has 309).
const MAX_DIGIT_RUN: usize = 40;

fn check_refusal(text: &[u8], errors: &ScenarioErrors) -> Result<(), String> {
    if errors.diagnostics.is_empty() {
        return Err("refused without a diagnostic".into());
    }
    let lines = String::from_utf8_lossy(text).lines().count().max(1) + 1;
    for d in &errors.diagnostics {
        if d.line < 1 || d.line > lines || d.column < 1 {
            return Err(format!("diagnostic outside the file ({lines} lines): {d}"));
        }
        if d.message.trim().is_empty() || d.message.len() > 1000 {
            return Err(format!("empty or overlong message: {d}"));
        }
        let mut run = 0;
        for c in d.message.chars() {
            run = if c.is_ascii_digit() { run + 1 } else { 0 };
            if run > MAX_DIGIT_RUN {
                return Err(format!("a number printed in full: {d}"));
            }
        }
    }
    Ok(())
}

fn check_accepted(s: &Scenario, dir: &std::path::Path) -> Result<(), String> {
    if let Some(p) = s.planner.validate().first() {
        return Err(format!("accepted with planner.{} {}", p.0, p.1));
    }
    if let Some(p) = s.controller.validate().first() {
        return Err(format!("accepted with controller.{} {}", p.0, p.1));
    }
    if let Some(p) = s.sensors.validate().first() {
        return Err(format!("accepted with sensors.{} {}", p.0, p.1));
    }
    let problem = scenario::planning::planning_problem(s);
    problem
        .validate()
        .map_err(|e| format!("accepted, but the planner refuses it: {e}"))?;
    planner::budget::check(
        &problem.settings,
        problem.targets.len(),
        planner::budget::NOMINAL_REACH_M,
    )
    .map_err(|e| format!("accepted over the sampling budget: {e}"))?;
    let text = s.to_toml_string();
    let again = Scenario::parse_str(&text, "roundtrip.toml", dir)
        .map_err(|e| format!("its round trip is refused: {e}"))?;
    if &again != s {
        return Err("its round trip differs".into());
    }
    Ok(())
}

#[test]
fn mutated_scenarios_are_accepted_or_refused_with_located_messages() {
    let sources = sources();
    let dir = scratch("scenario");
    let seed = base_seed();
    let file = dir.join("fuzz.toml");
    let tally = Tally::run(inputs(CI_INPUTS), TIME_BUDGET, MEMORY_BUDGET, |k| {
        let mut rng = rng_for(seed, k);
        let mesh = write_mesh(&mut rng, &dir);
        let bytes = mutate(&mut rng, &sources, 4, &mesh.display().to_string());
        std::fs::write(&file, &bytes).map_err(|e| e.to_string())?;
        if let Some(dump) = std::env::var_os("INSPECT_FUZZ_DUMP") {
            std::fs::write(dump, &bytes).map_err(|e| e.to_string())?;
        }
        match Scenario::load(&file) {
            Ok(s) => check_accepted(&s, &dir).map(|()| (true, false)),
            Err(errors) => {
                if std::env::var_os("INSPECT_FUZZ_VERBOSE").is_some() {
                    eprintln!("{k}: {}", errors.diagnostics[0]);
                }
                check_refusal(&bytes, &errors).map(|()| (false, false))
            }
        }
    });
    eprintln!("{}", tally.summary("scenario fuzz"));
    let _ = std::fs::remove_dir_all(&dir);
    tally.assert_clean("scenario fuzz");
    if fuzzing::only().is_none() {
        // The mutator is neither vacuous nor always fatal.
        assert!(
            tally.accepted * 20 > tally.inputs,
            "{}",
            tally.summary("scenario fuzz")
        );
        assert!(
            tally.accepted * 10 < tally.inputs * 9,
            "{}",
            tally.summary("scenario fuzz")
        );
    }
}
