//! Closed-loop runs of a [`Policy`] on a [`BatchEnv`] and the step-response metrics of a dive.

use crate::error::{Error, Result};
use crate::policy::Policy;
use env_core::{BatchEnv, StepOutput};

/// True-state traces of one environment's episode, one entry per control step (after it).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub control_period: f64,
    pub target_depth: f64,
    pub time: Vec<f64>,
    pub depth: Vec<f64>,
    pub heave_velocity: Vec<f64>,
    pub pitch: Vec<f64>,
    pub ballast: Vec<[f64; 2]>,
    pub command: Vec<[f64; 2]>,
    pub step_energy: Vec<f64>,
    pub reward: Vec<f64>,
    pub terminated: bool,
}

/// Run every environment of `env` from a reset (seeds `seed + i`) for at most `steps` control
/// steps under `policy`; an environment's trace stops at its first termination or truncation.
/// (Allocates the traces; the stepping itself does not.)
pub fn run(env: &mut BatchEnv, policy: &mut dyn Policy, steps: usize, seed: u64) -> Result<Vec<Trace>> {
    let n = env.num_envs();
    if policy.num_envs() != n {
        return Err(Error::Shape {
            name: "policy.num_envs".into(),
            expected: n.to_string(),
            got: policy.num_envs().to_string(),
        });
    }
    let period = env.params().timing.control_period;
    let mut out = StepOutput::new(env);
    let seeds: Vec<Option<u64>> = (0..n).map(|i| Some(seed.wrapping_add(i as u64))).collect();
    env.reset(&vec![true; n], &seeds, &mut out.obs)?;
    policy.reset_all();
    let mut traces: Vec<Trace> = (0..n)
        .map(|i| Trace {
            control_period: period,
            target_depth: env.target_depth(i).unwrap_or(f64::NAN),
            ..Default::default()
        })
        .collect();
    let mut live = vec![true; n];
    let mut actions = vec![0.0; 2 * n];
    let mut obs = out.obs.clone();
    for _ in 0..steps {
        policy.act(&obs, &mut actions)?;
        env.step(&actions, out.buffers())?;
        obs.copy_from_slice(&out.obs);
        for i in 0..n {
            if !live[i] {
                continue;
            }
            let t = &mut traces[i];
            t.time.push(env.time(i)?);
            t.depth.push(out.depth[i]);
            t.heave_velocity.push(out.heave_velocity[i]);
            t.pitch.push(out.pitch[i]);
            t.ballast.push([out.ballast[2 * i], out.ballast[2 * i + 1]]);
            t.command.push([actions[2 * i], actions[2 * i + 1]]);
            t.step_energy.push(out.step_energy[i]);
            t.reward.push(out.reward[i]);
            if out.terminated[i] || out.truncated[i] {
                t.terminated = out.terminated[i];
                live[i] = false;
            }
        }
        if live.iter().all(|l| !l) {
            break;
        }
    }
    Ok(traces)
}

/// Step-response metrics of a dive from the surface to the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Deepest point beyond the target (m, >= 0).
    pub overshoot_m: f64,
    /// Deepest true depth (m).
    pub max_depth_m: f64,
    /// First time after which the depth stays within 0.5 m of the target (s); NaN if never.
    pub settling_time_s: f64,
    /// Mean depth error over the last `tail` seconds (m).
    pub steady_state_error_m: f64,
    /// RMS depth error after the first arrival within 1 m (m); NaN if never.
    pub depth_rmse_m: f64,
    /// Pump energy (Wh).
    pub energy_wh: f64,
    pub mean_abs_pitch_deg: f64,
    /// Changes of sign of either pump command (ignoring zeros).
    pub pump_reversals: usize,
    pub terminated: bool,
}

impl Trace {
    /// Metrics with the steady-state error averaged over the last `tail` seconds.
    pub fn metrics(&self, tail: f64) -> Metrics {
        let z = self.target_depth;
        let n = self.depth.len();
        let max_depth = self.depth.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let last_out = self.depth.iter().rposition(|d| (d - z).abs() > 0.5);
        let settling = match last_out {
            None => 0.0,
            Some(k) if k + 1 < n => self.time[k + 1],
            Some(_) => f64::NAN,
        };
        let k_tail = ((tail / self.control_period).round() as usize).clamp(1, n.max(1));
        let sse = if n == 0 {
            f64::NAN
        } else {
            self.depth[n - k_tail.min(n)..].iter().map(|d| d - z).sum::<f64>() / k_tail.min(n) as f64
        };
        let rmse = match self.depth.iter().position(|d| (d - z).abs() <= 1.0) {
            Some(k) => {
                let e = &self.depth[k..];
                (e.iter().map(|d| (d - z) * (d - z)).sum::<f64>() / e.len() as f64).sqrt()
            }
            None => f64::NAN,
        };
        let mut reversals = 0;
        for j in 0..2 {
            let mut last = 0.0f64;
            for c in &self.command {
                if c[j] != 0.0 {
                    if last != 0.0 && c[j].signum() != last.signum() {
                        reversals += 1;
                    }
                    last = c[j];
                }
            }
        }
        Metrics {
            overshoot_m: (max_depth - z).max(0.0),
            max_depth_m: max_depth,
            settling_time_s: settling,
            steady_state_error_m: sse,
            depth_rmse_m: rmse,
            energy_wh: self.step_energy.iter().sum::<f64>() / 3600.0,
            mean_abs_pitch_deg: self.pitch.iter().map(|p| p.abs()).sum::<f64>() / n.max(1) as f64 * 180.0
                / std::f64::consts::PI,
            pump_reversals: reversals,
            terminated: self.terminated,
        }
    }
}
