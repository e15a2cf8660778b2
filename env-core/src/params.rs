//! The parameter tree (the defaults of docs/model.md), its JSON form and its validation.
//!
//! A parameter file is a JSON object with any subset of the tree: what it leaves out keeps the
//! default of the vehicle it describes (`"vehicle": "auv"` or `"buoy"`). Unknown fields are
//! rejected, and every value is checked; errors name the field, the value and the rule.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Which plant the parameters describe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Vehicle {
    /// The 3 m AUV with two VBS (docs/model.md sections 1-7).
    Auv,
    /// The stand-alone VBS in heave (docs/model.md section 8), one pump.
    Buoy,
}

/// Source of the added-mass derivatives (docs/model.md section 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HydroPreset {
    /// The paper's primed values made dimensional (the default).
    Paper,
    /// Slender-body strip theory of the hull for the added masses; U-terms keep the primed values.
    Strip,
}

/// What the observation is built from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservationMode {
    /// The sensor readings (noise, bias, quantisation): what the vehicle measures.
    Sensors,
    /// The true state (privileged information).
    State,
}

/// What the agent's action commands (docs/model.md section 12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionMode {
    /// One pump command per tank in [-1, 1] of the maximum flow (positive floods).
    Flow,
    /// One ballast set-point per tank in [-1, 1] of the tank capacity, tracked by the ballast
    /// loop (`action.ballast_deadband`, `action.ballast_gain`) on the measured ballast.
    Ballast,
    /// Two set-points in [-1, 1] of the capacity: heave h (both tanks) and trim t (their
    /// difference): tank 1 tracks clip(h + t), tank 2 clip(h - t). The AUV only.
    HeaveTrim,
    /// One residual per pump, added to the tuned LQG's command (run beside the step from the
    /// parameters' `estimator`): the pump command is clip(c_LQG + residual_scale a). A zero
    /// action is the LQG. The AUV only.
    Residual,
}

/// The action and, for the set-point modes, the ballast loop that turns it into pump commands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Action {
    pub mode: ActionMode,
    /// Ballast error (kg) within which the loop leaves the pump off, so that it does not chase
    /// the ballast sensor's noise.
    pub ballast_deadband: f64,
    /// Fraction of the ballast error the loop asks the pump to move in one control period
    /// (1: all of it, at up to the maximum flow).
    pub ballast_gain: f64,
    /// Power shaping of the set-point actions: each action entry a becomes sign(a) |a|^p
    /// before it sets a ballast target (1: linear). With p = 3 the set-points are fine near
    /// neutral, where the vehicle hovers, and still reach the whole tank at |a| = 1. Flow mode
    /// takes no shaping and refuses any p but 1.
    #[serde(default = "default_setpoint_exponent")]
    pub setpoint_exponent: u32,
    /// Weight w of each new action in the command in effect, an exponential smoothing in
    /// action units: c(t) = c(t-1) + w (clip(a(t)) - c(t-1)), from c = 0 at a reset. 1 (the
    /// default) applies each action as given, bit for bit. In every mode; the observation's
    /// `last_command` entries are c, so the filter's state is observed. A ballast controller's
    /// command prefilter: a policy whose action swings from step to step (a period-2 cycle) no
    /// longer drives its set-points across the dead band on every step.
    #[serde(default = "default_command_weight")]
    pub command_weight: f64,
    /// In the residual mode, the pump command the action's full range adds to the LQG's
    /// (in [-1, 1] of the maximum flow per unit of action).
    #[serde(default = "default_residual_scale")]
    pub residual_scale: f64,
}

fn default_residual_scale() -> f64 {
    1.0
}

fn default_setpoint_exponent() -> u32 {
    1
}

fn default_command_weight() -> f64 {
    1.0
}

/// The largest `action.setpoint_exponent` accepted.
pub const MAX_SETPOINT_EXPONENT: u32 = 5;

impl Default for Action {
    fn default() -> Self {
        Action {
            mode: ActionMode::Flow,
            ballast_deadband: 0.03,
            ballast_gain: 1.0,
            setpoint_exponent: 1,
            command_weight: 1.0,
            residual_scale: 1.0,
        }
    }
}

/// Myring hull profile (docs/model.md section 1). Lengths in m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hull {
    pub length: f64,
    pub max_diameter: f64,
    pub nose_length: f64,
    pub mid_length: f64,
    pub tail_length: f64,
    pub nose_exponent: f64,
    pub tail_exponent: f64,
}

/// Mass properties beyond the neutral mass rho0 V0 (docs/model.md section 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassProperties {
    /// Centre of gravity, body x (m, forward positive).
    pub cg_x: f64,
    /// Centre of gravity, body z (m, down positive): the righting arm.
    pub cg_z: f64,
    /// Centre of buoyancy, body x (m).
    pub cb_x: f64,
    /// Centre of buoyancy, body z (m).
    pub cb_z: f64,
    /// Extra mass at the body origin (kg; positive heavier): a trim error in weight only, with no
    /// moment (`trim_moment` is the separate moment).
    pub trim_mass: f64,
    /// Constant trim moment about y (N m; positive nose-up).
    pub trim_moment: f64,
}

/// Hydrodynamic derivatives (docs/model.md section 3), primed (non-dimensional) values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hydrodynamics {
    pub preset: HydroPreset,
    pub z_qdot: f64,
    pub z_wdot: f64,
    pub z_q: f64,
    pub z_w: f64,
    pub m_qdot: f64,
    pub m_wdot: f64,
    pub m_q: f64,
    pub m_w: f64,
    /// Cross-flow drag coefficient of the hull.
    pub drag_coefficient: f64,
    /// Surge speed U (m/s), a constant; 0 is hovering with the propeller off.
    pub surge_speed: f64,
    /// Intervals of the tabulated diameter moments behind the drag integrals of a hull outside
    /// the closed-form family (see `hull::drag`); doubling it changes the drag by far less than
    /// 1e-4.
    pub drag_table_intervals: usize,
}

/// Ballast tanks and pumps (docs/model.md section 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vbs {
    /// Ballast range either side of neutral, per tank (kg): m_i in [-cap, cap].
    pub tank_capacity: f64,
    /// Body x of the forward tank's distance L1 (m): the tank sits at x = +L1.
    pub forward_tank_arm: f64,
    /// Distance L2 of the aft tank (m): the tank sits at x = -L2.
    pub aft_tank_arm: f64,
    /// Maximum pump flow (kg/s).
    pub max_flow: f64,
    /// Valve switching time (s), during which the pump gives no flow.
    pub valve_delay: f64,
    /// Time for the flow to slew from zero to max_flow (s).
    pub slew_time: f64,
    /// Rated gauge pressure of the pump (Pa).
    pub rated_pressure: f64,
    /// Knee k of the expelling pressure limit, in [0, 1).
    pub pressure_knee: f64,
    /// Electrical power at full flow against no head (W).
    pub idle_power: f64,
    /// Hydraulic efficiency eta of the pump, in (0, 1].
    pub efficiency: f64,
}

/// One sensor's error model (docs/model.md section 6), in the quantity's SI unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorError {
    /// White noise, one sigma.
    pub noise: f64,
    /// Per-episode bias, one sigma (for ballast: the relative scale error).
    pub bias: f64,
    /// Quantisation step; 0 for none.
    pub quantum: f64,
}

/// The vehicle's sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// Master switch: false gives exact readings.
    pub enabled: bool,
    pub depth: SensorError,
    pub heave_velocity: SensorError,
    pub pitch: SensorError,
    pub pitch_rate: SensorError,
    /// `bias` is the relative scale error of the integrated flow sensor.
    pub ballast: SensorError,
    /// `noise` is in kg/s.
    pub pump_flow: SensorError,
}

/// Density layer rho(z) = rho0 + density_jump tanh((z - center_depth)/thickness).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pycnocline {
    pub enabled: bool,
    pub density_jump: f64,
    pub center_depth: f64,
    pub thickness: f64,
}

/// Vertical current (internal wave) w_c = a sin(2 pi t / T + phase), positive down;
/// a and T drawn per episode from the ranges, the phase uniform in [0, 2 pi).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Current {
    pub enabled: bool,
    pub amplitude: [f64; 2],
    pub period: [f64; 2],
}

/// Payload release: at a time drawn per episode the mass drops by a drawn amount.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    pub enabled: bool,
    /// Released mass range (kg).
    pub mass: [f64; 2],
    /// Release time range (s from the episode start).
    pub release_time: [f64; 2],
}

/// Water and disturbances (docs/model.md section 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Water {
    /// Reference density rho0 (kg/m^3); the vehicle is neutral in it.
    pub density: f64,
    pub gravity: f64,
    pub pycnocline: Pycnocline,
    /// Hull compressibility kappa (1/Pa): V(z) = V0 (1 - kappa p(z)); 0 for a rigid hull.
    pub hull_compressibility: f64,
    pub current: Current,
    pub payload: Payload,
}

/// Per-episode domain randomisation: each quantity drawn uniformly from its [low, high].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Randomization {
    pub enabled: bool,
    /// Factor on the drag coefficient.
    pub drag_scale: [f64; 2],
    /// Centre of gravity z (m).
    pub cg_z: [f64; 2],
    /// Trim mass offset (kg), added to `mass.trim_mass`.
    pub trim_mass: [f64; 2],
    /// Water density (kg/m^3); the vehicle keeps its nominal mass.
    pub water_density: [f64; 2],
    /// Factor on every sensor noise and bias.
    pub noise_scale: [f64; 2],
}

/// Integration and control timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Control period (s): one env step.
    pub control_period: f64,
    /// RK4 physics step (s); must divide the control period.
    pub physics_step: f64,
}

/// Episode definition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Episode {
    /// Target depth (m) when no range is given.
    pub target_depth: f64,
    /// Optional [low, high] target range (m), drawn per episode.
    pub target_depth_range: Option<[f64; 2]>,
    /// Optional [low, high] range (m) of the depth an episode starts at, drawn per episode
    /// (`None`: at the surface). Exploring starts for learning: an agent sees the hover from
    /// its first episodes instead of only after it has learned to dive.
    #[serde(default)]
    pub start_depth_range: Option<[f64; 2]>,
    /// Truncation time (s).
    pub max_time: f64,
    /// Seabed or crush depth (m): the episode terminates there.
    pub crush_depth: f64,
    /// Largest pitch magnitude (rad): beyond it the episode terminates like a crash.
    #[serde(default = "default_pitch_limit")]
    pub pitch_limit: f64,
}

fn default_pitch_limit() -> f64 {
    30.0_f64.to_radians()
}

/// The reward: a vector of the benchmark's objectives and its weighted sum (docs/model.md
/// section 12, [`crate::objectives`]). Each step costs, per objective, in SI units:
/// - `arrival_time`: the control period T while the vehicle has not yet been within
///   `arrival_band` of the target (s);
/// - `hover_error`: from that first arrival on, min(e^2, arrival_band^2) T (m^2 s);
/// - `energy`: the step's pump energy (J);
///
/// and, on the step that terminates the episode, each objective's termination cost
/// ([`Params::termination_costs`]). The vector reward is minus each cost over its scale; the
/// scalar reward is the weighted sum of the vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reward {
    /// The vehicle has arrived once its true depth is within this distance of the target (m):
    /// the hover error counts from that step on, the arrival time until it.
    pub arrival_band: f64,
    /// Arrival time (s) that costs one unit of reward.
    pub time_scale: f64,
    /// Hover squared error (m^2 s) that costs one unit.
    pub hover_scale: f64,
    /// Pump energy (J) that costs one unit.
    pub energy_scale: f64,
    /// Weights of the objectives in the scalar reward, in [`crate::objectives::NAMES`] order
    /// (with `preference = "simplex"`, the per-episode draw replaces them).
    pub weights: [f64; crate::objectives::COUNT],
    /// `"fixed"`: every episode uses `weights`; `"simplex"` and `"depth_energy"`: each episode
    /// draws its weights ([`Preference`]) or takes them from the reset, and the observation
    /// shows them.
    #[serde(default)]
    pub preference: Preference,
    /// Cost of the step that terminates the episode (seabed, crush depth, pitch limit, a
    /// non-finite state), per objective in its SI unit. `null` (the default): (steps in the
    /// horizon + 1) times each objective's largest per-step cost, so that in every objective no
    /// terminated episode does as well as any that survives.
    #[serde(default)]
    pub termination_cost: Option<[f64; crate::objectives::COUNT]>,
}

/// How an episode's objective weights are chosen (`reward.preference`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preference {
    /// `reward.weights` in every episode; not observed.
    #[default]
    Fixed,
    /// Drawn per episode uniformly on the simplex (times the number of objectives), or given
    /// by the reset; observed (preference-conditioned policies).
    Simplex,
    /// Drawn per episode on the line where the arrival time and the hover error weigh alike,
    /// traded against the energy: (3a/2, 3a/2, 3 - 3a), a uniform in [1/3, 1] (a = 2/3 is the
    /// default weights); or given by the reset; observed. Weighing the two depth objectives
    /// alike keeps the step cost continuous at the band's edge, so that arriving pays at every
    /// draw (with a smaller arrival-time weight, staying out of the band can be cheaper).
    DepthEnergy,
}

/// Observation scaling: each quantity is divided by its scale and clipped to [-1, 1].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Observation {
    pub mode: ObservationMode,
    pub depth_error_scale: f64,
    pub depth_scale: f64,
    pub heave_velocity_scale: f64,
    pub pitch_scale: f64,
    pub pitch_rate_scale: f64,
    /// Fine depth-error scale (m): the `depth_error_fine` entry is tanh(e / scale).
    #[serde(default = "default_depth_error_fine_scale")]
    pub depth_error_fine_scale: f64,
    /// Fine heave-velocity scale (m/s): `heave_velocity_fine` is tanh(w / scale).
    #[serde(default = "default_heave_velocity_fine_scale")]
    pub heave_velocity_fine_scale: f64,
    /// The depth-error integral accumulates e dt only while |e| < this band (m), so the dive
    /// does not wind it up.
    #[serde(default = "default_integral_band")]
    pub integral_band: f64,
    /// The integral is clamped to +-this (m s) and observed divided by it.
    #[serde(default = "default_integral_limit")]
    pub integral_limit: f64,
    /// Append the Kalman estimate of the tuned LQG (the parameters' `estimator`) to the
    /// observation: the information state of the classical controller.
    #[serde(default)]
    pub estimate: bool,
}

fn default_depth_error_fine_scale() -> f64 {
    1.0
}
fn default_heave_velocity_fine_scale() -> f64 {
    0.05
}
fn default_integral_band() -> f64 {
    3.0
}
fn default_integral_limit() -> f64 {
    100.0
}

/// The stand-alone VBS (docs/model.md section 8, Table 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Buoy {
    /// Neutral mass (kg).
    pub mass: f64,
    /// Heave added mass (kg).
    pub added_mass: f64,
    pub drag_coefficient: f64,
    /// Projected area A_p (m^2).
    pub projected_area: f64,
}

/// The whole parameter tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    pub vehicle: Vehicle,
    pub hull: Hull,
    pub mass: MassProperties,
    pub hydrodynamics: Hydrodynamics,
    pub vbs: Vbs,
    pub sensors: Sensors,
    pub water: Water,
    pub randomization: Randomization,
    pub timing: Timing,
    pub episode: Episode,
    pub reward: Reward,
    pub observation: Observation,
    #[serde(default)]
    pub action: Action,
    pub buoy: Buoy,
    /// The tuned LQG's design, for the residual action mode and the estimate observation
    /// ([`crate::estimator`]; the bindings fill it in). `null`: neither.
    #[serde(default)]
    pub estimator: Option<crate::estimator::Estimator>,
}

impl Default for Params {
    fn default() -> Self {
        Params::auv()
    }
}

impl Params {
    /// the defaults of docs/model.md for the AUV with two VBS.
    pub fn auv() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Params {
            vehicle: Vehicle::Auv,
            hull: Hull {
                length: 3.0,
                max_diameter: 0.35,
                nose_length: 0.6,
                mid_length: 1.6,
                tail_length: 0.8,
                nose_exponent: 2.0,
                tail_exponent: 2.0,
            },
            mass: MassProperties {
                cg_x: 0.0,
                cg_z: 0.015,
                cb_x: 0.0,
                cb_z: 0.0,
                trim_mass: 0.0,
                trim_moment: 0.0,
            },
            hydrodynamics: Hydrodynamics {
                preset: HydroPreset::Paper,
                z_qdot: -0.00253,
                z_wdot: -0.0934,
                z_q: -0.0701,
                z_w: -0.7844,
                m_qdot: -0.00625,
                m_wdot: -0.00253,
                m_q: -0.0153,
                m_w: 0.0512,
                drag_coefficient: 0.8,
                surge_speed: 0.0,
                drag_table_intervals: 512,
            },
            vbs: Vbs {
                tank_capacity: 2.5,
                forward_tank_arm: 1.0,
                aft_tank_arm: 1.0,
                max_flow: 5.0 / 60.0,
                valve_delay: 0.5,
                slew_time: 0.5,
                rated_pressure: 6.5e5,
                pressure_knee: 0.9,
                idle_power: 10.0,
                efficiency: 0.5,
            },
            sensors: Sensors {
                enabled: true,
                depth: SensorError {
                    noise: 0.02,
                    bias: 0.05,
                    quantum: 0.01,
                },
                heave_velocity: SensorError {
                    noise: 0.005,
                    bias: 0.0,
                    quantum: 0.0,
                },
                pitch: SensorError {
                    noise: 0.2 * deg,
                    bias: 0.1 * deg,
                    quantum: 0.0,
                },
                pitch_rate: SensorError {
                    noise: 0.002,
                    bias: 0.0005,
                    quantum: 0.0,
                },
                ballast: SensorError {
                    noise: 0.01,
                    bias: 0.02,
                    quantum: 0.0,
                },
                pump_flow: SensorError {
                    noise: 0.02 * 5.0 / 60.0,
                    bias: 0.0,
                    quantum: 0.0,
                },
            },
            water: Water {
                density: 1025.0,
                gravity: 9.81,
                pycnocline: Pycnocline {
                    enabled: false,
                    density_jump: 1.5,
                    center_depth: 40.0,
                    thickness: 10.0,
                },
                hull_compressibility: 0.0,
                current: Current {
                    enabled: false,
                    amplitude: [0.02, 0.05],
                    period: [300.0, 900.0],
                },
                payload: Payload {
                    enabled: false,
                    mass: [0.5, 2.0],
                    release_time: [200.0, 1000.0],
                },
            },
            randomization: Randomization {
                enabled: false,
                drag_scale: [0.8, 1.2],
                cg_z: [0.010, 0.020],
                trim_mass: [-0.25, 0.25],
                water_density: [1020.0, 1030.0],
                noise_scale: [0.5, 1.5],
            },
            // The physics-step study (BENCHMARKS.md): 0.2 s keeps 600 s dives within 2.2e-4 m of a
            // 0.005 s reference, 4.5x inside the 1e-3 m bound of docs/model.md section 4.
            timing: Timing {
                control_period: 1.0,
                physics_step: 0.2,
            },
            episode: Episode {
                target_depth: 60.0,
                target_depth_range: None,
                start_depth_range: None,
                max_time: 1200.0,
                crush_depth: 100.0,
                // AUVs of this class keep within a few tens of degrees in hover; a policy that
                // pitched to 46 deg found an unphysical hover (docs/model.md section 12).
                pitch_limit: 30.0 * deg,
            },
            // The scales keep the scalar reward continuous at the band's edge with the default
            // weights: a second before arrival costs what a second at the band's edge after it
            // does (time_scale = hover_scale / band^2), so neither staying out of the band nor
            // leaving it pays (docs/model.md section 12).
            reward: Reward {
                arrival_band: 1.0,
                time_scale: 1.0,
                hover_scale: 1.0,
                energy_scale: 500.0,
                weights: [1.0; crate::objectives::COUNT],
                preference: Preference::Fixed,
                termination_cost: None,
            },
            observation: Observation {
                mode: ObservationMode::Sensors,
                depth_error_scale: 100.0,
                depth_scale: 100.0,
                heave_velocity_scale: 0.5,
                pitch_scale: 30.0 * deg,
                pitch_rate_scale: 0.1,
                depth_error_fine_scale: 1.0,
                heave_velocity_fine_scale: 0.05,
                integral_band: 3.0,
                integral_limit: 100.0,
                estimate: false,
            },
            action: Action::default(),
            estimator: None,
            buoy: Buoy {
                mass: 26.65,
                added_mass: 11.72,
                drag_coefficient: 0.8,
                projected_area: std::f64::consts::PI * 0.155 * 0.155,
            },
        }
    }

    /// Defaults of the stand-alone VBS: the paper's fresh-water tank test (2.0 m target in a
    /// 2.5 m tank). Use [`Params::buoy_sea`] for sea water.
    pub fn buoy() -> Self {
        let mut p = Params::auv();
        p.vehicle = Vehicle::Buoy;
        p.water.density = 1000.0;
        p.episode.target_depth = 2.0;
        p.episode.crush_depth = 2.5;
        p.episode.max_time = 300.0;
        p.observation.depth_error_scale = 2.5;
        p.observation.depth_scale = 2.5;
        p.observation.depth_error_fine_scale = 0.1;
        p.observation.integral_band = 0.3;
        p.observation.integral_limit = 10.0;
        // A tank test's hover band is 10 cm; time_scale = hover_scale / band^2 as for the AUV.
        p.reward.arrival_band = 0.1;
        p.reward.hover_scale = 0.01;
        // The VBS alone is lighter and faster: the largest step of the physics-step study that
        // keeps its dives within the 1e-3 m bound (5.9e-4 m under bang-bang in the tank; 1/12 s
        // left 1.04e-3 m).
        p.timing.physics_step = 0.0625;
        // A tank test has no deep head: the knee never binds, but the model stays the same.
        p
    }

    /// The stand-alone VBS at sea (rho = 1025 kg/m^3, 100 m water column, 60 m target).
    pub fn buoy_sea() -> Self {
        let mut p = Params::buoy();
        p.water.density = 1025.0;
        p.episode.target_depth = 60.0;
        p.episode.crush_depth = 100.0;
        p.episode.max_time = 1200.0;
        p.observation.depth_error_scale = 100.0;
        p.observation.depth_scale = 100.0;
        p.observation.depth_error_fine_scale = 1.0;
        p.observation.integral_band = 3.0;
        p.observation.integral_limit = 100.0;
        p.reward.arrival_band = 1.0;
        p.reward.hover_scale = 1.0;
        p
    }

    /// Defaults of a vehicle.
    pub fn defaults(vehicle: Vehicle) -> Self {
        match vehicle {
            Vehicle::Auv => Params::auv(),
            Vehicle::Buoy => Params::buoy(),
        }
    }

    /// Read a whole or partial parameter file. Fields it leaves out keep the defaults of the
    /// vehicle it names (or of `base`'s vehicle when it names none, or `base` itself).
    pub fn from_json_over(base: &Params, json: &str) -> Result<Params> {
        let value: Value = serde_json::from_str(json).map_err(|e| Error::ParameterFormat {
            path: format!("line {}, column {}", e.line(), e.column()),
            message: e.to_string(),
        })?;
        Params::from_value_over(base, value)
    }

    /// Read a whole or partial parameter file over the AUV defaults.
    pub fn from_json(json: &str) -> Result<Params> {
        Params::from_json_over(&Params::auv(), json)
    }

    /// As [`Params::from_json_over`], from a parsed JSON value.
    pub fn from_value_over(base: &Params, overrides: Value) -> Result<Params> {
        if !overrides.is_object() {
            return Err(Error::ParameterFormat {
                path: ".".into(),
                message: format!("a parameter file is a JSON object, got {}", kind_of(&overrides)),
            });
        }
        // A file that names another vehicle starts from that vehicle's defaults.
        let base = match overrides.get("vehicle") {
            Some(v) => match serde_json::from_value::<Vehicle>(v.clone()) {
                Ok(vehicle) if vehicle != base.vehicle => Params::defaults(vehicle),
                Ok(_) => base.clone(),
                Err(e) => {
                    return Err(Error::ParameterFormat {
                        path: "vehicle".into(),
                        message: e.to_string(),
                    })
                }
            },
            None => base.clone(),
        };
        let mut merged = serde_json::to_value(&base).expect("parameters serialise");
        merge(&mut merged, overrides);
        let params: Params = serde_path_to_error::deserialize(merged).map_err(|e| Error::ParameterFormat {
            path: e.path().to_string(),
            message: e.inner().to_string(),
        })?;
        params.validate()?;
        Ok(params)
    }

    /// The whole tree as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("parameters serialise")
    }

    /// Check every value; the first rule broken comes back as [`Error::InvalidParameter`].
    pub fn validate(&self) -> Result<()> {
        let mut v = Validator;
        let h = &self.hull;
        v.positive("hull.length", h.length)?;
        v.positive("hull.max_diameter", h.max_diameter)?;
        v.positive("hull.nose_length", h.nose_length)?;
        v.non_negative("hull.mid_length", h.mid_length)?;
        v.positive("hull.tail_length", h.tail_length)?;
        v.positive("hull.nose_exponent", h.nose_exponent)?;
        v.positive("hull.tail_exponent", h.tail_exponent)?;
        let sum = h.nose_length + h.mid_length + h.tail_length;
        if (sum - h.length).abs() > 1e-9 * h.length {
            return Err(Error::param(
                "hull.length",
                h.length,
                format!("must equal nose_length + mid_length + tail_length = {sum}"),
            ));
        }
        if h.max_diameter >= h.length {
            return Err(Error::param(
                "hull.max_diameter",
                h.max_diameter,
                "must be less than hull.length",
            ));
        }

        let m = &self.mass;
        v.finite("mass.cg_x", m.cg_x)?;
        v.finite("mass.cg_z", m.cg_z)?;
        v.finite("mass.cb_x", m.cb_x)?;
        v.finite("mass.cb_z", m.cb_z)?;
        v.finite("mass.trim_mass", m.trim_mass)?;
        v.finite("mass.trim_moment", m.trim_moment)?;
        v.within("mass.cg_x", m.cg_x, -h.length / 2.0, h.length / 2.0)?;
        v.within("mass.cg_z", m.cg_z, -h.max_diameter / 2.0, h.max_diameter / 2.0)?;
        v.within("mass.cb_z", m.cb_z, -h.max_diameter / 2.0, h.max_diameter / 2.0)?;

        let d = &self.hydrodynamics;
        for (name, x) in [
            ("hydrodynamics.z_qdot", d.z_qdot),
            ("hydrodynamics.z_q", d.z_q),
            ("hydrodynamics.m_wdot", d.m_wdot),
            ("hydrodynamics.m_w", d.m_w),
        ] {
            v.finite(name, x)?;
        }
        // Added masses and damping must not feed energy in.
        v.non_positive("hydrodynamics.z_wdot", d.z_wdot)?;
        v.non_positive("hydrodynamics.m_qdot", d.m_qdot)?;
        v.non_positive("hydrodynamics.z_w", d.z_w)?;
        v.non_positive("hydrodynamics.m_q", d.m_q)?;
        v.non_negative("hydrodynamics.drag_coefficient", d.drag_coefficient)?;
        v.within("hydrodynamics.surge_speed", d.surge_speed, 0.0, 5.0)?;
        if !(16..=65536).contains(&d.drag_table_intervals) {
            return Err(Error::param(
                "hydrodynamics.drag_table_intervals",
                d.drag_table_intervals,
                "must be between 16 and 65536",
            ));
        }

        let b = &self.vbs;
        v.positive("vbs.tank_capacity", b.tank_capacity)?;
        v.within("vbs.forward_tank_arm", b.forward_tank_arm, 0.0, h.length / 2.0)?;
        v.within("vbs.aft_tank_arm", b.aft_tank_arm, 0.0, h.length / 2.0)?;
        v.positive("vbs.max_flow", b.max_flow)?;
        v.non_negative("vbs.valve_delay", b.valve_delay)?;
        v.positive("vbs.slew_time", b.slew_time)?;
        v.positive("vbs.rated_pressure", b.rated_pressure)?;
        v.within_open_high("vbs.pressure_knee", b.pressure_knee, 0.0, 1.0)?;
        v.non_negative("vbs.idle_power", b.idle_power)?;
        if !(b.efficiency > 0.0 && b.efficiency <= 1.0) {
            return Err(Error::param("vbs.efficiency", b.efficiency, "must be in (0, 1]"));
        }

        let s = &self.sensors;
        for (name, e) in [
            ("sensors.depth", &s.depth),
            ("sensors.heave_velocity", &s.heave_velocity),
            ("sensors.pitch", &s.pitch),
            ("sensors.pitch_rate", &s.pitch_rate),
            ("sensors.ballast", &s.ballast),
            ("sensors.pump_flow", &s.pump_flow),
        ] {
            v.non_negative(&format!("{name}.noise"), e.noise)?;
            v.non_negative(&format!("{name}.bias"), e.bias)?;
            v.non_negative(&format!("{name}.quantum"), e.quantum)?;
        }
        v.within("sensors.ballast.bias", s.ballast.bias, 0.0, 0.5)?;

        let w = &self.water;
        v.within("water.density", w.density, 500.0, 2000.0)?;
        v.within("water.gravity", w.gravity, 0.1, 100.0)?;
        v.finite("water.pycnocline.density_jump", w.pycnocline.density_jump)?;
        v.within(
            "water.pycnocline.density_jump",
            w.pycnocline.density_jump.abs(),
            0.0,
            w.density / 10.0,
        )?;
        v.finite("water.pycnocline.center_depth", w.pycnocline.center_depth)?;
        v.positive("water.pycnocline.thickness", w.pycnocline.thickness)?;
        v.within("water.hull_compressibility", w.hull_compressibility, 0.0, 1e-7)?;
        v.range("water.current.amplitude", w.current.amplitude, 0.0, 1.0)?;
        v.range("water.current.period", w.current.period, 1.0, 1e6)?;
        if w.current.period[0] <= 0.0 {
            return Err(Error::param(
                "water.current.period",
                w.current.period[0],
                "must be positive",
            ));
        }
        v.range("water.payload.mass", w.payload.mass, 0.0, 1e3)?;
        v.range("water.payload.release_time", w.payload.release_time, 0.0, 1e9)?;

        let r = &self.randomization;
        v.range("randomization.drag_scale", r.drag_scale, 0.0, 10.0)?;
        v.range(
            "randomization.cg_z",
            r.cg_z,
            -h.max_diameter / 2.0,
            h.max_diameter / 2.0,
        )?;
        v.range("randomization.trim_mass", r.trim_mass, -1e3, 1e3)?;
        v.range("randomization.water_density", r.water_density, 500.0, 2000.0)?;
        v.range("randomization.noise_scale", r.noise_scale, 0.0, 100.0)?;

        let t = &self.timing;
        v.within("timing.physics_step", t.physics_step, 1e-4, 10.0)?;
        v.within("timing.control_period", t.control_period, 1e-4, 100.0)?;
        let ratio = t.control_period / t.physics_step;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio || ratio.round() < 1.0 {
            return Err(Error::param(
                "timing.physics_step",
                t.physics_step,
                format!(
                    "must divide timing.control_period = {} into a whole number of steps",
                    t.control_period
                ),
            ));
        }
        if ratio.round() > 100_000.0 {
            return Err(Error::param(
                "timing.physics_step",
                t.physics_step,
                "gives over 100000 physics steps per control step",
            ));
        }

        let e = &self.episode;
        v.positive("episode.crush_depth", e.crush_depth)?;
        v.within("episode.target_depth", e.target_depth, 0.0, e.crush_depth)?;
        if let Some(range) = e.target_depth_range {
            v.range("episode.target_depth_range", range, 0.0, e.crush_depth)?;
        }
        if let Some(range) = e.start_depth_range {
            // A start at the crush depth would end the episode before its first step.
            v.range("episode.start_depth_range", range, 0.0, e.crush_depth)?;
            v.within_open_high("episode.start_depth_range[1]", range[1], 0.0, e.crush_depth)?;
        }
        v.positive("episode.max_time", e.max_time)?;
        // Above pi it never binds (a tumbling vehicle's pitch is not wrapped): "no limit".
        v.within("episode.pitch_limit", e.pitch_limit, 1e-3, 1e12)?;
        if e.max_time < t.control_period {
            return Err(Error::param(
                "episode.max_time",
                e.max_time,
                "must be at least timing.control_period",
            ));
        }

        let rw = &self.reward;
        v.positive("reward.arrival_band", rw.arrival_band)?;
        v.positive("reward.time_scale", rw.time_scale)?;
        v.positive("reward.hover_scale", rw.hover_scale)?;
        v.positive("reward.energy_scale", rw.energy_scale)?;
        crate::objectives::check_weights("reward.weights", &rw.weights)?;
        if let Some(c) = rw.termination_cost {
            for (name, cost) in crate::objectives::NAMES.iter().zip(c) {
                v.non_negative(&format!("reward.termination_cost ({name})"), cost)?;
            }
        }

        let o = &self.observation;
        v.positive("observation.depth_error_scale", o.depth_error_scale)?;
        v.positive("observation.depth_scale", o.depth_scale)?;
        v.positive("observation.heave_velocity_scale", o.heave_velocity_scale)?;
        v.positive("observation.pitch_scale", o.pitch_scale)?;
        v.positive("observation.pitch_rate_scale", o.pitch_rate_scale)?;
        v.positive("observation.depth_error_fine_scale", o.depth_error_fine_scale)?;
        v.positive("observation.heave_velocity_fine_scale", o.heave_velocity_fine_scale)?;
        v.positive("observation.integral_band", o.integral_band)?;
        v.positive("observation.integral_limit", o.integral_limit)?;

        let a = &self.action;
        v.non_negative("action.ballast_deadband", a.ballast_deadband)?;
        v.within("action.ballast_gain", a.ballast_gain, 1e-6, 1.0)?;
        v.within("action.command_weight", a.command_weight, 1e-3, 1.0)?;
        if !(1..=MAX_SETPOINT_EXPONENT).contains(&a.setpoint_exponent) {
            return Err(Error::param(
                "action.setpoint_exponent",
                a.setpoint_exponent,
                format!("must be an integer in [1, {MAX_SETPOINT_EXPONENT}]"),
            ));
        }
        if matches!(a.mode, ActionMode::Flow | ActionMode::Residual) && a.setpoint_exponent != 1 {
            return Err(Error::param(
                "action.setpoint_exponent",
                a.setpoint_exponent,
                "shapes set-point actions only; with action.mode \"flow\" or \"residual\" it must \
                 be 1 (use \"ballast\" or \"heave_trim\")",
            ));
        }
        v.within("action.residual_scale", a.residual_scale, 1e-3, 2.0)?;
        let needs_estimator = a.mode == ActionMode::Residual || self.observation.estimate;
        if needs_estimator {
            let what = if a.mode == ActionMode::Residual {
                ("action.mode", "\"residual\"")
            } else {
                ("observation.estimate", "true")
            };
            if self.vehicle == Vehicle::Buoy {
                return Err(Error::param(what.0, what.1, "runs the AUV's LQG; the buoy has none"));
            }
            match &self.estimator {
                None => {
                    return Err(Error::param(
                        what.0,
                        what.1,
                        "needs the tuned LQG's design in `estimator` (the environments' keywords \
                         action_mode=\"residual\" and obs_estimate=True fill it in)",
                    ))
                }
                Some(e) => e.validate()?,
            }
        }
        if a.mode == ActionMode::HeaveTrim && self.vehicle == Vehicle::Buoy {
            return Err(Error::param(
                "action.mode",
                "\"heave_trim\"",
                "needs two tanks; the buoy has one (use \"flow\" or \"ballast\")",
            ));
        }

        let bu = &self.buoy;
        v.positive("buoy.mass", bu.mass)?;
        v.non_negative("buoy.added_mass", bu.added_mass)?;
        v.non_negative("buoy.drag_coefficient", bu.drag_coefficient)?;
        v.positive("buoy.projected_area", bu.projected_area)?;
        Ok(())
    }

    /// Physics steps per control step.
    pub fn substeps(&self) -> usize {
        (self.timing.control_period / self.timing.physics_step).round() as usize
    }

    /// Control steps in the horizon, `max_time / control_period` rounded up.
    pub fn horizon_steps(&self) -> u64 {
        (self.episode.max_time / self.timing.control_period - 1e-9)
            .ceil()
            .max(1.0) as u64
    }

    /// The largest per-step cost of each objective on a step the vehicle survives, in SI units
    /// ([`crate::objectives::NAMES`] order; the costs are clipped to them, which only a
    /// terminating step can need):
    /// - arrival time: one control period T (s);
    /// - hover error: arrival_band^2 T (the error counts up to the band);
    /// - energy: each pump draws at most idle_power + rated_pressure max_flow / (rho eta) (it
    ///   cannot expel against more than its rated head), over one control period, with rho the
    ///   lowest water density the parameters allow (J).
    pub fn objective_bounds(&self) -> [f64; crate::objectives::COUNT] {
        let rw = &self.reward;
        let w = &self.water;
        let mut density = w.density;
        if self.randomization.enabled {
            density = density.min(self.randomization.water_density[0]);
        }
        if w.pycnocline.enabled {
            density -= w.pycnocline.density_jump.abs();
        }
        let v = &self.vbs;
        let period = self.timing.control_period;
        let power = v.idle_power + v.rated_pressure * v.max_flow / (density.max(1.0) * v.efficiency);
        [
            period,
            rw.arrival_band * rw.arrival_band * period,
            self.tanks() as f64 * power * period,
        ]
    }

    /// Each objective's cost on a terminating step, in SI units: `reward.termination_cost`, or
    /// by default (horizon_steps + 1) x [`Params::objective_bounds`]. Then in every objective a
    /// terminated episode costs more than horizon_steps steps at the largest cost, the most any
    /// surviving episode can cost, undiscounted or discounted (docs/model.md section 12).
    pub fn termination_costs(&self) -> [f64; crate::objectives::COUNT] {
        self.reward.termination_cost.unwrap_or_else(|| {
            // In f64: a huge max_time saturates horizon_steps at u64::MAX, where + 1 would overflow.
            let steps = self.horizon_steps() as f64 + 1.0;
            self.objective_bounds().map(|b| steps * b)
        })
    }

    /// The objectives' scales in SI units, [`crate::objectives::NAMES`] order: the vector
    /// reward is minus each cost over its scale.
    pub fn objective_scales(&self) -> [f64; crate::objectives::COUNT] {
        let rw = &self.reward;
        [rw.time_scale, rw.hover_scale, rw.energy_scale]
    }

    /// The scalar cost of a terminating step at weights `w`: sum_j w_j C_j / scale_j.
    pub fn termination_cost(&self, w: &[f64; crate::objectives::COUNT]) -> f64 {
        crate::objectives::weighted(
            w,
            &crate::objectives::scaled(&self.termination_costs(), &self.objective_scales()),
        )
    }

    /// Number of pumps (and tanks) of the vehicle.
    pub fn tanks(&self) -> usize {
        match self.vehicle {
            Vehicle::Auv => 2,
            Vehicle::Buoy => 1,
        }
    }
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Deep merge: objects merge key by key, anything else replaces.
fn merge(base: &mut Value, overrides: Value) {
    match (base, overrides) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge(slot, v),
                    // Unknown keys are inserted so that deserialisation rejects them by name.
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

struct Validator;

impl Validator {
    fn finite(&mut self, field: &str, x: f64) -> Result<()> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(Error::param(field, x, "must be a finite number"))
        }
    }
    fn positive(&mut self, field: &str, x: f64) -> Result<()> {
        self.finite(field, x)?;
        if x > 0.0 {
            Ok(())
        } else {
            Err(Error::param(field, x, "must be positive"))
        }
    }
    fn non_negative(&mut self, field: &str, x: f64) -> Result<()> {
        self.finite(field, x)?;
        if x >= 0.0 {
            Ok(())
        } else {
            Err(Error::param(field, x, "must not be negative"))
        }
    }
    fn non_positive(&mut self, field: &str, x: f64) -> Result<()> {
        self.finite(field, x)?;
        if x <= 0.0 {
            Ok(())
        } else {
            Err(Error::param(
                field,
                x,
                "must not be positive (a positive value feeds energy into the motion)",
            ))
        }
    }
    fn within(&mut self, field: &str, x: f64, lo: f64, hi: f64) -> Result<()> {
        self.finite(field, x)?;
        if (lo..=hi).contains(&x) {
            Ok(())
        } else {
            Err(Error::param(field, x, format!("must be in [{lo}, {hi}]")))
        }
    }
    fn within_open_high(&mut self, field: &str, x: f64, lo: f64, hi: f64) -> Result<()> {
        self.finite(field, x)?;
        if x >= lo && x < hi {
            Ok(())
        } else {
            Err(Error::param(field, x, format!("must be in [{lo}, {hi})")))
        }
    }
    fn range(&mut self, field: &str, r: [f64; 2], lo: f64, hi: f64) -> Result<()> {
        self.within(&format!("{field}[0]"), r[0], lo, hi)?;
        self.within(&format!("{field}[1]"), r[1], lo, hi)?;
        if r[0] > r[1] {
            return Err(Error::param(
                field,
                format!("[{}, {}]", r[0], r[1]),
                "must be a range [low, high] with low <= high",
            ));
        }
        Ok(())
    }
}
