//! The batched stepper: N environments stepped together by one control period.
// Lane loops index several arrays in step so that they vectorise.
#![allow(clippy::needless_range_loop)]

use crate::auv::Auv;
use crate::buoy::Buoy;
use crate::error::{Error, Result};
use crate::layout::{blocks_for, Field, Lane, BLOCK, BLOCK_LEN};
use crate::model::{
    rk4_block_from, rk4_step_from, BlockConditions, Conditions, Dynamics, State, LANES, M1, M2, Q, THETA, W, Z,
};
use crate::params::{ObservationMode, Params, Vehicle};
use crate::pump::{Pump, PumpState};
use crate::rng::{self, Stream};
use crate::sensors::{self, Biases, Readings, Truth};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

/// Observation length of the AUV: [depth error, depth, heave velocity, pitch, pitch rate,
/// ballast 1, ballast 2, pump flow 1, pump flow 2], each scaled to [-1, 1].
pub const AUV_OBS_DIM: usize = 9;
/// Observation length of the buoy: [depth error, depth, heave velocity, ballast, pump flow].
pub const BUOY_OBS_DIM: usize = 5;

/// Caller-provided output buffers of one step, one row per environment (`ballast` and
/// `pump_flow` hold `tanks` values per row, `obs` holds `obs_dim`).
#[derive(Debug)]
pub struct StepBuffers<'a> {
    pub obs: &'a mut [f32],
    pub reward: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    /// True depth (m).
    pub depth: &'a mut [f64],
    pub heave_velocity: &'a mut [f64],
    pub pitch: &'a mut [f64],
    pub pitch_rate: &'a mut [f64],
    /// True ballast per tank (kg from neutral).
    pub ballast: &'a mut [f64],
    /// True pump flow per tank at the end of the step (kg/s, positive floods).
    pub pump_flow: &'a mut [f64],
    /// Electrical pump energy used in this step (J), both pumps.
    pub step_energy: &'a mut [f64],
    /// True depth minus target depth (m).
    pub depth_error: &'a mut [f64],
    /// The reward's three terms (each >= 0; reward = -(sum)).
    pub reward_depth: &'a mut [f64],
    pub reward_energy: &'a mut [f64],
    pub reward_pitch: &'a mut [f64],
}

impl<'a> StepBuffers<'a> {
    fn split_at(self, envs: usize, obs_dim: usize, tanks: usize) -> (StepBuffers<'a>, StepBuffers<'a>) {
        macro_rules! split {
            ($($f:ident * $k:expr),*) => {{
                $(let $f = self.$f.split_at_mut(envs * $k);)*
                (StepBuffers { $($f: $f.0,)* }, StepBuffers { $($f: $f.1,)* })
            }};
        }
        split!(
            obs * obs_dim,
            reward * 1,
            terminated * 1,
            truncated * 1,
            depth * 1,
            heave_velocity * 1,
            pitch * 1,
            pitch_rate * 1,
            ballast * tanks,
            pump_flow * tanks,
            step_energy * 1,
            depth_error * 1,
            reward_depth * 1,
            reward_energy * 1,
            reward_pitch * 1
        )
    }

    fn check(&self, n: usize, obs_dim: usize, tanks: usize) -> Result<()> {
        let lens = [
            ("obs", self.obs.len(), n * obs_dim),
            ("reward", self.reward.len(), n),
            ("terminated", self.terminated.len(), n),
            ("truncated", self.truncated.len(), n),
            ("depth", self.depth.len(), n),
            ("heave_velocity", self.heave_velocity.len(), n),
            ("pitch", self.pitch.len(), n),
            ("pitch_rate", self.pitch_rate.len(), n),
            ("ballast", self.ballast.len(), n * tanks),
            ("pump_flow", self.pump_flow.len(), n * tanks),
            ("step_energy", self.step_energy.len(), n),
            ("depth_error", self.depth_error.len(), n),
            ("reward_depth", self.reward_depth.len(), n),
            ("reward_energy", self.reward_energy.len(), n),
            ("reward_pitch", self.reward_pitch.len(), n),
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

/// Owned output buffers, for callers that do not bring their own.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutput {
    pub obs: Vec<f32>,
    pub reward: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub depth: Vec<f64>,
    pub heave_velocity: Vec<f64>,
    pub pitch: Vec<f64>,
    pub pitch_rate: Vec<f64>,
    pub ballast: Vec<f64>,
    pub pump_flow: Vec<f64>,
    pub step_energy: Vec<f64>,
    pub depth_error: Vec<f64>,
    pub reward_depth: Vec<f64>,
    pub reward_energy: Vec<f64>,
    pub reward_pitch: Vec<f64>,
}

impl StepOutput {
    pub fn new(env: &BatchEnv) -> Self {
        let n = env.num_envs();
        let t = env.tanks();
        StepOutput {
            obs: vec![0.0; n * env.obs_dim()],
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            depth: vec![0.0; n],
            heave_velocity: vec![0.0; n],
            pitch: vec![0.0; n],
            pitch_rate: vec![0.0; n],
            ballast: vec![0.0; n * t],
            pump_flow: vec![0.0; n * t],
            step_energy: vec![0.0; n],
            depth_error: vec![0.0; n],
            reward_depth: vec![0.0; n],
            reward_energy: vec![0.0; n],
            reward_pitch: vec![0.0; n],
        }
    }

    pub fn buffers(&mut self) -> StepBuffers<'_> {
        StepBuffers {
            obs: &mut self.obs,
            reward: &mut self.reward,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            depth: &mut self.depth,
            heave_velocity: &mut self.heave_velocity,
            pitch: &mut self.pitch,
            pitch_rate: &mut self.pitch_rate,
            ballast: &mut self.ballast,
            pump_flow: &mut self.pump_flow,
            step_energy: &mut self.step_energy,
            depth_error: &mut self.depth_error,
            reward_depth: &mut self.reward_depth,
            reward_energy: &mut self.reward_energy,
            reward_pitch: &mut self.reward_pitch,
        }
    }
}

/// The plant behind a batch.
#[derive(Debug, Clone, PartialEq)]
pub enum Plant {
    Auv(Box<Auv>),
    Buoy(Buoy),
}

/// What the kernel needs besides the per-environment data; shared read-only by all threads.
struct Kernel<'p, D: Dynamics> {
    dynamics: &'p D,
    params: &'p Params,
    pump: &'p Pump,
    substeps: usize,
}

/// N environments in struct-of-arrays blocks, stepped together.
pub struct BatchEnv {
    params: Params,
    plant: Plant,
    pump: Pump,
    num_envs: usize,
    data: Vec<f64>,
    rngs: Vec<Stream>,
    threads: usize,
    pool: Option<rayon::ThreadPool>,
}

impl std::fmt::Debug for BatchEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BatchEnv")
            .field("vehicle", &self.params.vehicle)
            .field("num_envs", &self.num_envs)
            .field("threads", &self.threads)
            .finish()
    }
}

impl Clone for BatchEnv {
    fn clone(&self) -> Self {
        let mut env = BatchEnv {
            params: self.params.clone(),
            plant: self.plant.clone(),
            pump: self.pump.clone(),
            num_envs: self.num_envs,
            data: self.data.clone(),
            rngs: self.rngs.clone(),
            threads: 1,
            pool: None,
        };
        env.set_threads(self.threads).expect("thread count was valid");
        env
    }
}

/// Serialisable state of a batch: enough to continue bit-identically.
#[derive(Serialize, Deserialize)]
struct Snapshot {
    params: Params,
    num_envs: usize,
    threads: usize,
    data: Vec<f64>,
    rngs: Vec<Stream>,
}

impl BatchEnv {
    /// A batch of `num_envs` environments; environment i starts on the stream of seed
    /// `seed + i` and is reset once (call [`BatchEnv::reset`] to get the first observation).
    pub fn new(params: Params, num_envs: usize, seed: u64) -> Result<Self> {
        params.validate()?;
        if num_envs == 0 || num_envs > 1 << 24 {
            return Err(Error::InvalidOption {
                name: "num_envs".into(),
                message: format!("must be between 1 and {}, got {num_envs}", 1 << 24),
            });
        }
        let plant = match params.vehicle {
            Vehicle::Auv => Plant::Auv(Box::new(Auv::new(&params))),
            Vehicle::Buoy => Plant::Buoy(Buoy::new(&params)),
        };
        let blocks = blocks_for(num_envs);
        let mut env = BatchEnv {
            pump: Pump::new(&params.vbs),
            plant,
            num_envs,
            data: vec![0.0; blocks * BLOCK_LEN],
            rngs: (0..blocks * BLOCK)
                .map(|i| rng::stream(seed.wrapping_add(i as u64)))
                .collect(),
            threads: 1,
            pool: None,
            params,
        };
        let mut obs = vec![0.0; num_envs * env.obs_dim()];
        env.reset(&vec![true; num_envs], &vec![None; num_envs], &mut obs)?;
        Ok(env)
    }

    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
    pub fn num_envs(&self) -> usize {
        self.num_envs
    }
    pub fn tanks(&self) -> usize {
        self.params.tanks()
    }
    pub fn obs_dim(&self) -> usize {
        match self.params.vehicle {
            Vehicle::Auv => AUV_OBS_DIM,
            Vehicle::Buoy => BUOY_OBS_DIM,
        }
    }
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Step over `threads` worker threads (1: the calling thread). Results do not depend on it.
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        if threads == 0 || threads > 256 {
            return Err(Error::InvalidOption {
                name: "threads".into(),
                message: format!("must be between 1 and 256, got {threads}"),
            });
        }
        self.pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| Error::InvalidOption {
                        name: "threads".into(),
                        message: format!("could not start {threads} threads: {e}"),
                    })?,
            )
        } else {
            None
        };
        self.threads = threads;
        Ok(())
    }

    fn lane(&self, i: usize) -> Lane {
        let (b, l) = (i / BLOCK, i % BLOCK);
        Lane::load(&self.data[b * BLOCK_LEN..(b + 1) * BLOCK_LEN], l)
    }

    fn store_lane(&mut self, i: usize, lane: &Lane) {
        let (b, l) = (i / BLOCK, i % BLOCK);
        lane.store(&mut self.data[b * BLOCK_LEN..(b + 1) * BLOCK_LEN], l);
    }

    fn check_env(&self, i: usize) -> Result<()> {
        if i >= self.num_envs {
            return Err(Error::InvalidOption {
                name: "env".into(),
                message: format!("index {i} out of range for {} environments", self.num_envs),
            });
        }
        Ok(())
    }

    /// The true plant state of environment i, [w, q, theta, z, m1, m2].
    pub fn state(&self, i: usize) -> Result<State> {
        self.check_env(i)?;
        let l = self.lane(i);
        Ok([l.heave_velocity, l.pitch_rate, l.pitch, l.depth, l.ballast1, l.ballast2])
    }

    /// Overwrite the plant state of environment i (for experiments and tests); the pumps,
    /// clock and episode draws are kept. The state must be finite, depth >= 0, ballast in range.
    pub fn set_state(&mut self, i: usize, s: State) -> Result<()> {
        self.check_env(i)?;
        let cap = self.params.vbs.tank_capacity;
        if s.iter().any(|x| !x.is_finite()) || s[Z] < 0.0 || s[M1].abs() > cap || s[M2].abs() > cap {
            return Err(Error::InvalidOption {
                name: "state".into(),
                message: format!("must be finite with depth >= 0 and ballast within [-{cap}, {cap}], got {s:?}"),
            });
        }
        if self.params.vehicle == Vehicle::Buoy && (s[Q] != 0.0 || s[THETA] != 0.0 || s[M2] != 0.0) {
            return Err(Error::InvalidOption {
                name: "state".into(),
                message: "the buoy has no pitch and one tank: q, theta and m2 must be 0".into(),
            });
        }
        let mut l = self.lane(i);
        (l.heave_velocity, l.pitch_rate, l.pitch, l.depth, l.ballast1, l.ballast2) =
            (s[W], s[Q], s[THETA], s[Z], s[M1], s[M2]);
        self.store_lane(i, &l);
        Ok(())
    }

    /// Target depth of environment i's episode (m).
    pub fn target_depth(&self, i: usize) -> Result<f64> {
        self.check_env(i)?;
        Ok(self.lane(i).target_depth)
    }

    /// Elapsed episode time of environment i (s).
    pub fn time(&self, i: usize) -> Result<f64> {
        self.check_env(i)?;
        Ok(self.lane(i).time)
    }

    /// Whether environment i's last step went non-finite (it was then kept at its last finite
    /// state and its episode terminated).
    pub fn fault(&self, i: usize) -> Result<bool> {
        self.check_env(i)?;
        Ok(self.lane(i).fault != 0.0)
    }

    /// Fill `out` with every environment's [`BatchEnv::fault`] flag.
    pub fn faults(&self, out: &mut [bool]) -> Result<()> {
        if out.len() != self.num_envs {
            return Err(Error::Shape {
                name: "faults".into(),
                expected: self.num_envs.to_string(),
                got: out.len().to_string(),
            });
        }
        let fault = Field::fault as usize * BLOCK;
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = self.data[(i / BLOCK) * BLOCK_LEN + fault + i % BLOCK] != 0.0;
        }
        Ok(())
    }

    /// Total pump energy of environment i's episode so far (J).
    pub fn episode_energy(&self, i: usize) -> Result<f64> {
        self.check_env(i)?;
        Ok(self.lane(i).energy_total)
    }

    /// Reset the environments where `mask` is true. `seeds[i] = Some(s)` restarts environment
    /// i's stream at seed s; `None` continues its stream. Writes those environments'
    /// observation rows into `obs` (n x obs_dim) and leaves the other rows untouched.
    pub fn reset(&mut self, mask: &[bool], seeds: &[Option<u64>], obs: &mut [f32]) -> Result<()> {
        let n = self.num_envs;
        let dim = self.obs_dim();
        if mask.len() != n {
            return Err(Error::Shape {
                name: "reset_mask".into(),
                expected: n.to_string(),
                got: mask.len().to_string(),
            });
        }
        if seeds.len() != n {
            return Err(Error::Shape {
                name: "seeds".into(),
                expected: n.to_string(),
                got: seeds.len().to_string(),
            });
        }
        if obs.len() != n * dim {
            return Err(Error::Shape {
                name: "obs".into(),
                expected: (n * dim).to_string(),
                got: obs.len().to_string(),
            });
        }
        for i in 0..n {
            if !mask[i] {
                continue;
            }
            if let Some(seed) = seeds[i] {
                self.rngs[i] = rng::stream(seed);
            }
            let mut lane = Lane::default();
            let truth = {
                let rng = &mut self.rngs[i];
                draw_episode(&self.params, rng, &mut lane);
                Truth::default()
            };
            let readings = sensors::read(
                &mut self.rngs[i],
                &self.params.sensors,
                lane.noise_scale,
                &biases_of(&lane),
                &truth,
            );
            write_obs(
                &self.params,
                &self.pump,
                &lane,
                &readings,
                &mut obs[i * dim..(i + 1) * dim],
            );
            self.store_lane(i, &lane);
        }
        Ok(())
    }

    /// Step every environment by one control period under `actions` (n x tanks pump commands
    /// in [-1, 1]; values outside are clipped, NaN or infinite ones are refused before anything
    /// changes). Fills `out`; allocates nothing.
    pub fn step(&mut self, actions: &[f64], out: StepBuffers<'_>) -> Result<()> {
        self.step_where(actions, None, out)
    }

    /// As [`BatchEnv::step`], but with `active = Some(mask)` only the environments where
    /// `mask[i]` is true advance: the others keep their state and random stream, and their rows
    /// of `out` are left untouched (their actions are still checked). This is what a vector env
    /// needs for Gymnasium's next-step autoreset, where a finished environment is reset instead
    /// of stepped.
    pub fn step_where(&mut self, actions: &[f64], active: Option<&[bool]>, out: StepBuffers<'_>) -> Result<()> {
        let n = self.num_envs;
        let tanks = self.tanks();
        let dim = self.obs_dim();
        if actions.len() != n * tanks {
            return Err(Error::Shape {
                name: "actions".into(),
                expected: format!("{} ({n} environments x {tanks} pumps)", n * tanks),
                got: actions.len().to_string(),
            });
        }
        if let Some(k) = actions.iter().position(|a| !a.is_finite()) {
            return Err(Error::NonFiniteAction {
                env: k / tanks,
                pump: k % tanks,
                value: actions[k],
            });
        }
        if let Some(mask) = active {
            if mask.len() != n {
                return Err(Error::Shape {
                    name: "active".into(),
                    expected: n.to_string(),
                    got: mask.len().to_string(),
                });
            }
        }
        out.check(n, dim, tanks)?;
        match &self.plant {
            Plant::Auv(d) => {
                let k = Kernel {
                    dynamics: d.as_ref(),
                    params: &self.params,
                    pump: &self.pump,
                    substeps: self.params.substeps(),
                };
                run(
                    &k,
                    self.pool.as_ref(),
                    self.threads,
                    &mut self.data,
                    &mut self.rngs,
                    actions,
                    active,
                    out,
                    n,
                    dim,
                    tanks,
                );
            }
            Plant::Buoy(d) => {
                let k = Kernel {
                    dynamics: d,
                    params: &self.params,
                    pump: &self.pump,
                    substeps: self.params.substeps(),
                };
                run(
                    &k,
                    self.pool.as_ref(),
                    self.threads,
                    &mut self.data,
                    &mut self.rngs,
                    actions,
                    active,
                    out,
                    n,
                    dim,
                    tanks,
                );
            }
        }
        Ok(())
    }

    /// Everything needed to continue bit-identically, as JSON.
    pub fn snapshot(&self) -> String {
        let snap = Snapshot {
            params: self.params.clone(),
            num_envs: self.num_envs,
            threads: self.threads,
            data: self.data.clone(),
            rngs: self.rngs.clone(),
        };
        serde_json::to_string(&snap).expect("snapshot serialises")
    }

    /// Rebuild a batch from [`BatchEnv::snapshot`].
    pub fn restore(json: &str) -> Result<Self> {
        let snap: Snapshot = serde_json::from_str(json).map_err(|e| Error::Snapshot(e.to_string()))?;
        let mut env = BatchEnv::new(snap.params, snap.num_envs, 0)?;
        if snap.data.len() != env.data.len() || snap.rngs.len() != env.rngs.len() {
            return Err(Error::Snapshot("data length does not match num_envs".into()));
        }
        env.data = snap.data;
        env.rngs = snap.rngs;
        env.set_threads(snap.threads)?;
        Ok(env)
    }
}

fn biases_of(l: &Lane) -> Biases {
    Biases {
        depth: l.bias_depth,
        heave_velocity: l.bias_heave_velocity,
        pitch: l.bias_pitch,
        pitch_rate: l.bias_pitch_rate,
        ballast_scale: [l.ballast_scale1, l.ballast_scale2],
        pump_flow: [l.flow_bias1, l.flow_bias2],
    }
}

/// Fresh episode: state at the surface, neutrally ballasted, at rest; the per-episode draws in a
/// fixed order (target, randomisation, current, payload, sensor biases).
fn draw_episode(p: &Params, rng: &mut Stream, lane: &mut Lane) {
    *lane = Lane::default();
    lane.target_depth = match p.episode.target_depth_range {
        Some(range) => rng::uniform_in(rng, range),
        None => p.episode.target_depth,
    };
    let drag_coefficient = match p.vehicle {
        Vehicle::Auv => p.hydrodynamics.drag_coefficient,
        Vehicle::Buoy => p.buoy.drag_coefficient,
    };
    let r = &p.randomization;
    if r.enabled {
        lane.drag_coefficient = drag_coefficient * rng::uniform_in(rng, r.drag_scale);
        lane.cg_z = rng::uniform_in(rng, r.cg_z);
        lane.trim_mass = p.mass.trim_mass + rng::uniform_in(rng, r.trim_mass);
        lane.water_density = rng::uniform_in(rng, r.water_density);
        lane.noise_scale = rng::uniform_in(rng, r.noise_scale);
    } else {
        lane.drag_coefficient = drag_coefficient;
        lane.cg_z = p.mass.cg_z;
        lane.trim_mass = p.mass.trim_mass;
        lane.water_density = p.water.density;
        lane.noise_scale = 1.0;
    }
    let c = &p.water.current;
    if c.enabled {
        lane.current_amplitude = rng::uniform_in(rng, c.amplitude);
        lane.current_omega = 2.0 * std::f64::consts::PI / rng::uniform_in(rng, c.period);
        lane.current_phase = 2.0 * std::f64::consts::PI * rng::uniform(rng);
    }
    let pl = &p.water.payload;
    if pl.enabled {
        lane.payload_mass = rng::uniform_in(rng, pl.mass);
        lane.payload_time = rng::uniform_in(rng, pl.release_time);
    }
    let b = sensors::draw_biases(rng, &p.sensors, lane.noise_scale);
    lane.bias_depth = b.depth;
    lane.bias_heave_velocity = b.heave_velocity;
    lane.bias_pitch = b.pitch;
    lane.bias_pitch_rate = b.pitch_rate;
    lane.ballast_scale1 = b.ballast_scale[0];
    lane.ballast_scale2 = b.ballast_scale[1];
    lane.flow_bias1 = b.pump_flow[0];
    lane.flow_bias2 = b.pump_flow[1];
}

#[inline]
fn scaled(x: f64, scale: f64) -> f32 {
    (x / scale).clamp(-1.0, 1.0) as f32
}

/// The observation row from readings (sensor mode) or from the lane's true state (state mode).
fn write_obs(p: &Params, pump: &Pump, lane: &Lane, readings: &Readings, row: &mut [f32]) {
    let o = &p.observation;
    let r = match o.mode {
        ObservationMode::Sensors => *readings,
        ObservationMode::State => Readings {
            depth: lane.depth,
            heave_velocity: lane.heave_velocity,
            pitch: lane.pitch,
            pitch_rate: lane.pitch_rate,
            ballast: [lane.ballast1, lane.ballast2],
            pump_flow: [lane.flow1, lane.flow2],
        },
    };
    let cap = pump.capacity;
    let qmax = pump.max_flow;
    row[0] = scaled(r.depth - lane.target_depth, o.depth_error_scale);
    row[1] = scaled(r.depth, o.depth_scale);
    row[2] = scaled(r.heave_velocity, o.heave_velocity_scale);
    match p.vehicle {
        Vehicle::Auv => {
            row[3] = scaled(r.pitch, o.pitch_scale);
            row[4] = scaled(r.pitch_rate, o.pitch_rate_scale);
            row[5] = scaled(r.ballast[0], cap);
            row[6] = scaled(r.ballast[1], cap);
            row[7] = scaled(r.pump_flow[0], qmax);
            row[8] = scaled(r.pump_flow[1], qmax);
        }
        Vehicle::Buoy => {
            row[3] = scaled(r.ballast[0], cap);
            row[4] = scaled(r.pump_flow[0], qmax);
        }
    }
}

/// Split the batch into contiguous block ranges, one per thread, and step each.
#[allow(clippy::too_many_arguments)]
fn run<D: Dynamics>(
    k: &Kernel<'_, D>,
    pool: Option<&rayon::ThreadPool>,
    threads: usize,
    data: &mut [f64],
    rngs: &mut [Stream],
    actions: &[f64],
    active: Option<&[bool]>,
    out: StepBuffers<'_>,
    n: usize,
    dim: usize,
    tanks: usize,
) {
    match pool {
        Some(pool) if blocks_for(n) > 1 => {
            pool.install(|| split(k, threads, data, rngs, actions, active, out, n, dim, tanks))
        }
        _ => step_range(k, data, rngs, actions, active, out, n, dim, tanks),
    }
}

#[allow(clippy::too_many_arguments)]
fn split<D: Dynamics>(
    k: &Kernel<'_, D>,
    parts: usize,
    data: &mut [f64],
    rngs: &mut [Stream],
    actions: &[f64],
    active: Option<&[bool]>,
    out: StepBuffers<'_>,
    n: usize,
    dim: usize,
    tanks: usize,
) {
    let blocks = blocks_for(n);
    if parts <= 1 || blocks <= 1 {
        return step_range(k, data, rngs, actions, active, out, n, dim, tanks);
    }
    let left_parts = parts / 2;
    let left_blocks = (blocks * left_parts / parts).max(1);
    let left_envs = left_blocks * BLOCK;
    let (d0, d1) = data.split_at_mut(left_blocks * BLOCK_LEN);
    let (r0, r1) = rngs.split_at_mut(left_envs);
    let (a0, a1) = actions.split_at(left_envs * tanks);
    let (o0, o1) = out.split_at(left_envs, dim, tanks);
    let (m0, m1) = match active {
        Some(m) => {
            let (m0, m1) = m.split_at(left_envs);
            (Some(m0), Some(m1))
        }
        None => (None, None),
    };
    rayon::join(
        || split(k, left_parts, d0, r0, a0, m0, o0, left_envs, dim, tanks),
        || split(k, parts - left_parts, d1, r1, a1, m1, o1, n - left_envs, dim, tanks),
    );
}

/// Blocks with at most this many running lanes take the scalar path ([`step_lane`]).
const SCALAR_LANES: usize = 2;

/// The widest vector extension the block kernel may use, chosen once at run time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simd {
    /// The baseline build (SSE2 on x86-64).
    Portable,
    /// 256-bit vectors (x86-64 AVX2).
    Avx2,
    /// 512-bit vectors (x86-64 AVX-512F): a 16-lane block is two registers per field.
    Avx512,
}

/// 0: not yet detected; otherwise 1 + the [`Simd`] index.
static SIMD: AtomicU8 = AtomicU8::new(0);
/// Set by [`force_portable_kernel`].
static FORCE_PORTABLE: AtomicBool = AtomicBool::new(false);

fn detect_simd() -> Simd {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return Simd::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return Simd::Avx2;
        }
    }
    Simd::Portable
}

/// The vector extension the stepper uses on this machine. Only plain IEEE additions,
/// multiplications, divisions and comparisons are generated (no fused multiply-add: Rust never
/// contracts), so every choice gives the same bits; the choice only changes the speed.
pub fn simd() -> Simd {
    if FORCE_PORTABLE.load(Ordering::Relaxed) {
        return Simd::Portable;
    }
    match SIMD.load(Ordering::Relaxed) {
        0 => {
            let s = detect_simd();
            SIMD.store(1 + s as u8, Ordering::Relaxed);
            s
        }
        2 => Simd::Avx2,
        3 => Simd::Avx512,
        _ => Simd::Portable,
    }
}

/// Run the baseline (portable) kernel even where a wider one is available; for tests and
/// benchmarks that compare the two. Process-wide.
#[doc(hidden)]
pub fn force_portable_kernel(on: bool) {
    FORCE_PORTABLE.store(on, Ordering::Relaxed);
}

/// Step environments [0, n) of a contiguous range (local indices), block by block, with the
/// widest kernel the CPU has.
#[allow(clippy::too_many_arguments)]
fn step_range<D: Dynamics>(
    k: &Kernel<'_, D>,
    data: &mut [f64],
    rngs: &mut [Stream],
    actions: &[f64],
    active: Option<&[bool]>,
    out: StepBuffers<'_>,
    n: usize,
    dim: usize,
    tanks: usize,
) {
    match simd() {
        // SAFETY: the CPU has the feature (run-time detection in `simd`).
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { step_range_avx512(k, data, rngs, actions, active, out, n, dim, tanks) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2 => unsafe { step_range_avx2(k, data, rngs, actions, active, out, n, dim, tanks) },
        _ => step_range_inline(k, data, rngs, actions, active, out, n, dim, tanks),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn step_range_avx2<D: Dynamics>(
    k: &Kernel<'_, D>,
    data: &mut [f64],
    rngs: &mut [Stream],
    actions: &[f64],
    active: Option<&[bool]>,
    out: StepBuffers<'_>,
    n: usize,
    dim: usize,
    tanks: usize,
) {
    step_range_inline(k, data, rngs, actions, active, out, n, dim, tanks)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn step_range_avx512<D: Dynamics>(
    k: &Kernel<'_, D>,
    data: &mut [f64],
    rngs: &mut [Stream],
    actions: &[f64],
    active: Option<&[bool]>,
    out: StepBuffers<'_>,
    n: usize,
    dim: usize,
    tanks: usize,
) {
    step_range_inline(k, data, rngs, actions, active, out, n, dim, tanks)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_range_inline<D: Dynamics>(
    k: &Kernel<'_, D>,
    data: &mut [f64],
    rngs: &mut [Stream],
    actions: &[f64],
    active: Option<&[bool]>,
    mut out: StepBuffers<'_>,
    n: usize,
    dim: usize,
    tanks: usize,
) {
    for (b, block) in data.chunks_exact_mut(BLOCK_LEN).enumerate() {
        let first = b * BLOCK;
        if first >= n {
            return;
        }
        let lanes = (n - first).min(BLOCK);
        let mut run = [false; BLOCK];
        for (l, r) in run.iter_mut().enumerate().take(lanes) {
            *r = active.is_none_or(|m| m[first + l]);
        }
        step_block(
            k,
            block,
            &mut rngs[first..first + lanes],
            actions,
            &run,
            &mut out,
            first,
            dim,
            tanks,
        );
    }
}

/// One control step of the lanes of a block where `run` is set. The physics of all lanes
/// advances together (the RK4 loops run over lanes); pumps, sensors and outputs go lane by lane.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_block<D: Dynamics>(
    k: &Kernel<'_, D>,
    block: &mut [f64],
    rngs: &mut [Stream],
    actions: &[f64],
    run: &[bool; BLOCK],
    out: &mut StepBuffers<'_>,
    first: usize,
    dim: usize,
    tanks: usize,
) {
    // One or two environments: the scalar path, which skips the 16-lane arrays.
    if run.iter().filter(|&&r| r).count() <= SCALAR_LANES {
        for l in 0..BLOCK {
            if run[l] {
                step_lane(k, block, l, &mut rngs[l], actions, out, first + l, dim, tanks);
            }
        }
        return;
    }
    let p = k.params;
    let dt = p.timing.physics_step;
    let cap = p.vbs.tank_capacity;
    let water = k.dynamics.water();
    let mut lane = [Lane::default(); BLOCK];
    let mut s = [[0.0; LANES]; 6];
    let mut pumps = [[PumpState::default(); BLOCK]; 2];
    let mut cmd = [[0.0; BLOCK]; 2];
    let mut c = BlockConditions::default();
    let mut t0 = [0.0; BLOCK];
    let mut payload_mass = [0.0; BLOCK];
    let mut payload_time = [0.0; BLOCK];
    for l in 0..BLOCK {
        if !run[l] {
            continue;
        }
        let ln = Lane::load(block, l);
        [s[W][l], s[Q][l], s[THETA][l], s[Z][l], s[M1][l], s[M2][l]] = [
            ln.heave_velocity,
            ln.pitch_rate,
            ln.pitch,
            ln.depth,
            ln.ballast1,
            ln.ballast2,
        ];
        pumps[0][l] = PumpState {
            flow: ln.flow1,
            valve: ln.valve1,
            switch_left: ln.switch_left1,
            switch_to: ln.switch_to1,
        };
        pumps[1][l] = PumpState {
            flow: ln.flow2,
            valve: ln.valve2,
            switch_left: ln.switch_left2,
            switch_to: ln.switch_to2,
        };
        for t in 0..tanks {
            cmd[t][l] = actions[(first + l) * tanks + t].clamp(-1.0, 1.0);
        }
        c.drag_coefficient[l] = ln.drag_coefficient;
        c.cg_z[l] = ln.cg_z;
        c.trim_mass[l] = ln.trim_mass;
        c.water_density[l] = ln.water_density;
        c.current_amplitude[l] = ln.current_amplitude;
        c.current_omega[l] = ln.current_omega;
        c.current_phase[l] = ln.current_phase;
        t0[l] = ln.steps * p.timing.control_period;
        payload_mass[l] = ln.payload_mass;
        payload_time[l] = ln.payload_time;
        lane[l] = ln;
    }
    // The physics runs over lanes 0..count only: a lone environment costs one lane, not a block.
    let count = run.iter().rposition(|&r| r).map_or(0, |l| l + 1);
    let (start_state, start_pumps) = (s, pumps);
    let mut energy = [0.0; BLOCK];
    let count = count.min(BLOCK);
    for j in 0..k.substeps {
        let mut t = [0.0; LANES];
        let mut pressure = [0.0; LANES];
        let mut moved = [[0.0; LANES]; 2];
        let mut flow = [[0.0; LANES]; 2];
        for l in 0..count {
            t[l] = t0[l] + j as f64 * dt;
            c.released_mass[l] = if payload_mass[l] > 0.0 && t[l] >= payload_time[l] {
                payload_mass[l]
            } else {
                0.0
            };
        }
        // The first RK4 stage comes before the pumps (its flow rows are filled in below): the
        // pump sees the pressure at mid-step, z + dt/2 zdot with the whole depth rate (pitch
        // included), so its pressure limit is second-order accurate in the physics step.
        let mut k1 = [[0.0; LANES]; 6];
        k.dynamics.derivatives_block(&c, &s, &flow, &t, &mut k1, count);
        let mut pressure_end = [0.0; LANES];
        let mut floor = [0.0; LANES];
        for l in 0..count {
            pressure[l] = water.pressure(c.water_density[l], s[Z][l] + 0.5 * dt * k1[Z][l]);
            pressure_end[l] = water.pressure(c.water_density[l], s[Z][l] + dt * k1[Z][l]);
            floor[l] = k.pump.expel_limit(pressure[l]);
        }
        // The valve and slew phases: a lane loop for the pumps that only slew (most of them, most
        // of the time), then lane by lane for those whose valve is switching or must switch. The
        // limits and the power are lane loops.
        for tank in 0..D::TANKS {
            let mut slews = [false; BLOCK];
            for l in 0..count {
                let st = &mut pumps[tank][l];
                slews[l] = k.pump.only_slews(st, cmd[tank][l]);
                let (water, flow) = k.pump.slew(st.flow, cmd[tank][l] * k.pump.max_flow, floor[l], dt);
                // 0.0 + water: what `phases` returns (its sum starts at zero), bit for bit.
                moved[tank][l] = if slews[l] { 0.0 + water } else { 0.0 };
                st.flow = if slews[l] { flow } else { st.flow };
            }
            for l in 0..BLOCK {
                if run[l] && !slews[l] {
                    moved[tank][l] = k.pump.phases(&mut pumps[tank][l], cmd[tank][l], floor[l], dt);
                }
            }
        }
        for tank in 0..D::TANKS {
            for l in 0..count {
                let (end_flow, mean) = k.pump.limit(
                    pumps[tank][l].flow,
                    moved[tank][l],
                    s[M1 + tank][l],
                    pressure[l],
                    pressure_end[l],
                    dt,
                );
                pumps[tank][l].flow = end_flow;
                flow[tank][l] = mean;
                k1[M1 + tank][l] = mean;
                energy[l] += k.pump.power(mean, pressure[l], c.water_density[l]) * dt;
            }
        }
        rk4_block_from(k.dynamics, &c, &mut s, &k1, &flow, &t, dt, cap, count);
    }
    let mut normals = [[0.0; LANES]; 8];
    sensors::reading_normals_block(rngs, run, &p.sensors, &mut normals);
    for l in 0..BLOCK {
        if !run[l] {
            continue;
        }
        let i = first + l;
        let state = [s[W][l], s[Q][l], s[THETA][l], s[Z][l], s[M1][l], s[M2][l]];
        let start = [
            start_state[W][l],
            start_state[Q][l],
            start_state[THETA][l],
            start_state[Z][l],
            start_state[M1][l],
            start_state[M2][l],
        ];
        finish_and_write(
            k,
            block,
            l,
            &mut lane[l],
            &std::array::from_fn(|j| normals[j][l]),
            (state, [pumps[0][l], pumps[1][l]], energy[l]),
            (start, [start_pumps[0][l], start_pumps[1][l]]),
            out,
            i,
            dim,
            tanks,
        );
    }
}

/// After the physics of lane `l` (environment `i`): finish it, store it back into its block and
/// write its rows of the outputs.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn finish_and_write<D: Dynamics>(
    k: &Kernel<'_, D>,
    block: &mut [f64],
    l: usize,
    ln: &mut Lane,
    normals: &[f64; 8],
    end: (State, [PumpState; 2], f64),
    start: (State, [PumpState; 2]),
    out: &mut StepBuffers<'_>,
    i: usize,
    dim: usize,
    tanks: usize,
) {
    let p = k.params;
    let row = finish_lane(k, ln, normals, end, start);
    ln.store(block, l);
    write_obs(p, k.pump, ln, &row.readings, &mut out.obs[i * dim..(i + 1) * dim]);
    out.reward[i] = row.reward;
    out.terminated[i] = row.terminated;
    out.truncated[i] = row.truncated;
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
    out.step_energy[i] = row.energy;
    out.depth_error[i] = ln.depth - ln.target_depth;
    out.reward_depth[i] = row.reward_terms[0];
    out.reward_energy[i] = row.reward_terms[1];
    out.reward_pitch[i] = row.reward_terms[2];
}

/// One control step of lane `l` alone, with the scalar model: the same arithmetic as the block
/// path (the block derivatives equal the scalar ones bit for bit, and [`rk4_block_from`] is
/// [`rk4_step_from`] lane by lane), without the block's 16-lane arrays. For blocks with one or two
/// running lanes (a single environment, the last block of a batch, a masked step).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_lane<D: Dynamics>(
    k: &Kernel<'_, D>,
    block: &mut [f64],
    l: usize,
    rng: &mut Stream,
    actions: &[f64],
    out: &mut StepBuffers<'_>,
    i: usize,
    dim: usize,
    tanks: usize,
) {
    let p = k.params;
    let dt = p.timing.physics_step;
    let cap = p.vbs.tank_capacity;
    let water = k.dynamics.water();
    let mut ln = Lane::load(block, l);
    let mut s = [
        ln.heave_velocity,
        ln.pitch_rate,
        ln.pitch,
        ln.depth,
        ln.ballast1,
        ln.ballast2,
    ];
    let mut pumps = [
        PumpState {
            flow: ln.flow1,
            valve: ln.valve1,
            switch_left: ln.switch_left1,
            switch_to: ln.switch_to1,
        },
        PumpState {
            flow: ln.flow2,
            valve: ln.valve2,
            switch_left: ln.switch_left2,
            switch_to: ln.switch_to2,
        },
    ];
    let mut cmd = [0.0; 2];
    for t in 0..tanks {
        cmd[t] = actions[i * tanks + t].clamp(-1.0, 1.0);
    }
    let mut c = Conditions {
        drag_coefficient: ln.drag_coefficient,
        cg_z: ln.cg_z,
        trim_mass: ln.trim_mass,
        water_density: ln.water_density,
        current_amplitude: ln.current_amplitude,
        current_omega: ln.current_omega,
        current_phase: ln.current_phase,
        released_mass: 0.0,
    };
    let t0 = ln.steps * p.timing.control_period;
    let start = (s, pumps);
    let mut energy = 0.0;
    for j in 0..k.substeps {
        let t = t0 + j as f64 * dt;
        c.released_mass = if ln.payload_mass > 0.0 && t >= ln.payload_time {
            ln.payload_mass
        } else {
            0.0
        };
        let mut flow = [0.0; 2];
        // As in the block: the first stage, then the pumps at the mid-step pressure.
        let mut k1 = k.dynamics.derivatives(&c, &s, &flow, t);
        let pressure = water.pressure(ln.water_density, s[Z] + 0.5 * dt * k1[Z]);
        let pressure_end = water.pressure(ln.water_density, s[Z] + dt * k1[Z]);
        for tank in 0..D::TANKS {
            flow[tank] = k
                .pump
                .advance(&mut pumps[tank], cmd[tank], s[M1 + tank], pressure, pressure_end, dt);
            k1[M1 + tank] = flow[tank];
            energy += k.pump.power(flow[tank], pressure, ln.water_density) * dt;
        }
        rk4_step_from(k.dynamics, &c, &mut s, &k1, &flow, t, dt, cap);
    }
    let normals = sensors::reading_normals(rng, &p.sensors);
    finish_and_write(
        k,
        block,
        l,
        &mut ln,
        &normals,
        (s, pumps, energy),
        start,
        out,
        i,
        dim,
        tanks,
    );
}

/// Results of one lane's step besides its new state.
struct Row {
    readings: Readings,
    reward: f64,
    reward_terms: [f64; 3],
    energy: f64,
    terminated: bool,
    truncated: bool,
}

/// After the physics: the fault check, the clock, the lane's new state, the sensor readings and
/// the reward. `end` is (state, pumps, energy) after the step, `start` (state, pumps) before it.
#[inline]
fn finish_lane<D: Dynamics>(
    k: &Kernel<'_, D>,
    lane: &mut Lane,
    normals: &[f64; 8],
    end: (State, [PumpState; 2], f64),
    start: (State, [PumpState; 2]),
) -> Row {
    let p = k.params;
    let (mut s, mut pumps, mut energy) = end;
    // Never hand back a non-finite state: keep the last finite one, flag the fault and end the
    // episode (parameters that make the RK4 step unstable are the usual cause).
    let fault = !(s.iter().all(|x| x.is_finite()) && energy.is_finite());
    if fault {
        (s, pumps, energy) = (start.0, start.1, 0.0);
    }
    lane.fault = if fault { 1.0 } else { 0.0 };
    lane.steps += 1.0;
    lane.time = lane.steps * p.timing.control_period;
    (
        lane.heave_velocity,
        lane.pitch_rate,
        lane.pitch,
        lane.depth,
        lane.ballast1,
        lane.ballast2,
    ) = (s[W], s[Q], s[THETA], s[Z], s[M1], s[M2]);
    (lane.flow1, lane.valve1, lane.switch_left1, lane.switch_to1) =
        (pumps[0].flow, pumps[0].valve, pumps[0].switch_left, pumps[0].switch_to);
    (lane.flow2, lane.valve2, lane.switch_left2, lane.switch_to2) =
        (pumps[1].flow, pumps[1].valve, pumps[1].switch_left, pumps[1].switch_to);
    lane.energy_total += energy;

    let truth = Truth {
        depth: s[Z],
        heave_velocity: s[W],
        pitch: s[THETA],
        pitch_rate: s[Q],
        ballast: [s[M1], s[M2]],
        pump_flow: [pumps[0].flow, pumps[1].flow],
    };
    let readings = sensors::read_with(normals, &p.sensors, lane.noise_scale, &biases_of(lane), &truth);
    let rw = &p.reward;
    let terms = [
        rw.depth_weight * (s[Z] - lane.target_depth).abs() / rw.depth_scale,
        rw.energy_weight * energy / rw.energy_scale,
        rw.pitch_weight * s[THETA].abs() / rw.pitch_scale,
    ];
    Row {
        readings,
        reward: -(terms[0] + terms[1] + terms[2]),
        reward_terms: terms,
        energy,
        terminated: fault || s[Z] >= p.episode.crush_depth,
        truncated: lane.time >= p.episode.max_time - 1e-9,
    }
}
