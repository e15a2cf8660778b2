//! The step's outputs, one row per environment, generated from one list ([`step_outputs!`]):
//! the borrowed buffers the stepper fills ([`StepBuffers`]), the owned ones ([`StepOutput`]),
//! their length check and thread split, and the info key names the bindings export.

use super::episode::EpisodeDraws;
use crate::error::{Error, Result};
use crate::layout::Lane;

/// How many values an output holds per environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Width {
    /// One.
    Env,
    /// One per tank (2 for the AUV, 1 for the buoy).
    Tank,
    /// One observation row (`obs_dim`).
    Obs,
    /// One per objective ([`crate::objectives::COUNT`]).
    Objective,
}

/// The per-environment widths of a batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    pub obs_dim: usize,
    pub tanks: usize,
}

impl Dims {
    #[inline]
    pub fn of(self, w: Width) -> usize {
        match w {
            Width::Env => 1,
            Width::Tank => self.tanks,
            Width::Obs => self.obs_dim,
            Width::Objective => crate::objectives::COUNT,
        }
    }
}

/// One info output taken out of a [`StepOutput`]: its name, width and values (n x width).
#[derive(Debug, Clone, PartialEq)]
pub struct InfoColumn {
    pub name: &'static str,
    pub width: Width,
    pub values: Vec<f64>,
}

macro_rules! step_outputs {
    (
        head {
            $($(#[$hm:meta])* $head:ident: $ht:ty = $hz:expr, $hw:ident;)*
        }
        info {
            $($(#[$im:meta])* $info:ident: $iw:ident;)*
        }
    ) => {
        /// Caller-provided output buffers of one step, one row per environment (per-tank outputs
        /// hold `tanks` values per row, `obs` holds `obs_dim`).
        #[derive(Debug)]
        pub struct StepBuffers<'a> {
            $($(#[$hm])* pub $head: &'a mut [$ht],)*
            $($(#[$im])* pub $info: &'a mut [f64],)*
        }

        /// Owned output buffers, for callers that do not bring their own.
        #[derive(Debug, Clone, PartialEq)]
        pub struct StepOutput {
            $($(#[$hm])* pub $head: Vec<$ht>,)*
            $($(#[$im])* pub $info: Vec<f64>,)*
        }

        /// The names of the info outputs (everything but obs, reward, terminated, truncated), in
        /// order.
        pub const INFO_KEYS: [&str; [$(stringify!($info)),*].len()] = [$(stringify!($info)),*];

        /// The width of each of [`INFO_KEYS`].
        pub const INFO_WIDTHS: [Width; INFO_KEYS.len()] = [$(Width::$iw),*];

        impl<'a> StepBuffers<'a> {
            /// Buffers from their parts: the head outputs, then the info outputs in
            /// [`INFO_KEYS`] order (for callers that hold them as a list, such as the bindings'
            /// NumPy arrays).
            pub fn from_parts($($head: &'a mut [$ht],)* info: [&'a mut [f64]; INFO_KEYS.len()]) -> Self {
                let [$($info),*] = info;
                StepBuffers { $($head,)* $($info,)* }
            }

            /// The first `envs` rows and the rest.
            pub(crate) fn split_at(self, envs: usize, dims: Dims) -> (StepBuffers<'a>, StepBuffers<'a>) {
                $(let $head = self.$head.split_at_mut(envs * dims.of(Width::$hw));)*
                $(let $info = self.$info.split_at_mut(envs * dims.of(Width::$iw));)*
                (
                    StepBuffers { $($head: $head.0,)* $($info: $info.0,)* },
                    StepBuffers { $($head: $head.1,)* $($info: $info.1,)* },
                )
            }

            /// Every buffer holds `n` rows of its width.
            pub(crate) fn check(&self, n: usize, dims: Dims) -> Result<()> {
                let lens = [
                    $((stringify!($head), self.$head.len(), n * dims.of(Width::$hw)),)*
                    $((stringify!($info), self.$info.len(), n * dims.of(Width::$iw)),)*
                ];
                for (name, got, expected) in lens {
                    if got != expected {
                        return Err(Error::Shape {
                            name: name.into(),
                            expected: expected.to_string(),
                            got: got.to_string(),
                        });
                    }
                }
                Ok(())
            }
        }

        impl StepOutput {
            pub fn new(env: &super::BatchEnv) -> Self {
                let n = env.num_envs();
                let dims = env.dims();
                StepOutput {
                    $($head: vec![$hz; n * dims.of(Width::$hw)],)*
                    $($info: vec![0.0; n * dims.of(Width::$iw)],)*
                }
            }

            pub fn buffers(&mut self) -> StepBuffers<'_> {
                StepBuffers {
                    $($head: &mut self.$head,)*
                    $($info: &mut self.$info,)*
                }
            }

            /// Move the info outputs out (in [`INFO_KEYS`] order), leaving them empty.
            pub fn take_info(&mut self) -> [InfoColumn; INFO_KEYS.len()] {
                [$(InfoColumn {
                    name: stringify!($info),
                    width: Width::$iw,
                    values: std::mem::take(&mut self.$info),
                }),*]
            }
        }
    };
}

step_outputs! {
    head {
        /// Observation rows (n x obs_dim).
        obs: f32 = 0.0, Obs;
        reward: f64 = 0.0, Env;
        terminated: bool = false, Env;
        truncated: bool = false, Env;
    }
    info {
        /// True depth (m).
        depth: Env;
        /// True heave velocity (m/s).
        heave_velocity: Env;
        /// True pitch (rad).
        pitch: Env;
        /// True pitch rate (rad/s).
        pitch_rate: Env;
        /// True ballast per tank (kg from neutral).
        ballast: Tank;
        /// True pump flow per tank at the end of the step (kg/s, positive floods).
        pump_flow: Tank;
        /// Electrical pump energy used in this step (J), both pumps.
        step_energy: Env;
        /// True depth minus target depth (m).
        depth_error: Env;
        /// The vector reward: minus each objective's cost over its scale, in
        /// [`crate::objectives::NAMES`] order (termination costs included); `reward` is its
        /// sum weighted by `reward_weights`.
        vector_reward: Objective;
        /// The episode's objective weights.
        reward_weights: Objective;
        /// The scalar cost of termination on the step that terminates the episode (its
        /// weighted sum over the objectives), 0 on other steps.
        reward_termination: Env;
        /// 1 once the true depth has been within `reward.arrival_band` of the target this
        /// episode (the hover error counts from then on), else 0.
        arrived: Env;
        /// Payload mass released so far in the episode (kg; 0 before the release or with no
        /// payload), so that a trace can mark the event.
        payload_released: Env;
    }
}

/// The info keys that hold one value per tank.
pub const PER_TANK_KEYS: [&str; 2] = ["ballast", "pump_flow"];

/// The info keys that hold one value per objective.
pub const PER_OBJECTIVE_KEYS: [&str; 2] = ["vector_reward", "reward_weights"];

/// What a step adds to the lane's state for its info row.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StepAccount {
    /// Pump energy of the step (J).
    pub energy: f64,
    /// The vector reward (each entry <= 0).
    pub vector_reward: [f64; crate::objectives::COUNT],
    /// The scalar termination cost (0 unless the step terminated).
    pub termination: f64,
}

/// Write environment i's info row from its lane (the true state after the step, or after a
/// reset with a zero account).
#[inline(always)]
pub(crate) fn write_info(out: &mut StepBuffers<'_>, i: usize, tanks: usize, ln: &Lane, account: &StepAccount) {
    out.depth[i] = ln.depth;
    out.heave_velocity[i] = ln.heave_velocity;
    out.pitch[i] = ln.pitch;
    out.pitch_rate[i] = ln.pitch_rate;
    let flows = [ln.flow1, ln.flow2];
    let ballast = [ln.ballast1, ln.ballast2];
    for t in 0..tanks {
        out.ballast[i * tanks + t] = ballast[t];
        out.pump_flow[i * tanks + t] = flows[t];
    }
    out.step_energy[i] = account.energy;
    out.depth_error[i] = ln.depth - ln.target_depth;
    let n = crate::objectives::COUNT;
    out.vector_reward[i * n..(i + 1) * n].copy_from_slice(&account.vector_reward);
    out.reward_weights[i * n..(i + 1) * n].copy_from_slice(&ln.weights());
    out.reward_termination[i] = account.termination;
    out.arrived[i] = ln.arrived;
    out.payload_released[i] = EpisodeDraws::released_mass(ln.payload_mass, ln.payload_time, ln.time);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_tank_keys_are_the_tank_wide_info_keys() {
        let tank: Vec<_> = INFO_KEYS
            .iter()
            .zip(INFO_WIDTHS)
            .filter(|(_, w)| *w == Width::Tank)
            .map(|(k, _)| *k)
            .collect();
        assert_eq!(tank, PER_TANK_KEYS);
        let objective: Vec<_> = INFO_KEYS
            .iter()
            .zip(INFO_WIDTHS)
            .filter(|(_, w)| *w == Width::Objective)
            .map(|(k, _)| *k)
            .collect();
        assert_eq!(objective, PER_OBJECTIVE_KEYS);
    }
}
