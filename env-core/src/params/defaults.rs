//! The built-in parameters of each vehicle: the AUV of docs/model.md, the stand-alone VBS in
//! its tank and at sea.

use super::*;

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
}
