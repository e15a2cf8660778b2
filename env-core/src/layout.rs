//! Struct-of-arrays storage in blocks ("AoSoA"): environments are grouped in blocks of
//! [`BLOCK`] lanes, and within a block each field is a contiguous run of BLOCK values. A block
//! range is one contiguous slice, so splitting the batch over threads is a `split_at_mut`, and
//! a field across the lanes of a block is a unit-stride array.

use crate::model::{State, M1, M2, Q, THETA, W, Z};
use crate::pump::PumpState;

/// Lanes per block. The RK4 stages are long dependency chains (sincos, a division, asin and
/// sqrt in the drag, then the next stage), so a lane loop is bound by latency unless it has
/// several independent vectors to interleave: 32 lanes (four AVX-512 registers per field) ran
/// 1.12x the 16 lanes before it at 4096 environments, 64 ran 0.96x of 32 (BENCHMARKS.md).
pub const BLOCK: usize = 32;

macro_rules! lane_fields {
    ($($name:ident),* $(,)?) => {
        /// One environment's fields, loaded from its block for the step and stored back after.
        #[derive(Debug, Clone, Copy, Default, PartialEq)]
        pub struct Lane {
            $(pub $name: f64,)*
        }

        /// Number of f64 fields per environment.
        pub const FIELDS: usize = [$(stringify!($name)),*].len();

        /// Each field's index within a block (its values are at `index * BLOCK + lane`), for
        /// reading one field of every environment without loading whole lanes.
        #[allow(non_camel_case_types)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Field {
            $($name,)*
        }

        impl Lane {
            // Always inlined: the extension's build kept it as a call in the block kernel (5 % of
            // its samples, the struct returned through memory) where the example's inlined it.
            // The time gained was within noise (1.02x), the code is the same in both now.
            #[inline(always)]
            pub fn load(block: &[f64], lane: usize) -> Lane {
                let mut k = 0usize;
                $(
                    let $name = block[k * BLOCK + lane];
                    k += 1;
                )*
                debug_assert_eq!(k, FIELDS);
                Lane { $($name,)* }
            }

            #[inline(always)]
            pub fn store(&self, block: &mut [f64], lane: usize) {
                let mut k = 0usize;
                $(
                    block[k * BLOCK + lane] = self.$name;
                    k += 1;
                )*
                debug_assert_eq!(k, FIELDS);
            }
        }
    };
}

lane_fields!(
    // Plant state.
    heave_velocity,
    pitch_rate,
    pitch,
    depth,
    ballast1,
    ballast2,
    // Pumps.
    flow1,
    flow2,
    valve1,
    valve2,
    switch_left1,
    switch_left2,
    switch_to1,
    switch_to2,
    // Clock and accounts.
    time,
    steps,
    energy_total,
    // 1 when the last step went non-finite (the state was kept).
    fault,
    // What the agent and the ballast loop saw: the last action (clipped), the integral of the
    // observed depth error (m s) and the last ballast readings (kg).
    last_command1,
    last_command2,
    depth_error_integral,
    measured_ballast1,
    measured_ballast2,
    // 1 once the true depth has been within reward.arrival_band of the target this episode.
    arrived,
    // The tuned LQG's Kalman estimate after the last observation (deviations from hover: w, q,
    // theta, z - target, m1, m2), with the parameters' `estimator` (crate::estimator).
    estimate_heave_velocity,
    estimate_pitch_rate,
    estimate_pitch,
    estimate_depth_error,
    estimate_ballast1,
    estimate_ballast2,
    // Episode draws.
    target_depth,
    // The episode's objective weights (reward.weights, or drawn, or given by the reset).
    weight_arrival_time,
    weight_hover_error,
    weight_energy,
    drag_coefficient,
    cg_z,
    trim_mass,
    water_density,
    noise_scale,
    current_amplitude,
    current_omega,
    current_phase,
    payload_mass,
    payload_time,
    bias_depth,
    bias_heave_velocity,
    bias_pitch,
    bias_pitch_rate,
    ballast_scale1,
    ballast_scale2,
    flow_bias1,
    flow_bias2,
);

/// f64 values per block.
pub const BLOCK_LEN: usize = FIELDS * BLOCK;

/// Blocks needed for n environments.
pub fn blocks_for(n: usize) -> usize {
    n.div_ceil(BLOCK)
}

/// A getter and a setter of several lane fields as one array, from one list of the fields.
macro_rules! lane_group {
    ($(#[$m:meta])* $get:ident, $set:ident, [$($field:ident),+ $(,)?]) => {
        impl Lane {
            $(#[$m])*
            #[inline(always)]
            pub fn $get(&self) -> [f64; [$(stringify!($field)),+].len()] {
                [$(self.$field),+]
            }

            #[inline(always)]
            pub fn $set(&mut self, x: &[f64; [$(stringify!($field)),+].len()]) {
                [$(self.$field),+] = *x;
            }
        }
    };
}

lane_group!(
    /// The Kalman estimate [w, q, theta, z - target, m1, m2] (deviations from hover).
    estimate,
    set_estimate,
    [
        estimate_heave_velocity,
        estimate_pitch_rate,
        estimate_pitch,
        estimate_depth_error,
        estimate_ballast1,
        estimate_ballast2,
    ]
);

lane_group!(
    /// The episode's objective weights, in `crate::objectives::NAMES` order.
    weights,
    set_weights,
    [weight_arrival_time, weight_hover_error, weight_energy]
);

/// The lane's physical views: plant state and pumps in the model's types.
impl Lane {
    /// The plant state [w, q, theta, z, m1, m2].
    #[inline(always)]
    pub fn plant_state(&self) -> State {
        [
            self.heave_velocity,
            self.pitch_rate,
            self.pitch,
            self.depth,
            self.ballast1,
            self.ballast2,
        ]
    }

    #[inline(always)]
    pub fn set_plant_state(&mut self, s: &State) {
        (
            self.heave_velocity,
            self.pitch_rate,
            self.pitch,
            self.depth,
            self.ballast1,
            self.ballast2,
        ) = (s[W], s[Q], s[THETA], s[Z], s[M1], s[M2]);
    }

    /// Both pumps' states.
    #[inline(always)]
    pub fn pumps(&self) -> [PumpState; 2] {
        [
            PumpState {
                flow: self.flow1,
                valve: self.valve1,
                switch_left: self.switch_left1,
                switch_to: self.switch_to1,
            },
            PumpState {
                flow: self.flow2,
                valve: self.valve2,
                switch_left: self.switch_left2,
                switch_to: self.switch_to2,
            },
        ]
    }

    #[inline(always)]
    pub fn set_pumps(&mut self, p: &[PumpState; 2]) {
        (self.flow1, self.valve1, self.switch_left1, self.switch_to1) =
            (p[0].flow, p[0].valve, p[0].switch_left, p[0].switch_to);
        (self.flow2, self.valve2, self.switch_left2, self.switch_to2) =
            (p[1].flow, p[1].valve, p[1].switch_left, p[1].switch_to);
    }
}
