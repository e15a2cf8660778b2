//! What an episode draws once at its reset (target, randomised vehicle and water, current,
//! payload, sensor errors), kept in the lane as [`EpisodeDraws`], the start of an episode
//! ([`start_episode`]) and the observation row built from a lane.

use crate::layout::Lane;
use crate::model::Conditions;
use crate::objectives;
use crate::observation::{Measured, Scales};
use crate::params::{ObservationMode, Params, Preference, Vehicle};
use crate::rng::{self, Stream};
use crate::sensors::{self, Biases, Readings, Truth};

/// The per-episode draws of one environment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct EpisodeDraws {
    /// Target depth (m).
    pub target_depth: f64,
    /// The vehicle and the water of this episode (`released_mass` is 0: it is a function of
    /// time, set during the step).
    pub conditions: Conditions,
    /// Factor on every sensor error.
    pub noise_scale: f64,
    /// Payload released during the episode (kg; 0: none) and when (s).
    pub payload_mass: f64,
    pub payload_time: f64,
    pub biases: Biases,
}

impl EpisodeDraws {
    /// A fresh episode's draws, in a fixed order (target, randomisation, current, payload,
    /// sensor biases): the order is part of the seed's meaning, so it never changes.
    pub fn draw(p: &Params, rng: &mut Stream) -> Self {
        let mut d = EpisodeDraws {
            target_depth: match p.episode.target_depth_range {
                Some(range) => rng::uniform_in(rng, range),
                None => p.episode.target_depth,
            },
            ..EpisodeDraws::default()
        };
        let drag_coefficient = match p.vehicle {
            Vehicle::Auv => p.hydrodynamics.drag_coefficient,
            Vehicle::Buoy => p.buoy.drag_coefficient,
        };
        let c = &mut d.conditions;
        let r = &p.randomization;
        if r.enabled {
            c.drag_coefficient = drag_coefficient * rng::uniform_in(rng, r.drag_scale);
            c.cg_z = rng::uniform_in(rng, r.cg_z);
            c.trim_mass = p.mass.trim_mass + rng::uniform_in(rng, r.trim_mass);
            c.water_density = rng::uniform_in(rng, r.water_density);
            d.noise_scale = rng::uniform_in(rng, r.noise_scale);
        } else {
            c.drag_coefficient = drag_coefficient;
            c.cg_z = p.mass.cg_z;
            c.trim_mass = p.mass.trim_mass;
            c.water_density = p.water.density;
            d.noise_scale = 1.0;
        }
        let current = &p.water.current;
        if current.enabled {
            c.current_amplitude = rng::uniform_in(rng, current.amplitude);
            c.current_omega = 2.0 * std::f64::consts::PI / rng::uniform_in(rng, current.period);
            c.current_phase = 2.0 * std::f64::consts::PI * rng::uniform(rng);
        }
        let pl = &p.water.payload;
        if pl.enabled {
            d.payload_mass = rng::uniform_in(rng, pl.mass);
            d.payload_time = rng::uniform_in(rng, pl.release_time);
        }
        d.biases = sensors::draw_biases(rng, &p.sensors, d.noise_scale);
        d
    }

    /// The draws kept in a lane.
    #[inline(always)]
    pub fn of(l: &Lane) -> Self {
        EpisodeDraws {
            target_depth: l.target_depth,
            conditions: Conditions {
                drag_coefficient: l.drag_coefficient,
                cg_z: l.cg_z,
                trim_mass: l.trim_mass,
                water_density: l.water_density,
                current_amplitude: l.current_amplitude,
                current_omega: l.current_omega,
                current_phase: l.current_phase,
                released_mass: 0.0,
            },
            noise_scale: l.noise_scale,
            payload_mass: l.payload_mass,
            payload_time: l.payload_time,
            biases: Biases {
                depth: l.bias_depth,
                heave_velocity: l.bias_heave_velocity,
                pitch: l.bias_pitch,
                pitch_rate: l.bias_pitch_rate,
                ballast_scale: [l.ballast_scale1, l.ballast_scale2],
                pump_flow: [l.flow_bias1, l.flow_bias2],
            },
        }
    }

    /// Keep the draws in a lane.
    pub fn store(&self, l: &mut Lane) {
        let c = &self.conditions;
        l.target_depth = self.target_depth;
        l.drag_coefficient = c.drag_coefficient;
        l.cg_z = c.cg_z;
        l.trim_mass = c.trim_mass;
        l.water_density = c.water_density;
        l.current_amplitude = c.current_amplitude;
        l.current_omega = c.current_omega;
        l.current_phase = c.current_phase;
        l.noise_scale = self.noise_scale;
        l.payload_mass = self.payload_mass;
        l.payload_time = self.payload_time;
        let b = &self.biases;
        l.bias_depth = b.depth;
        l.bias_heave_velocity = b.heave_velocity;
        l.bias_pitch = b.pitch;
        l.bias_pitch_rate = b.pitch_rate;
        [l.ballast_scale1, l.ballast_scale2] = b.ballast_scale;
        [l.flow_bias1, l.flow_bias2] = b.pump_flow;
    }

    /// The payload mass released by time `t` (kg).
    #[inline(always)]
    pub fn released_mass(payload_mass: f64, payload_time: f64, t: f64) -> f64 {
        if payload_mass > 0.0 && t >= payload_time {
            payload_mass
        } else {
            0.0
        }
    }
}

/// A fresh lane: at rest, level, neutrally ballasted, pumps off with the valves set for
/// neither direction, and the episode's draws; at the surface, or at a depth drawn from
/// `episode.start_depth_range` after every other draw (so that the option leaves the meaning of
/// the other draws of a seed as it was).
pub(crate) fn fresh_lane(p: &Params, rng: &mut Stream) -> Lane {
    let mut lane = Lane::default();
    EpisodeDraws::draw(p, rng).store(&mut lane);
    if let Some(range) = p.episode.start_depth_range {
        lane.depth = rng::uniform_in(rng, range);
    }
    // The objective weights last, and drawn only when preference-conditioned, so that the
    // other draws of a seed keep their meaning.
    let weights = match p.reward.preference {
        Preference::Fixed => p.reward.weights,
        Preference::Simplex => objectives::draw_simplex(rng),
        Preference::DepthEnergy => objectives::draw_depth_energy(rng),
    };
    lane.set_weights(&weights);
    lane
}

/// A new episode for one environment, as a reset starts it: a [`fresh_lane`] (with the goal's
/// target depth and objective weights, where given, instead of its own), its first sensor
/// readings at rest and its first observation row. Used by `BatchEnv::reset_to` and by the step
/// kernel's autoreset, so both give the same bits.
pub(crate) fn start_episode(p: &Params, scales: &Scales, rng: &mut Stream, goal: Goal, row: &mut [f32]) -> Lane {
    let mut lane = fresh_lane(p, rng);
    if let Some(z) = goal.target_depth {
        lane.target_depth = z;
    }
    if let Some(w) = goal.weights {
        lane.set_weights(&w);
    }
    let draws = EpisodeDraws::of(&lane);
    let truth = Truth {
        depth: lane.depth,
        ..Truth::default()
    };
    let readings = sensors::read(rng, &p.sensors, draws.noise_scale, &draws.biases, &truth);
    note_readings(p, &mut lane, &readings, false);
    let mut m = measured(p, &lane, &readings);
    if let Some(e) = crate::estimator::in_use(p) {
        // The LQG's first step of an episode: the prior is the measurement itself.
        let post = e.correct(None, &e.measurement(scales, &m));
        lane.set_estimate(&post);
        m.estimate = post;
    }
    scales.scale_into(&m, row);
    lane
}

/// What a reset may set for one environment's new episode instead of drawing it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Goal {
    /// Target depth (m).
    pub target_depth: Option<f64>,
    /// Objective weights.
    pub weights: Option<[f64; objectives::COUNT]>,
}

/// What the observation shows: the readings (sensor mode) or the lane's true state (state mode).
#[inline(always)]
pub(crate) fn observed(p: &Params, lane: &Lane, readings: &Readings) -> Readings {
    match p.observation.mode {
        ObservationMode::Sensors => *readings,
        ObservationMode::State => Readings {
            depth: lane.depth,
            heave_velocity: lane.heave_velocity,
            pitch: lane.pitch,
            pitch_rate: lane.pitch_rate,
            ballast: [lane.ballast1, lane.ballast2],
            pump_flow: [lane.flow1, lane.flow2],
        },
    }
}

/// What the observation row shows: the readings (sensor mode) or the lane's true state (state
/// mode), with the lane's last action, depth-error integral, weights and Kalman estimate.
#[inline(always)]
pub(crate) fn measured(p: &Params, lane: &Lane, readings: &Readings) -> Measured {
    let readings = observed(p, lane, readings);
    Measured {
        depth_error: readings.depth - lane.target_depth,
        readings,
        last_command: [lane.last_command1, lane.last_command2],
        depth_error_integral: lane.depth_error_integral,
        weights: objectives::observed_weights(&lane.weights()),
        estimate: lane.estimate(),
    }
}

/// After a step's readings: the ballast loop's readings and the depth-error integral, which
/// accumulates the observed error over the control period while it is within the band (so the
/// dive does not wind it up) and is clamped to the limit.
#[inline(always)]
pub(crate) fn note_readings(p: &Params, lane: &mut Lane, readings: &Readings, integrate: bool) {
    [lane.measured_ballast1, lane.measured_ballast2] = readings.ballast;
    if integrate {
        let o = &p.observation;
        let e = observed(p, lane, readings).depth - lane.target_depth;
        if e.abs() < o.integral_band {
            let i = lane.depth_error_integral + e * p.timing.control_period;
            lane.depth_error_integral = i.clamp(-o.integral_limit, o.integral_limit);
        }
    }
}
