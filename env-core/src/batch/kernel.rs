//! The step kernels: one control step of the running lanes of a block, either all lanes together
//! (the block path: the RK4 loops run over lanes and vectorise) or lane by lane (the scalar path,
//! for blocks with one or two running lanes). Both do the same arithmetic in the same order, so
//! they give the same bits (tests compare them, and lone environments with batched ones).
// Lane loops index several arrays in step so that they vectorise.
#![allow(clippy::needless_range_loop)]

use super::episode::{measured, note_readings, start_episode, EpisodeDraws, Goal};
use super::output::{write_info, Dims, StepAccount, StepBuffers};
use super::parallel::Chunk;
use crate::layout::{Lane, BLOCK, BLOCK_LEN};
use crate::model::{
    rk4_block_from, rk4_step_from, BlockConditions, BlockStart, Dynamics, Start, State, StepSpec, LANES, M1, M2, Q,
    THETA, W, Z,
};
use crate::objectives;
use crate::observation::{Measured, Scales};
use crate::params::{ActionMode, Params};
use crate::pump::{Pump, PumpState};
use crate::sensors::{self, Readings, Truth};

/// What the kernel needs besides the per-environment data; shared read-only by all threads.
pub(crate) struct Kernel<'p, D: Dynamics> {
    pub dynamics: &'p D,
    pub params: &'p Params,
    pub pump: &'p Pump,
    pub scales: Scales,
    /// RK4 steps per control step.
    pub substeps: usize,
    pub dims: Dims,
    /// The largest per-step cost of each objective (SI units).
    pub cost_bounds: [f64; objectives::COUNT],
    /// Each objective's cost on a terminating step (SI units).
    pub termination_costs: [f64; objectives::COUNT],
    /// The objectives' scales (SI units).
    pub objective_scales: [f64; objectives::COUNT],
    /// The tuned LQG's filter, when the action mode or the observation uses it.
    pub estimator: Option<&'p crate::estimator::Estimator>,
}

impl<'p, D: Dynamics> Kernel<'p, D> {
    pub fn new(dynamics: &'p D, params: &'p Params, pump: &'p Pump) -> Self {
        Kernel {
            dynamics,
            params,
            pump,
            scales: Scales::new(params),
            substeps: params.substeps(),
            dims: Dims {
                obs_dim: crate::observation::obs_dim(params),
                tanks: params.tanks(),
            },
            cost_bounds: params.objective_bounds(),
            termination_costs: params.termination_costs(),
            objective_scales: params.objective_scales(),
            estimator: crate::estimator::in_use(params),
        }
    }

    /// Environment `i`'s pump commands and the command in effect (docs/model.md section 12):
    /// its action clipped to [-1, 1], smoothed by `command_weight` when that is below 1. In flow
    /// mode the pump commands are the command in effect. In the set-point modes it sets each
    /// tank's ballast target (a fraction of the capacity) and the ballast loop asks for the flow
    /// that moves `ballast_gain` of the measured error in one control period, or none within
    /// the dead band.
    #[inline(always)]
    fn pump_commands(&self, lane: &Lane, actions: &[f64], i: usize) -> ([f64; 2], [f64; 2]) {
        let tanks = self.dims.tanks;
        let a = &self.params.action;
        let mut action = [0.0; 2];
        let last = [lane.last_command1, lane.last_command2];
        for t in 0..tanks {
            action[t] = actions[i * tanks + t].clamp(-1.0, 1.0);
            // Branch rather than always blend: c + 1 (a - c) is not always a in floating point,
            // and a weight of 1 must leave the command as given, bit for bit.
            if a.command_weight < 1.0 {
                action[t] = last[t] + a.command_weight * (action[t] - last[t]);
            }
        }
        let cap = self.params.vbs.tank_capacity;
        let shape = |x: f64| shape_setpoint(x, a.setpoint_exponent);
        let setpoints = match a.mode {
            ActionMode::Flow => return (action, action),
            ActionMode::Residual => {
                // Validated: the residual mode has an estimator (and so the kernel runs it).
                let Some(e) = self.estimator else {
                    return ([0.0; 2], action);
                };
                let lqg = e.command(&lane.estimate(), self.pump.max_flow);
                let mut cmd = [0.0; 2];
                for t in 0..tanks {
                    cmd[t] = (lqg[t] + a.residual_scale * action[t]).clamp(-1.0, 1.0);
                }
                return (cmd, action);
            }
            ActionMode::Ballast => [shape(action[0]) * cap, shape(action[1]) * cap],
            ActionMode::HeaveTrim => {
                let (heave, trim) = (shape(action[0]), shape(action[1]));
                [
                    (heave + trim).clamp(-1.0, 1.0) * cap,
                    (heave - trim).clamp(-1.0, 1.0) * cap,
                ]
            }
        };
        let measured = [lane.measured_ballast1, lane.measured_ballast2];
        let per_period = self.pump.max_flow * self.params.timing.control_period;
        let mut cmd = [0.0; 2];
        for t in 0..tanks {
            let error = setpoints[t] - measured[t];
            if error.abs() > a.ballast_deadband {
                cmd[t] = (a.ballast_gain * error / per_period).clamp(-1.0, 1.0);
            }
        }
        (cmd, action)
    }
}

/// sign(x) |x|^exponent for a set-point action x in [-1, 1], by repeated multiplication so that
/// the bits do not depend on the platform's `pow` (exponent 1 returns x itself).
#[inline(always)]
pub(crate) fn shape_setpoint(x: f64, exponent: u32) -> f64 {
    let magnitude = x.abs();
    let mut shaped = x;
    for _ in 1..exponent {
        shaped *= magnitude;
    }
    shaped
}

/// Blocks with at most this many running lanes take the scalar path ([`step_lane`]).
const SCALAR_LANES: usize = 2;

/// Step the chunk's environments block by block. Inlined into each of the dispatch's
/// target-feature wrappers, so each gets its own code generation.
#[inline(always)]
pub(crate) fn step_chunk_inline<D: Dynamics>(k: &Kernel<'_, D>, mut chunk: Chunk<'_>) {
    let n = chunk.envs;
    for b in 0..chunk.data.len() / BLOCK_LEN {
        let first = b * BLOCK;
        if first >= n {
            return;
        }
        let lanes = (n - first).min(BLOCK);
        let mut run = [false; BLOCK];
        for (l, r) in run.iter_mut().enumerate().take(lanes) {
            *r = chunk.active.is_none_or(|m| m[first + l]) && !chunk.reset.is_some_and(|m| m[first + l]);
        }
        step_block(k, &mut chunk, b, &run);
        if let Some(reset) = chunk.reset {
            for l in 0..lanes {
                if reset[first + l] {
                    reset_lane(k, &mut chunk, b, l);
                }
            }
        }
    }
}

/// Start a new episode in lane `l` of block `b` instead of stepping it (the next-step
/// autoreset): what `BatchEnv::reset` does for it with no seed (its stream continues), and its
/// rows of the outputs: the first observation, the reset's info row (no step behind it, so
/// energy and reward terms 0), reward 0, neither terminated nor truncated.
#[inline(never)]
fn reset_lane<D: Dynamics>(k: &Kernel<'_, D>, chunk: &mut Chunk<'_>, b: usize, l: usize) {
    let i = b * BLOCK + l;
    let dim = k.dims.obs_dim;
    let out = &mut chunk.out;
    let lane = start_episode(
        k.params,
        &k.scales,
        &mut chunk.rngs[i],
        Goal::default(),
        &mut out.obs[i * dim..(i + 1) * dim],
    );
    out.reward[i] = 0.0;
    out.terminated[i] = false;
    out.truncated[i] = false;
    write_info(out, i, k.dims.tanks, &lane, &StepAccount::default());
    lane.store(&mut chunk.data[b * BLOCK_LEN..(b + 1) * BLOCK_LEN], l);
}

/// A lane's step before it is finished: the state, pumps and energy after the physics, and the
/// state and pumps before it (kept if the physics went non-finite).
struct Advanced {
    state: State,
    pumps: [PumpState; 2],
    energy: f64,
    start_state: State,
    start_pumps: [PumpState; 2],
    /// The agent's action, clipped to [-1, 1].
    action: [f64; 2],
    /// The pump commands of the step (in [-1, 1] of the maximum flow).
    command: [f64; 2],
}

/// One control step of the lanes of block `b` where `run` is set. The physics of all lanes
/// advances together (the RK4 loops run over lanes); pumps, sensors and outputs go lane by lane.
#[inline(always)]
fn step_block<D: Dynamics>(k: &Kernel<'_, D>, chunk: &mut Chunk<'_>, b: usize, run: &[bool; BLOCK]) {
    // One or two environments: the scalar path, which skips the block-wide arrays.
    if run.iter().filter(|&&r| r).count() <= SCALAR_LANES {
        for l in 0..BLOCK {
            if run[l] {
                step_lane(k, chunk, b, l);
            }
        }
        return;
    }
    let first = b * BLOCK;
    let block = &mut chunk.data[b * BLOCK_LEN..(b + 1) * BLOCK_LEN];
    let p = k.params;
    let dt = p.timing.physics_step;
    let cap = p.vbs.tank_capacity;
    let water = k.dynamics.water();
    let mut s = [[0.0; LANES]; 6];
    let mut pumps = [[PumpState::default(); BLOCK]; 2];
    let mut cmd = [[0.0; BLOCK]; 2];
    let mut action = [[0.0; 2]; BLOCK];
    let mut c = BlockConditions::default();
    let mut t0 = [0.0; BLOCK];
    let mut payload_mass = [0.0; BLOCK];
    let mut payload_time = [0.0; BLOCK];
    for l in 0..BLOCK {
        if !run[l] {
            continue;
        }
        let ln = Lane::load(block, l);
        let state = ln.plant_state();
        for j in 0..6 {
            s[j][l] = state[j];
        }
        [pumps[0][l], pumps[1][l]] = ln.pumps();
        let (commands, clipped) = k.pump_commands(&ln, chunk.actions, first + l);
        [cmd[0][l], cmd[1][l]] = commands;
        action[l] = clipped;
        let draws = EpisodeDraws::of(&ln);
        c.set_lane(l, &draws.conditions);
        t0[l] = ln.steps * p.timing.control_period;
        payload_mass[l] = draws.payload_mass;
        payload_time[l] = draws.payload_time;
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
            c.released_mass[l] = EpisodeDraws::released_mass(payload_mass[l], payload_time[l], t[l]);
        }
        // The first RK4 stage comes before the pumps (its flow rows are filled in below): the
        // pump sees the pressure at mid-step, z + dt/2 zdot with the whole depth rate (pitch
        // included), so its pressure limit is second-order accurate in the physics step.
        let mut k1 = [[0.0; LANES]; 6];
        k.dynamics.derivatives_block(&c, &s, &flow, &t, &mut k1, count);
        let mut pressure_end = [0.0; LANES];
        // The expelling limits of the head at mid-step (the floor the phases clip at) and at
        // the end of the step, once for both pumps.
        let mut floor = [0.0; LANES];
        let mut end_floor = [0.0; LANES];
        for l in 0..count {
            pressure[l] = water.pressure(c.water_density[l], s[Z][l] + 0.5 * dt * k1[Z][l]);
            pressure_end[l] = water.pressure(c.water_density[l], s[Z][l] + dt * k1[Z][l]);
            floor[l] = k.pump.expel_limit(pressure[l]);
            end_floor[l] = k.pump.expel_limit(pressure_end[l]);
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
                let (end_flow, mean) = k.pump.limit_with(
                    pumps[tank][l].flow,
                    moved[tank][l],
                    s[M1 + tank][l],
                    floor[l],
                    end_floor[l],
                    dt,
                );
                pumps[tank][l].flow = end_flow;
                flow[tank][l] = mean;
                k1[M1 + tank][l] = mean;
                energy[l] += k.pump.power(mean, pressure[l], c.water_density[l]) * dt;
            }
        }
        let start = BlockStart {
            k1: &k1,
            flow: &flow,
            t: &t,
        };
        rk4_block_from(k.dynamics, &c, &mut s, start, StepSpec { dt, cap }, count);
    }
    let mut normals = [[0.0; LANES]; 8];
    let lanes = (chunk.envs - first).min(BLOCK);
    sensors::reading_normals_block(&mut chunk.rngs[first..first + lanes], run, &p.sensors, &mut normals);
    // Each lane's finish and its rows of the outputs; then the fine observation entries (two
    // tanh per lane, each a chain of two divisions) in lane loops, then the observation rows.
    let mut measured = [Measured::default(); BLOCK];
    let mut ratios = [[0.0; LANES]; 2];
    for l in 0..BLOCK {
        if !run[l] {
            continue;
        }
        let advanced = Advanced {
            state: std::array::from_fn(|j| s[j][l]),
            pumps: [pumps[0][l], pumps[1][l]],
            energy: energy[l],
            start_state: std::array::from_fn(|j| start_state[j][l]),
            start_pumps: [start_pumps[0][l], start_pumps[1][l]],
            action: action[l],
            command: [cmd[0][l], cmd[1][l]],
        };
        // Loaded again rather than kept from the start of the step, which keeps a block of
        // lanes (13 KB) off the stack; the first load reads only the fields the physics needs.
        // (Measured neutral, 1.01x; splitting this loop in two, the finish and then the
        // outputs, ran 0.96x.)
        let mut ln = Lane::load(block, l);
        measured[l] = finish_and_write(
            k,
            &mut ln,
            &std::array::from_fn(|j| normals[j][l]),
            advanced,
            &mut chunk.out,
            first + l,
        );
        [ratios[0][l], ratios[1][l]] = k.scales.fine_ratios(&measured[l]);
        ln.store(block, l);
    }
    let mut fine = [[0.0; LANES]; 2];
    for j in 0..2 {
        for l in 0..count {
            fine[j][l] = crate::tanh::tanh(ratios[j][l]);
        }
    }
    let dim = k.dims.obs_dim;
    for l in 0..count {
        if run[l] {
            let i = first + l;
            k.scales.scale_into_with_fine(
                &measured[l],
                &[fine[0][l], fine[1][l]],
                &mut chunk.out.obs[i * dim..(i + 1) * dim],
            );
        }
    }
}

/// One control step of lane `l` of block `b` alone, with the scalar model: the same arithmetic
/// as the block path (the block derivatives equal the scalar ones bit for bit, and
/// [`rk4_block_from`] is [`rk4_step_from`] lane by lane), without the block-wide arrays.
/// For blocks with one or two running lanes (a single environment, the last block of a batch, a
/// masked step).
#[inline(always)]
fn step_lane<D: Dynamics>(k: &Kernel<'_, D>, chunk: &mut Chunk<'_>, b: usize, l: usize) {
    let i = b * BLOCK + l;
    let block = &mut chunk.data[b * BLOCK_LEN..(b + 1) * BLOCK_LEN];
    let p = k.params;
    let dt = p.timing.physics_step;
    let cap = p.vbs.tank_capacity;
    let water = k.dynamics.water();
    let mut ln = Lane::load(block, l);
    let mut s = ln.plant_state();
    let mut pumps = ln.pumps();
    let (cmd, action) = k.pump_commands(&ln, chunk.actions, i);
    let draws = EpisodeDraws::of(&ln);
    let mut c = draws.conditions;
    let t0 = ln.steps * p.timing.control_period;
    let (start_state, start_pumps) = (s, pumps);
    let mut energy = 0.0;
    for j in 0..k.substeps {
        let t = t0 + j as f64 * dt;
        c.released_mass = EpisodeDraws::released_mass(draws.payload_mass, draws.payload_time, t);
        let mut flow = [0.0; 2];
        // As in the block: the first stage, then the pumps at the mid-step pressure.
        let mut k1 = k.dynamics.derivatives(&c, &s, &flow, t);
        let pressure = water.pressure(c.water_density, s[Z] + 0.5 * dt * k1[Z]);
        let pressure_end = water.pressure(c.water_density, s[Z] + dt * k1[Z]);
        for tank in 0..D::TANKS {
            flow[tank] = k
                .pump
                .advance(&mut pumps[tank], cmd[tank], s[M1 + tank], pressure, pressure_end, dt);
            k1[M1 + tank] = flow[tank];
            energy += k.pump.power(flow[tank], pressure, c.water_density) * dt;
        }
        rk4_step_from(
            k.dynamics,
            &c,
            &mut s,
            Start {
                k1: &k1,
                flow: &flow,
                t,
            },
            StepSpec { dt, cap },
        );
    }
    let normals = sensors::reading_normals(&mut chunk.rngs[i], &p.sensors);
    let advanced = Advanced {
        state: s,
        pumps,
        energy,
        start_state,
        start_pumps,
        action,
        command: cmd,
    };
    let m = finish_and_write(k, &mut ln, &normals, advanced, &mut chunk.out, i);
    let dim = k.dims.obs_dim;
    k.scales.scale_into(&m, &mut chunk.out.obs[i * dim..(i + 1) * dim]);
    ln.store(block, l);
}

/// After the physics of environment `i` (its lane `ln`): finish it and write its rows of the
/// outputs but the observation; returns what the observation row shows (the caller scales it
/// in). The caller stores the lane back into its block.
#[inline(always)]
fn finish_and_write<D: Dynamics>(
    k: &Kernel<'_, D>,
    ln: &mut Lane,
    normals: &[f64; 8],
    advanced: Advanced,
    out: &mut StepBuffers<'_>,
    i: usize,
) -> Measured {
    let command = advanced.command;
    let row = finish_lane(k, ln, normals, advanced);
    out.reward[i] = row.reward;
    out.terminated[i] = row.terminated;
    out.truncated[i] = row.truncated;
    write_info(out, i, k.dims.tanks, ln, &row.account);
    let mut m = measured(k.params, ln, &row.readings);
    if let Some(e) = k.estimator {
        // The LQG's step: predict over the step's commands, then correct by what the new
        // observation row shows.
        let prior = e.predict(&ln.estimate(), &command, k.pump.max_flow);
        let post = e.correct(prior, &e.measurement(&k.scales, &m));
        ln.set_estimate(&post);
        m.estimate = post;
    }
    m
}

/// Results of one lane's step besides its new state.
struct Row {
    readings: Readings,
    reward: f64,
    account: StepAccount,
    terminated: bool,
    truncated: bool,
}

/// After the physics: the fault check, the clock, the lane's new state, the sensor readings and
/// the reward.
#[inline(always)]
fn finish_lane<D: Dynamics>(k: &Kernel<'_, D>, lane: &mut Lane, normals: &[f64; 8], a: Advanced) -> Row {
    let p = k.params;
    let (mut s, mut pumps, mut energy) = (a.state, a.pumps, a.energy);
    // Never hand back a non-finite state: keep the last finite one, flag the fault and end the
    // episode (parameters that make the RK4 step unstable are the usual cause).
    let fault = !(s.iter().all(|x| x.is_finite()) && energy.is_finite());
    if fault {
        (s, pumps, energy) = (a.start_state, a.start_pumps, 0.0);
    }
    lane.fault = if fault { 1.0 } else { 0.0 };
    lane.steps += 1.0;
    lane.time = lane.steps * p.timing.control_period;
    lane.set_plant_state(&s);
    lane.set_pumps(&pumps);
    lane.energy_total += energy;
    [lane.last_command1, lane.last_command2] = a.action;

    let truth = Truth {
        depth: s[Z],
        heave_velocity: s[W],
        pitch: s[THETA],
        pitch_rate: s[Q],
        ballast: [s[M1], s[M2]],
        pump_flow: [pumps[0].flow, pumps[1].flow],
    };
    let draws = EpisodeDraws::of(lane);
    let readings = sensors::read_with(normals, &p.sensors, draws.noise_scale, &draws.biases, &truth);
    note_readings(p, lane, &readings, true);
    let terminated = fault || s[Z] >= p.episode.crush_depth || s[THETA].abs() >= p.episode.pitch_limit;
    // The objectives' costs (docs/model.md section 12), each at most its bound, so that the
    // termination cost outweighs any survivor's episode in every objective; the bounds never
    // bind before the terminating step.
    let band = p.reward.arrival_band;
    let depth_error = s[Z] - lane.target_depth;
    let arrived = objectives::arrived(lane.arrived != 0.0, depth_error, band);
    lane.arrived = if arrived { 1.0 } else { 0.0 };
    let mut costs = objectives::step_costs(
        arrived,
        depth_error,
        energy,
        band,
        p.timing.control_period,
        &k.cost_bounds,
    );
    if terminated {
        for (c, t) in costs.iter_mut().zip(k.termination_costs) {
            *c += t;
        }
    }
    let scaled = objectives::scaled(&costs, &k.objective_scales);
    let weights = lane.weights();
    let termination = if terminated {
        objectives::weighted(&weights, &objectives::scaled(&k.termination_costs, &k.objective_scales))
    } else {
        0.0
    };
    Row {
        readings,
        reward: -objectives::weighted(&weights, &scaled),
        account: StepAccount {
            energy,
            vector_reward: scaled.map(|x| -x),
            termination,
        },
        terminated,
        truncated: lane.time >= p.episode.max_time - 1e-9,
    }
}
