//! Robot-vehicle contacts as the trial's ground truth scores them: per tick, per body, per phase,
//! and as episodes (runs of consecutive ticks in contact).

use super::TrialPhase;
use serde::Serialize;
use sim::VehicleContact;
use std::collections::BTreeMap;

/// Episodes kept in a [`ContactReport`]; later ones are only counted in its totals.
pub const MAX_CONTACT_EPISODES: usize = 200;

/// Robot-vehicle contacts.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ContactReport {
    /// Ticks with at least one robot-vehicle contact.
    pub ticks: usize,
    /// Simulated time of the first, s.
    pub first_t_s: Option<f64>,
    /// Robot body of the first contact.
    pub first_body: Option<String>,
    /// Vehicle shape (index into the scenario's vehicle body) of the first contact.
    pub first_vehicle_shape: Option<usize>,
    /// World point of the first contact, m.
    pub first_point_m: Option<[f64; 3]>,
    /// Stance (1-based, `n + 1` = end pose) of the first contact.
    pub first_stance: Option<usize>,
    /// Largest penetration seen, m.
    pub max_penetration_m: f64,
    /// Ticks in contact per robot body (a tick counts once for each body touching the car).
    pub ticks_by_body: BTreeMap<String, usize>,
    /// Ticks in contact per trial phase (`walking`, `standing`, `reaching`).
    pub ticks_by_phase: BTreeMap<&'static str, usize>,
    /// The contact episodes, the first [`MAX_CONTACT_EPISODES`].
    pub episodes: Vec<ContactEpisode>,
    /// Whether the last tick continued a recorded episode.
    #[serde(skip)]
    episode_open: bool,
}

/// A run of consecutive ticks with robot-vehicle contact.
#[derive(Clone, Debug, Serialize)]
pub struct ContactEpisode {
    /// Simulated time of its first tick, s.
    pub start_t_s: f64,
    /// Simulated time of its last tick, s.
    pub end_t_s: f64,
    /// Stance being walked to or served (1-based, `n + 1` = end pose).
    pub stance: usize,
    /// Trial phase at its start.
    pub phase: TrialPhase,
    /// Robot bodies that touched the car during it (sorted).
    pub bodies: Vec<String>,
    /// Base pose `[x, y, yaw]` at its start.
    pub base_at_start: [f64; 3],
    /// World point of the deepest contact, m.
    pub deepest_point_m: [f64; 3],
    /// Its deepest penetration, m.
    pub max_penetration_m: f64,
}

/// Where the robot was when a tick's contacts happened.
pub(crate) struct ContactContext {
    pub t_s: f64,
    pub stance: usize,
    pub phase: TrialPhase,
    pub base: [f64; 3],
}

impl ContactReport {
    /// Counts one physics tick's contacts.
    pub(crate) fn record(&mut self, at: &ContactContext, contacts: &[VehicleContact]) {
        let Some(deepest) = contacts
            .iter()
            .max_by(|a, b| a.penetration_m.total_cmp(&b.penetration_m))
        else {
            self.episode_open = false;
            return;
        };
        self.ticks += 1;
        let point = [
            deepest.point_in_world.x,
            deepest.point_in_world.y,
            deepest.point_in_world.z,
        ];
        if self.first_t_s.is_none() {
            let c = &contacts[0];
            self.first_t_s = Some(at.t_s);
            self.first_body = Some(c.body_name.clone());
            self.first_vehicle_shape = Some(c.vehicle_shape);
            self.first_point_m = Some([c.point_in_world.x, c.point_in_world.y, c.point_in_world.z]);
            self.first_stance = Some(at.stance);
        }
        self.max_penetration_m = self.max_penetration_m.max(deepest.penetration_m);
        let mut bodies: Vec<&str> = contacts.iter().map(|c| c.body_name.as_str()).collect();
        bodies.sort_unstable();
        bodies.dedup();
        for b in &bodies {
            *self.ticks_by_body.entry(b.to_string()).or_default() += 1;
        }
        *self.ticks_by_phase.entry(at.phase.name()).or_default() += 1;
        if !self.episode_open && self.episodes.len() < MAX_CONTACT_EPISODES {
            self.episode_open = true;
            self.episodes.push(ContactEpisode {
                start_t_s: at.t_s,
                end_t_s: at.t_s,
                stance: at.stance,
                phase: at.phase,
                bodies: Vec::new(),
                base_at_start: at.base,
                deepest_point_m: point,
                max_penetration_m: deepest.penetration_m,
            });
        }
        if self.episode_open {
            let e = self.episodes.last_mut().expect("an episode is open");
            e.end_t_s = at.t_s;
            for b in bodies {
                if !e.bodies.iter().any(|x| x == b) {
                    e.bodies.push(b.to_string());
                    e.bodies.sort_unstable();
                }
            }
            if deepest.penetration_m > e.max_penetration_m {
                e.max_penetration_m = deepest.penetration_m;
                e.deepest_point_m = point;
            }
        }
    }
}
