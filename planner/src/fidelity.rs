//! Region fidelity ([`region_iou`]): the working region of a target against a reference
//! sampled on a finer lattice with a far more thorough search.

use crate::collision::ParryVehicle;
use crate::error::Error;
use crate::ik_sampling::{ArmModel, SamplingEffort};
use crate::plan::{
    SAMPLING_ORIENTATION_TOLERANCE_RAD, SAMPLING_POSITION_TOLERANCE_M, facing_yaw, mix, side_of,
};
use crate::region::{CellMask, Lattice};
use crate::settings::TravelDistance;
use crate::target::PlanningProblem;
use crate::travel::TravelMap;
use robot::Model;

/// Which sampler makes the reference region.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// The planner's own sampler (closed form for a target with a full scanner pose) at the
    /// reference effort: every cell of the finer lattice connected to a seed is decided by a
    /// dense sweep of the arm's self-motion.
    Planner,
    /// The numeric sampler (random restarts and warm-started damped least squares) at the
    /// reference effort: independent of the closed-form solver.
    Numeric,
}

/// Region fidelity: area IoU of the working region of `target` against a reference sampled on a
/// lattice `refinement` times finer (odd) with a much more thorough search by the planner's own
/// sampler ([`Reference::Planner`]). Returns the IoU, the working mask and the reference mask.
pub fn region_iou(
    problem: &PlanningProblem,
    model: &Model,
    target: usize,
    refinement: usize,
) -> Result<(f64, CellMask, CellMask), Error> {
    region_iou_against(problem, model, target, refinement, Reference::Planner)
}

/// [`region_iou`] against a reference made by the sampler `reference`.
pub fn region_iou_against(
    problem: &PlanningProblem,
    model: &Model,
    target: usize,
    refinement: usize,
    reference: Reference,
) -> Result<(f64, CellMask, CellMask), Error> {
    problem.validate()?;
    let s = &problem.settings;
    let arm = ArmModel::new(model, problem)?.with_tolerances(
        SAMPLING_POSITION_TOLERANCE_M,
        SAMPLING_ORIENTATION_TOLERANCE_RAD,
    );
    let env = ParryVehicle::new(&problem.vehicle)?;
    let travel = TravelMap::new(&problem.vehicle, 0.0, TravelDistance::StraightLine);
    let t = problem.targets.get(target).ok_or(Error::NoTargets)?;
    let (_, yaw) = side_of(facing_yaw(problem, t, &travel), travel.principal_axis_rad());
    let seed = mix(s.seed, target as u64, 1);
    let coarse = arm.sample_region(
        &env,
        t,
        yaw,
        &Lattice::new(s.grid_cell_m),
        &SamplingEffort::working(s.grid_cell_m),
        seed,
    );
    let k = (refinement | 1) as f64;
    let fine_cell = s.grid_cell_m / k;
    let reference_arm = match reference {
        Reference::Planner => arm,
        Reference::Numeric => arm.numeric_only(),
    };
    let fine = reference_arm.sample_region(
        &env,
        t,
        yaw,
        &Lattice::new(fine_cell),
        &SamplingEffort::reference(fine_cell),
        seed ^ 0xF1E2,
    );
    Ok((coarse.mask.iou_against(&fine.mask), coarse.mask, fine.mask))
}
