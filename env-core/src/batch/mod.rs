//! The batched stepper: N environments stepped together by one control period.
//!
//! - `mod.rs` (this file): the [`BatchEnv`] API: construction, reset, step, accessors,
//!   snapshots.
//! - [`output`]: the step's output buffers, generated from one list.
//! - [`episode`]: the per-episode draws and the observation row.
//! - [`parallel`]: the split of the batch into per-thread chunks.
//! - [`dispatch`]: the run-time choice of vector extension.
//! - [`kernel`]: the block and scalar step kernels.

pub mod dispatch;
mod episode;
mod kernel;
pub mod output;
mod parallel;

pub use dispatch::{force_portable_kernel, simd, Simd};
pub use output::{
    Dims, InfoColumn, StepBuffers, StepOutput, Width, INFO_KEYS, INFO_WIDTHS, PER_OBJECTIVE_KEYS, PER_TANK_KEYS,
};

use crate::auv::Auv;
use crate::buoy::Buoy;
use crate::error::{Error, Result};
use crate::layout::{blocks_for, Field, Lane, BLOCK, BLOCK_LEN};
use crate::model::{State, M1, M2, Q, THETA, Z};
use crate::objectives;
use crate::observation::{self, Scales};
use crate::params::{Params, Preference, Vehicle};
use crate::pump::Pump;
use crate::rng::{self, Stream};
use episode::{start_episode, Goal};
use kernel::Kernel;
use output::{write_info, StepAccount};
use parallel::Chunk;
use serde::{Deserialize, Serialize};

pub use observation::{AUV_OBS_DIM, BUOY_OBS_DIM};

/// What a reset may set per environment instead of drawing it ([`BatchEnv::reset_with`]):
/// `None` for a whole list, or per environment, leaves the draw.
#[derive(Debug, Clone, Copy, Default)]
pub struct Goals<'a> {
    /// Target depths (m).
    pub target_depths: Option<&'a [Option<f64>]>,
    /// Objective weights.
    pub weights: Option<&'a [Option<[f64; objectives::COUNT]>]>,
}

/// The plant behind a batch.
#[derive(Debug, Clone, PartialEq)]
pub enum Plant {
    Auv(Box<Auv>),
    Buoy(Buoy),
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
    pool: Option<Workers>,
}

/// A rayon pool and the process that started it.
struct Workers {
    pool: rayon::ThreadPool,
    pid: u32,
}

impl Workers {
    fn start(threads: usize) -> Result<Workers> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::InvalidOption {
                name: "threads".into(),
                message: format!("could not start {threads} threads: {e}"),
            })?;
        Ok(Workers {
            pool,
            pid: std::process::id(),
        })
    }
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
        observation::obs_dim(&self.params)
    }
    /// The per-environment widths of the outputs.
    pub fn dims(&self) -> Dims {
        Dims {
            obs_dim: self.obs_dim(),
            tanks: self.tanks(),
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
            Some(Workers::start(threads)?)
        } else {
            None
        };
        self.threads = threads;
        Ok(())
    }

    /// The worker pool for a step, started anew in a forked child: `fork()` copies only the
    /// calling thread, so the parent's workers do not exist there and a step that waited on
    /// them would hang (SB3's `SubprocVecEnv` with the fork start method, multiprocessing
    /// pools). The parent's pool is leaked in the child, not dropped: its locks may have been
    /// held by threads that are gone.
    fn refresh_workers(&mut self) -> Result<()> {
        if let Some(w) = &self.pool {
            if w.pid != std::process::id() {
                let fresh = Workers::start(self.threads)?;
                std::mem::forget(self.pool.replace(fresh));
            }
        }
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
        Ok(self.lane(i).plant_state())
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
        l.set_plant_state(&s);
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
        self.reset_to(mask, seeds, None, obs)
    }

    /// [`BatchEnv::reset`] with a goal: `targets[i] = Some(z)` sets environment i's target
    /// depth (m) for the new episode instead of `episode.target_depth` or the drawn one. The
    /// episode's random draws are made as without it (the target's draw is made and then
    /// replaced), so the rest of the episode (randomisation, current, payload, sensor errors) is
    /// the same with or without the goal. Each target must be finite and within
    /// [0, episode.crush_depth]; nothing changes if one is not.
    pub fn reset_to(
        &mut self,
        mask: &[bool],
        seeds: &[Option<u64>],
        targets: Option<&[Option<f64>]>,
        obs: &mut [f32],
    ) -> Result<()> {
        let goals = Goals {
            target_depths: targets,
            weights: None,
        };
        self.reset_with(mask, seeds, &goals, obs)
    }

    /// [`BatchEnv::reset_to`] with objective weights too: `goals.weights[i] = Some(w)` sets
    /// environment i's weights for the new episode (finite, non-negative, not all zero; only
    /// with `reward.preference = "simplex"`, where the observation shows them). Draws are made
    /// as without the goals. Nothing changes if a goal is refused.
    pub fn reset_with(
        &mut self,
        mask: &[bool],
        seeds: &[Option<u64>],
        goals: &Goals<'_>,
        obs: &mut [f32],
    ) -> Result<()> {
        let n = self.num_envs;
        if let Some(targets) = goals.target_depths {
            if targets.len() != n {
                return Err(Error::Shape {
                    name: "target_depth".into(),
                    expected: n.to_string(),
                    got: targets.len().to_string(),
                });
            }
            let crush = self.params.episode.crush_depth;
            for (i, z) in targets.iter().enumerate() {
                if let Some(z) = *z {
                    if !(z.is_finite() && (0.0..=crush).contains(&z)) {
                        return Err(Error::InvalidOption {
                            name: "target_depth".into(),
                            message: format!(
                                "must be finite and within [0, {crush}] m (episode.crush_depth), got {z} for \
                                 environment {i}"
                            ),
                        });
                    }
                }
            }
        }
        if let Some(weights) = goals.weights {
            if weights.len() != n {
                return Err(Error::Shape {
                    name: "weights".into(),
                    expected: n.to_string(),
                    got: weights.len().to_string(),
                });
            }
            for (i, w) in weights.iter().enumerate() {
                if let Some(w) = w {
                    if self.params.reward.preference == Preference::Fixed {
                        return Err(Error::InvalidOption {
                            name: "weights".into(),
                            message: "objective weights per episode need reward.preference \"simplex\" or \
                                      \"depth_energy\" (the observation shows them then); with \"fixed\" set \
                                      reward.weights"
                                .into(),
                        });
                    }
                    objectives::check_weights(&format!("weights of environment {i}"), w).map_err(|e| {
                        Error::InvalidOption {
                            name: "weights".into(),
                            message: e.to_string(),
                        }
                    })?;
                }
            }
        }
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
        let scales = Scales::new(&self.params);
        for i in 0..n {
            if !mask[i] {
                continue;
            }
            if let Some(seed) = seeds[i] {
                self.rngs[i] = rng::stream(seed);
            }
            let goal = Goal {
                target_depth: goals.target_depths.and_then(|t| t[i]),
                weights: goals.weights.and_then(|w| w[i]),
            };
            let lane = start_episode(
                &self.params,
                &scales,
                &mut self.rngs[i],
                goal,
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
        if let Some(mask) = active {
            self.check_mask("active", mask)?;
        }
        self.run_step(actions, active, None, out)
    }

    /// One step of Gymnasium's next-step autoreset, in one pass: the environments where
    /// `reset[i]` is true (those whose episode ended at the previous step) start a new episode
    /// instead of stepping, as [`BatchEnv::reset`] with no seed would start it (their streams
    /// continue); the others step under `actions`. The actions of the environments being reset
    /// are ignored, not even checked, as a `SyncVectorEnv`'s sub-environment never sees the
    /// action of the step that resets it. Every row of `out` is written: a reset environment
    /// gets its first observation, the info row [`BatchEnv::reset_info`] would give, reward 0
    /// and neither terminated nor truncated. The same bits as `step_where(actions, !reset)`
    /// followed by `reset(reset)`, for any thread count. Allocates nothing.
    pub fn step_autoreset(&mut self, actions: &[f64], reset: &[bool], out: StepBuffers<'_>) -> Result<()> {
        self.check_mask("reset", reset)?;
        self.run_step(actions, None, Some(reset), out)
    }

    fn check_mask(&self, name: &str, mask: &[bool]) -> Result<()> {
        if mask.len() != self.num_envs {
            return Err(Error::Shape {
                name: name.into(),
                expected: self.num_envs.to_string(),
                got: mask.len().to_string(),
            });
        }
        Ok(())
    }

    /// The step behind [`BatchEnv::step_where`] and [`BatchEnv::step_autoreset`], after their
    /// masks are checked: the actions (but those of environments being reset) are checked
    /// before anything changes.
    fn run_step(
        &mut self,
        actions: &[f64],
        active: Option<&[bool]>,
        reset: Option<&[bool]>,
        out: StepBuffers<'_>,
    ) -> Result<()> {
        let n = self.num_envs;
        let tanks = self.tanks();
        if actions.len() != n * tanks {
            return Err(Error::Shape {
                name: "actions".into(),
                expected: format!("{} ({n} environments x {tanks} pumps)", n * tanks),
                got: actions.len().to_string(),
            });
        }
        let ignored = |k: usize| reset.is_some_and(|r| r[k / tanks]);
        if let Some(k) = (0..actions.len()).find(|&k| !actions[k].is_finite() && !ignored(k)) {
            return Err(Error::NonFiniteAction {
                env: k / tanks,
                pump: k % tanks,
                value: actions[k],
            });
        }
        let dims = self.dims();
        out.check(n, dims)?;
        let threads = self.threads;
        self.refresh_workers()?;
        let pool = self.pool.as_ref().map(|w| &w.pool);
        let chunk = Chunk {
            data: &mut self.data,
            rngs: &mut self.rngs,
            actions,
            active,
            reset,
            out,
            envs: n,
        };
        match &self.plant {
            Plant::Auv(d) => parallel::run(
                &Kernel::new(d.as_ref(), &self.params, &self.pump),
                pool,
                self.threads,
                chunk,
            ),
            Plant::Buoy(d) => parallel::run(&Kernel::new(d, &self.params, &self.pump), pool, threads, chunk),
        }
        Ok(())
    }

    /// Write the info rows of the environments where `mask` is true from their current state,
    /// with no step behind it (energy and reward terms 0): what a reset reports.
    pub fn reset_info(&self, mask: &[bool], mut out: StepBuffers<'_>) -> Result<()> {
        let n = self.num_envs;
        if mask.len() != n {
            return Err(Error::Shape {
                name: "mask".into(),
                expected: n.to_string(),
                got: mask.len().to_string(),
            });
        }
        out.check(n, self.dims())?;
        for i in (0..n).filter(|&i| mask[i]) {
            write_info(&mut out, i, self.tanks(), &self.lane(i), &StepAccount::default());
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
