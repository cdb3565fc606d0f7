//! Region fidelity: the working region of a target against a reference sampled on a finer
//! lattice with a far more thorough search ([`region_iou`]), and against every cell of its own
//! lattice decided by the same per-cell test ([`region_iou_exhaustive`]).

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

/// What both measures share: the arm at the sampling tolerances, the vehicle, and the target's
/// side heading and sampling seed.
struct Setup<'a> {
    arm: ArmModel,
    env: ParryVehicle,
    target: &'a crate::target::PlanTarget,
    yaw_rad: f64,
    seed: u64,
}

impl<'a> Setup<'a> {
    fn new(problem: &'a PlanningProblem, model: &Model, target: usize) -> Result<Self, Error> {
        problem.validate()?;
        let arm = ArmModel::new(model, problem)?.with_tolerances(
            SAMPLING_POSITION_TOLERANCE_M,
            SAMPLING_ORIENTATION_TOLERANCE_RAD,
        );
        let env = ParryVehicle::new(&problem.vehicle)?;
        let travel = TravelMap::new(&problem.vehicle, 0.0, TravelDistance::StraightLine);
        let t = problem.targets.get(target).ok_or(Error::NoTargets)?;
        let (_, yaw_rad) = side_of(facing_yaw(problem, t, &travel), travel.principal_axis_rad());
        Ok(Self {
            arm,
            env,
            target: t,
            yaw_rad,
            seed: mix(problem.settings.seed, target as u64, 1),
        })
    }

    /// The working region: the flood fill on the planner's lattice at the working effort.
    fn working(&self, cell_m: f64) -> CellMask {
        self.arm
            .sample_region(
                &self.env,
                self.target,
                self.yaw_rad,
                &Lattice::new(cell_m),
                &SamplingEffort::working(cell_m),
                self.seed,
            )
            .mask
    }
}

/// Region fidelity of the search alone: area IoU of the working region of `target` (the flood
/// fill from its seed cells) against every cell of the same lattice within reach decided by the
/// same per-cell test at the same effort ([`ArmModel::sample_region_exhaustive`]), at the
/// target's side heading. 1 when the flood fill misses no feasible cell and keeps none the
/// exhaustive test rejects. Returns the IoU, the working mask and the exhaustive mask.
pub fn region_iou_exhaustive(
    problem: &PlanningProblem,
    model: &Model,
    target: usize,
) -> Result<(f64, CellMask, CellMask), Error> {
    let setup = Setup::new(problem, model, target)?;
    let cell_m = problem.settings.grid_cell_m;
    let working = setup.working(cell_m);
    let all = setup
        .arm
        .sample_region_exhaustive(
            &setup.env,
            setup.target,
            setup.yaw_rad,
            &Lattice::new(cell_m),
            &SamplingEffort::working(cell_m),
            setup.seed,
        )
        .mask;
    Ok((working.iou_against(&all), working, all))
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
    let setup = Setup::new(problem, model, target)?;
    let cell_m = problem.settings.grid_cell_m;
    let coarse = setup.working(cell_m);
    let k = (refinement | 1) as f64;
    let fine_cell = cell_m / k;
    let reference_arm = match reference {
        Reference::Planner => setup.arm.clone(),
        Reference::Numeric => setup.arm.numeric_only(),
    };
    let fine = reference_arm.sample_region(
        &setup.env,
        setup.target,
        setup.yaw_rad,
        &Lattice::new(fine_cell),
        &SamplingEffort::reference(fine_cell),
        setup.seed ^ 0xF1E2,
    );
    Ok((coarse.iou_against(&fine.mask), coarse, fine.mask))
}
