//! The reward, observation and action definitions for learning (docs/model.md section 12):
//! termination never pays, the learning entries of the observation, and the ballast loop.

mod common;
use common::{quiet_auv, One};
use env_core::objectives::COUNT;
use env_core::params::{ActionMode, ObservationMode};
use env_core::rng::{stream, uniform, Stream};
use env_core::{BatchEnv, Params, StepOutput};

/// One episode's rewards (the scalar reward and each objective's entry of the vector reward)
/// and how it ended.
struct Episode {
    rewards: Vec<f64>,
    vector: [Vec<f64>; COUNT],
    terminated: bool,
}

/// Run `n` episodes of `p` to their end under random piecewise-constant commands (each
/// environment holds a level for a random number of steps, around its own random bias), with
/// random targets. A third of the environments command both tanks alike and mostly expel (they
/// mostly survive, near the surface), a third command both alike and mostly flood (they sink
/// or hover), a third command the tanks independently (they pitch over or wander).
fn random_episodes(p: Params, n: usize, seed: u64) -> Vec<Episode> {
    let mut env = BatchEnv::new(p.clone(), n, seed).unwrap();
    let mut rng: Stream = stream(seed ^ 0x5eed);
    let crush = p.episode.crush_depth;
    let targets: Vec<Option<f64>> = (0..n).map(|_| Some(crush * (0.05 + 0.6 * uniform(&mut rng)))).collect();
    let mut obs = vec![0.0; n * env.obs_dim()];
    env.reset_to(&vec![true; n], &vec![None; n], Some(&targets), &mut obs)
        .unwrap();
    let tanks = env.tanks();
    let bias: Vec<[f64; 2]> = (0..n)
        .map(|_| [uniform(&mut rng) * 2.0 - 1.0, uniform(&mut rng) * 2.0 - 1.0])
        .collect();
    let mut level = vec![[0.0; 2]; n];
    let mut hold = vec![0usize; n];
    let mut episodes: Vec<Episode> = (0..n)
        .map(|_| Episode {
            rewards: vec![],
            vector: Default::default(),
            terminated: false,
        })
        .collect();
    let mut running = vec![true; n];
    let mut out = StepOutput::new(&env);
    let mut actions = vec![0.0; n * tanks];
    while running.iter().any(|&r| r) {
        for i in 0..n {
            if hold[i] == 0 {
                hold[i] = 5 + (uniform(&mut rng) * 100.0) as usize;
                let u = uniform(&mut rng);
                match i % 3 {
                    0 => level[i] = [-1.0 + 1.1 * u; 2],
                    1 => level[i] = [-0.3 + 1.3 * u; 2],
                    _ => {
                        for t in 0..2 {
                            let x = bias[i][t] + 1.5 * (uniform(&mut rng) * 2.0 - 1.0);
                            level[i][t] = x.clamp(-1.0, 1.0);
                        }
                    }
                }
            }
            hold[i] -= 1;
            for t in 0..tanks {
                actions[i * tanks + t] = level[i][t];
            }
        }
        env.step_where(&actions, Some(&running), out.buffers()).unwrap();
        for i in 0..n {
            if !running[i] {
                continue;
            }
            episodes[i].rewards.push(out.reward[i]);
            for j in 0..COUNT {
                episodes[i].vector[j].push(out.vector_reward[i * COUNT + j]);
            }
            if out.terminated[i] || out.truncated[i] {
                episodes[i].terminated = out.terminated[i];
                running[i] = false;
            }
        }
    }
    episodes
}

/// Discounted return from step `t` on.
fn return_from(rewards: &[f64], t: usize, gamma: f64) -> f64 {
    rewards[t.min(rewards.len())..]
        .iter()
        .rev()
        .fold(0.0, |g, r| r + gamma * g)
}

/// Termination never pays, for the scalar reward and for each objective's entry of the vector
/// reward alike: `rewards(e)` picks which of an episode's reward series is checked, `bound` is
/// its largest per-step cost on a surviving step.
fn check_never_pays(
    episodes: &[Episode],
    horizon: usize,
    bound: f64,
    what: &str,
    rewards: impl Fn(&Episode) -> &[f64],
) {
    let (ended, survived): (Vec<_>, Vec<_>) = episodes.iter().partition(|e| e.terminated);
    assert!(
        ended.len() >= 3 && survived.len() >= 3,
        "the sample needs both kinds: {} terminated, {} survived",
        ended.len(),
        survived.len()
    );
    assert!(survived.iter().all(|e| rewards(e).len() == horizon));
    // Every per-step cost within its bound on surviving steps.
    for e in episodes {
        let r = rewards(e);
        let steps = if e.terminated { r.len() - 1 } else { r.len() };
        assert!(
            r[..steps].iter().all(|&r| -r <= bound * (1.0 + 1e-12) && r <= 0.0),
            "{what}: a step beyond its bound {bound}"
        );
    }
    // Undiscounted: the best terminated episode returns less than the worst survivor.
    let best_ended = ended
        .iter()
        .map(|e| return_from(rewards(e), 0, 1.0))
        .fold(f64::MIN, f64::max);
    let worst_survivor = survived
        .iter()
        .map(|e| return_from(rewards(e), 0, 1.0))
        .fold(f64::MAX, f64::min);
    assert!(best_ended < worst_survivor, "{what}: {best_ended} >= {worst_survivor}");
    // Discounted, for every gamma a user may train with: at the step an episode terminates, what
    // it gets from there on is less than what any surviving episode gets from that step on.
    for gamma in [0.9, 0.99, 0.995, 0.999, 1.0] {
        for e in &ended {
            let t = rewards(e).len() - 1;
            let ending = return_from(rewards(e), t, gamma);
            for s in &survived {
                let going_on = return_from(rewards(s), t, gamma);
                assert!(
                    ending < going_on,
                    "{what}, gamma {gamma}, step {t}: {ending} >= {going_on}"
                );
            }
        }
    }
}

fn check_termination_never_pays(p: Params, n: usize, seed: u64) {
    let episodes = random_episodes(p.clone(), n, seed);
    let horizon = p.horizon_steps() as usize;
    let scales = p.objective_scales();
    let bounds = p.objective_bounds();
    let w = p.reward.weights;
    let scalar_bound: f64 = (0..COUNT).map(|j| w[j] * bounds[j] / scales[j]).sum();
    check_never_pays(&episodes, horizon, scalar_bound, "scalar reward", |e| &e.rewards);
    for j in 0..COUNT {
        let name = env_core::objectives::NAMES[j];
        check_never_pays(&episodes, horizon, bounds[j] / scales[j], name, |e| &e.vector[j]);
    }
}

#[test]
fn termination_never_pays_on_the_auv_with_noise() {
    check_termination_never_pays(Params::auv(), 48, 11);
}

#[test]
fn termination_never_pays_with_randomisation_and_disturbances() {
    let mut p = Params::auv();
    p.randomization.enabled = true;
    p.water.pycnocline.enabled = true;
    p.water.current.enabled = true;
    p.water.payload.enabled = true;
    p.episode.max_time = 400.0;
    check_termination_never_pays(p, 48, 12);
}

#[test]
fn termination_never_pays_on_the_buoy_at_sea() {
    check_termination_never_pays(Params::buoy_sea(), 32, 13);
}

#[test]
fn the_termination_cost_is_the_horizon_plus_one_at_the_largest_step_cost() {
    let p = Params::auv();
    let [time, hover, energy] = p.objective_bounds();
    // By hand: one control period; the 1 m band squared over it; two pumps at 10 W + 6.5e5 Pa x
    // (5/60) kg/s / (1025 x 0.5) over 1 s.
    assert_eq!(time, 1.0);
    assert_eq!(hover, 1.0);
    let power = 10.0 + 6.5e5 * (5.0 / 60.0) / (1025.0 * 0.5);
    assert!((energy - 2.0 * power).abs() < 1e-9, "{energy}");
    assert_eq!(p.horizon_steps(), 1200);
    let costs = p.termination_costs();
    for (c, b) in costs.iter().zip([time, hover, energy]) {
        assert!((c - 1201.0 * b).abs() < 1e-9);
    }
    // The scalar cost at the default weights (all 1): each over its scale, summed.
    let scalar = p.termination_cost(&p.reward.weights);
    assert!(
        (scalar - 1201.0 * (1.0 + 1.0 + energy / 500.0)).abs() < 1e-9,
        "{scalar}"
    );
    let mut q = p.clone();
    q.reward.termination_cost = Some([50.0, 60.0, 70.0]);
    assert_eq!(q.termination_costs(), [50.0, 60.0, 70.0]);
    assert!((q.termination_cost(&[1.0, 0.0, 2.0]) - (50.0 + 2.0 * 70.0 / 500.0)).abs() < 1e-12);
}

#[test]
fn pitching_past_the_limit_ends_the_episode_with_the_termination_cost() {
    let p = quiet_auv();
    let cost = p.termination_cost(&p.reward.weights);
    let limit = p.episode.pitch_limit;
    let mut one = One::new(p);
    // Flood the forward tank, empty the aft one: the vehicle pitches over.
    for _ in 0..600 {
        one.step(&[1.0, -1.0]);
        if one.out.terminated[0] {
            break;
        }
    }
    assert!(one.out.terminated[0], "pitch {} rad", one.out.pitch[0]);
    assert!(one.out.pitch[0].abs() >= limit && one.depth() < 100.0);
    assert_eq!(one.out.reward_termination[0], cost);
    assert!(one.out.reward[0] <= -cost);
}

#[test]
fn the_learning_entries_match_hand_computed_values() {
    let mut p = quiet_auv();
    p.observation.mode = ObservationMode::Sensors;
    let o = p.observation.clone();
    let target = 3.0;
    let mut env = BatchEnv::new(p.clone(), 1, 0).unwrap();
    let mut obs = vec![0.0; env.obs_dim()];
    env.reset_to(&[true], &[None], Some(&[Some(target)]), &mut obs).unwrap();
    assert_eq!(obs.len(), 14);
    assert_eq!(obs[9], (-target / o.depth_error_fine_scale).tanh() as f32);
    assert_eq!(obs[11..14], [0.0, 0.0, 0.0]);
    let mut out = StepOutput::new(&env);
    let mut integral = 0.0;
    for k in 0..200 {
        let a = if k < 100 { [0.9, 1.7] } else { [-0.3, -0.35] };
        env.step(&a, out.buffers()).unwrap();
        let e = out.depth_error[0];
        if e.abs() < o.integral_band {
            integral = (integral + e * p.timing.control_period).clamp(-o.integral_limit, o.integral_limit);
        }
        let row = &out.obs;
        assert_eq!(row[0], (e / o.depth_error_scale).clamp(-1.0, 1.0) as f32, "step {k}");
        assert_eq!(row[9], (e / o.depth_error_fine_scale).tanh() as f32);
        assert_eq!(
            row[10],
            (out.heave_velocity[0] / o.heave_velocity_fine_scale).tanh() as f32
        );
        assert_eq!(row[11], a[0].clamp(-1.0, 1.0) as f32);
        assert_eq!(row[12], a[1].clamp(-1.0, 1.0) as f32);
        assert!((row[13] as f64 - integral / o.integral_limit).abs() < 1e-6, "step {k}");
    }
    assert!(integral != 0.0, "the test must pass through the band");
}

/// A quiet vehicle held at depth by `mode` set-points; returns per-step true ballast and flows.
fn ballast_run(mut p: Params, mode: ActionMode, action: [f64; 2], steps: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    p.action.mode = mode;
    p.episode.max_time = 1e4;
    let mut one = One::new(p);
    // Pin the vehicle at 30 m and level, so that only the tanks move (the loop sees the same
    // head all the time).
    let (mut ballast, mut flow) = (vec![], vec![]);
    for _ in 0..steps {
        let s = one.env.state(0).unwrap();
        one.env.set_state(0, [0.0, 0.0, 0.0, 30.0, s[4], s[5]]).unwrap();
        one.step(&action);
        ballast.push([one.out.ballast[0], one.out.ballast[1]]);
        flow.push([one.out.pump_flow[0], one.out.pump_flow[1]]);
    }
    (ballast, flow)
}

#[test]
fn the_ballast_loop_tracks_its_set_points_within_the_dead_band() {
    let p = quiet_auv();
    let cap = p.vbs.tank_capacity;
    let band = p.action.ballast_deadband;
    let (ballast, _) = ballast_run(p.clone(), ActionMode::Ballast, [0.6, -0.2], 120);
    let last = ballast.last().unwrap();
    assert!((last[0] - 0.6 * cap).abs() <= band + 1e-9, "{last:?}");
    assert!((last[1] + 0.2 * cap).abs() <= band + 1e-9, "{last:?}");
    // 1.5 kg at 5 kg/min is 18 s; with the valve delay and the slew, within 25 s.
    assert!((ballast[24][0] - 0.6 * cap).abs() <= band + 1e-9, "{:?}", ballast[24]);
    // Heave and trim: tank 1 tracks h + t, tank 2 h - t.
    let (ballast, _) = ballast_run(p.clone(), ActionMode::HeaveTrim, [0.3, 0.2], 120);
    let last = ballast.last().unwrap();
    assert!((last[0] - 0.5 * cap).abs() <= band + 1e-9, "{last:?}");
    assert!((last[1] - 0.1 * cap).abs() <= band + 1e-9, "{last:?}");
}

#[test]
fn the_ballast_loop_respects_the_tank_and_pump_limits() {
    let p = quiet_auv();
    let cap = p.vbs.tank_capacity;
    let (ballast, flow) = ballast_run(p.clone(), ActionMode::HeaveTrim, [0.0, 1.0], 120);
    for (b, f) in ballast.iter().zip(&flow) {
        assert!(b[0] <= cap + 1e-12 && b[1] >= -cap - 1e-12, "{b:?}");
        assert!(f[0].abs() <= p.vbs.max_flow + 1e-12 && f[1].abs() <= p.vbs.max_flow + 1e-12);
    }
    let last = ballast.last().unwrap();
    assert!((last[0] - cap).abs() < 1e-9 && (last[1] + cap).abs() < 1e-9, "{last:?}");
}

#[test]
fn the_ballast_loop_does_not_chatter_on_sensor_noise() {
    // Noise on: once settled, the pumps stay off on almost every step, with few reversals.
    let p = Params::auv();
    let (_, flow) = ballast_run(p.clone(), ActionMode::Ballast, [0.3, 0.3], 600);
    let settled = &flow[100..];
    let running = settled.iter().filter(|f| f[0] != 0.0 || f[1] != 0.0).count();
    assert!(
        running * 20 < settled.len(),
        "pumps ran on {running} of {} settled steps",
        settled.len()
    );
    // Without the dead band the same loop chases the noise.
    let mut q = p.clone();
    q.action.ballast_deadband = 0.0;
    let (_, flow) = ballast_run(q, ActionMode::Ballast, [0.3, 0.3], 600);
    let chasing = flow[100..].iter().filter(|f| f[0] != 0.0 || f[1] != 0.0).count();
    assert!(chasing > 4 * running.max(1), "{chasing} vs {running}");
}

#[test]
fn heave_trim_needs_two_tanks() {
    let mut p = Params::buoy();
    p.action.mode = ActionMode::HeaveTrim;
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("action.mode") && e.contains("two tanks"), "{e}");
    p.action.mode = ActionMode::Ballast;
    p.validate().unwrap();
}

#[test]
fn the_setpoint_exponent_shapes_the_set_points_by_an_odd_power() {
    // With exponent 3 the heave and trim set-points are sign(a) |a|^3 of the capacity: tank 1
    // tracks h^3 + t^3 and tank 2 h^3 - t^3, each within the dead band.
    let mut p = quiet_auv();
    p.action.setpoint_exponent = 3;
    let cap = p.vbs.tank_capacity;
    let band = p.action.ballast_deadband;
    let (ballast, _) = ballast_run(p.clone(), ActionMode::HeaveTrim, [0.8, -0.6], 150);
    let last = ballast.last().unwrap();
    let (h, t) = (0.8f64.powi(3), -(0.6f64.powi(3)));
    assert!((last[0] - (h + t) * cap).abs() <= band + 1e-9, "{last:?}");
    assert!((last[1] - (h - t) * cap).abs() <= band + 1e-9, "{last:?}");
    // Per tank, and the sign is kept: -0.7 empties to -0.343 of the capacity.
    let (ballast, _) = ballast_run(p.clone(), ActionMode::Ballast, [-0.7, 0.9], 150);
    let last = ballast.last().unwrap();
    assert!((last[0] + 0.343 * cap).abs() <= band + 1e-9, "{last:?}");
    assert!((last[1] - 0.729 * cap).abs() <= band + 1e-9, "{last:?}");
    // |a| = 1 still reaches the whole tank.
    let (ballast, _) = ballast_run(p.clone(), ActionMode::Ballast, [1.0, -1.0], 150);
    let last = ballast.last().unwrap();
    assert!((last[0] - cap).abs() < 1e-9 && (last[1] + cap).abs() < 1e-9, "{last:?}");
    // Near neutral the shaped set-point stays inside the dead band: a = 0.2 asks for
    // 0.008 x 2.5 kg = 0.02 kg, so the pumps never run.
    let (_, flow) = ballast_run(p, ActionMode::Ballast, [0.2, -0.2], 60);
    assert!(flow.iter().all(|f| f[0] == 0.0 && f[1] == 0.0), "a pump ran");
}

#[test]
fn exponent_one_is_the_linear_set_point_bit_for_bit() {
    let p = quiet_auv();
    let mut q = p.clone();
    q.action.setpoint_exponent = 1;
    let a = ballast_run(p, ActionMode::HeaveTrim, [0.37, -0.21], 80);
    let b = ballast_run(q, ActionMode::HeaveTrim, [0.37, -0.21], 80);
    assert_eq!(a, b);
}

#[test]
fn the_setpoint_exponent_is_validated() {
    let mut p = Params::auv();
    p.action.mode = ActionMode::HeaveTrim;
    for bad in [0, 6, 100] {
        p.action.setpoint_exponent = bad;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("action.setpoint_exponent") && e.contains("[1, 5]"), "{e}");
    }
    p.action.setpoint_exponent = 5;
    p.validate().unwrap();
    // Flow commands are not set-points: an exponent there is a mistake, not silently ignored.
    p.action.mode = ActionMode::Flow;
    p.action.setpoint_exponent = 3;
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("setpoint_exponent") && e.contains("flow"), "{e}");
    // A parameter file written before the field existed still loads, with the linear map.
    let mut tree: serde_json::Value = serde_json::to_value(Params::auv()).unwrap();
    tree["action"].as_object_mut().unwrap().remove("setpoint_exponent");
    let loaded: Params = serde_json::from_value(tree).unwrap();
    assert_eq!(loaded.action.setpoint_exponent, 1);
}

#[test]
fn the_command_weight_smooths_the_command_in_effect() {
    // c(t) = c(t-1) + w (clip(a(t)) - c(t-1)) from c = 0 at the reset, observed as
    // `last_command`; the same arithmetic here gives the same bits.
    for mode in [ActionMode::Flow, ActionMode::HeaveTrim] {
        let mut p = quiet_auv();
        p.action.mode = mode;
        p.action.command_weight = 0.3;
        let w = p.action.command_weight;
        let mut one = One::new(p);
        let mut c = [0.0f64; 2];
        for k in 0..40 {
            let a = if k < 20 { [0.9, 1.7] } else { [-0.4, -0.25] };
            one.step(&a);
            for t in 0..2 {
                c[t] += w * (a[t].clamp(-1.0, 1.0) - c[t]);
            }
            assert_eq!(one.out.obs[11..13], [c[0] as f32, c[1] as f32], "{mode:?} step {k}");
        }
    }
    // A constant action is reached geometrically: the set-points end where the unsmoothed
    // ones do, within the dead band.
    let mut p = quiet_auv();
    p.action.command_weight = 0.3;
    let cap = p.vbs.tank_capacity;
    let band = p.action.ballast_deadband;
    let (ballast, _) = ballast_run(p, ActionMode::HeaveTrim, [0.3, 0.2], 150);
    let last = ballast.last().unwrap();
    assert!((last[0] - 0.5 * cap).abs() <= band + 1e-9, "{last:?}");
    assert!((last[1] - 0.1 * cap).abs() <= band + 1e-9, "{last:?}");
}

#[test]
fn the_command_weight_damps_a_period_two_cycle_below_the_dead_band() {
    // Heave actions +-0.8 on alternate steps, cubic set-points. Unsmoothed, the set-point swings
    // by +-0.51 of the tank and the pumps run on about half the steps (each reversal waits for
    // the valve). With weight w the command settles
    // into a cycle of amplitude w a / (2 - w) (0.141 at w = 0.3): 0.0028 of the tank, inside
    // the dead band, so the pumps stop.
    let run = |w: f64| {
        let mut p = quiet_auv();
        p.action.mode = ActionMode::HeaveTrim;
        p.action.setpoint_exponent = 3;
        p.action.command_weight = w;
        p.episode.max_time = 1e4;
        let mut one = One::new(p);
        let (mut commands, mut running) = (vec![], 0);
        for k in 0..200 {
            let s = one.env.state(0).unwrap();
            one.env.set_state(0, [0.0, 0.0, 0.0, 30.0, s[4], s[5]]).unwrap();
            one.step(&[if k % 2 == 0 { 0.8 } else { -0.8 }, 0.0]);
            commands.push(one.out.obs[11] as f64);
            if k >= 100 && (one.out.pump_flow[0] != 0.0 || one.out.pump_flow[1] != 0.0) {
                running += 1;
            }
        }
        (commands, running)
    };
    let (_, running_raw) = run(1.0);
    assert!(
        running_raw > 40,
        "unsmoothed, the pumps ran on {running_raw} of 100 steps"
    );
    let (commands, running) = run(0.3);
    assert_eq!(running, 0, "smoothed, a pump ran on {running} of 100 steps");
    let amplitude = 0.3 * 0.8 / (2.0 - 0.3);
    for c in &commands[100..] {
        assert!((c.abs() - amplitude).abs() < 1e-6, "{c} against {amplitude}");
    }
}

#[test]
fn the_command_weight_keeps_a_batch_equal_to_lone_environments() {
    // The block path (a batch) and the scalar path (one environment) smooth alike, with noise.
    let mut p = Params::auv();
    p.action.mode = ActionMode::HeaveTrim;
    p.action.setpoint_exponent = 3;
    p.action.command_weight = 0.4;
    let n = 7;
    let mut batch = BatchEnv::new(p.clone(), n, 20).unwrap();
    let mut singles: Vec<One> = (0..n)
        .map(|i| {
            let env = BatchEnv::new(p.clone(), 1, 20 + i as u64).unwrap();
            let out = StepOutput::new(&env);
            One { env, out }
        })
        .collect();
    let mut out = StepOutput::new(&batch);
    for k in 0..60 {
        let a: Vec<f64> = (0..2 * n)
            .map(|j| (((j * 5 + k * 11) % 13) as f64 / 6.0 - 1.0) * 1.2)
            .collect();
        batch.step(&a, out.buffers()).unwrap();
        for (i, one) in singles.iter_mut().enumerate() {
            one.step(&a[2 * i..2 * i + 2]);
            let d = batch.obs_dim();
            assert_eq!(one.out.obs[..], out.obs[d * i..d * (i + 1)], "env {i} step {k}");
            assert_eq!(one.out.ballast[0].to_bits(), out.ballast[2 * i].to_bits());
        }
    }
}

#[test]
fn the_command_weight_is_validated() {
    let mut p = Params::auv();
    for bad in [0.0, -0.5, 1.5, f64::NAN, f64::INFINITY] {
        p.action.command_weight = bad;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("action.command_weight"), "{e}");
    }
    for good in [1e-3, 0.3, 1.0] {
        p.action.command_weight = good;
        p.validate().unwrap();
    }
    // A parameter file written before the field existed still loads, unsmoothed.
    let mut tree: serde_json::Value = serde_json::to_value(Params::auv()).unwrap();
    tree["action"].as_object_mut().unwrap().remove("command_weight");
    let loaded: Params = serde_json::from_value(tree).unwrap();
    assert_eq!(loaded.action.command_weight, 1.0);
}
