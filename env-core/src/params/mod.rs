//! The parameter tree (the defaults of docs/model.md), its JSON form and its validation.
//!
//! A parameter file is a JSON object with any subset of the tree: what it leaves out keeps the
//! default of the vehicle it describes (`"vehicle": "auv"` or `"buoy"`). Unknown fields are
//! rejected, and every value is checked; errors name the field, the value and the rule.
//!
//! One job a file: this one is the schema (the types, their serde names and field defaults);
//! [`defaults`] the built-in values of each vehicle, [`json`] reading and writing the JSON
//! form, [`validate`] the rules every value must keep, [`derived`] the quantities computed
//! from the tree (step counts, the objectives' bounds and termination costs).

mod defaults;
mod derived;
mod json;
mod validate;

use serde::{Deserialize, Serialize};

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
