//! Water column and disturbances (docs/model.md section 7), and the observation, reward and episode
//! definitions.

mod common;
use common::{quiet_auv, One};
use env_core::auv::Auv;
use env_core::linearize::{equilibrium, nominal_conditions};
use env_core::model::{Dynamics, WaterColumn, W, Z};
use env_core::params::ObservationMode;
use env_core::{BatchEnv, Params, StepOutput};

#[test]
fn pycnocline_density_follows_the_tanh_profile() {
    let mut p = Params::auv();
    p.water.pycnocline.enabled = true;
    let water = WaterColumn::new(&p);
    assert_eq!(water.density(1025.0, 40.0), 1025.0);
    let expect = 1025.0 + 1.5 * (1.0f64).tanh();
    assert!((water.density(1025.0, 50.0) - expect).abs() < 1e-12);
    assert!((water.density(1025.0, 30.0) - (1025.0 - 1.5 * (1.0f64).tanh())).abs() < 1e-12);
}

#[test]
fn a_vehicle_trimmed_neutral_in_a_pycnocline_returns_to_its_layer() {
    // Denser water below pushes it back up, lighter water above lets it sink: a stable layer.
    let mut p = quiet_auv();
    p.water.pycnocline.enabled = true;
    p.episode.max_time = 1e5;
    let auv = Auv::new(&p);
    let eq = equilibrium(&p, &auv, 40.0).unwrap();
    let mut one = One::new(p);
    one.env.set_state(0, [0.0, 0.0, 0.0, 41.0, eq[4], eq[5]]).unwrap();
    let mut min_depth = f64::INFINITY;
    let mut max_depth: f64 = 0.0;
    for _ in 0..1500 {
        one.step(&[0.0, 0.0]);
        min_depth = min_depth.min(one.depth());
        max_depth = max_depth.max(one.depth());
    }
    assert!(min_depth < 40.0, "it rises through the layer centre: {min_depth}");
    assert!(max_depth <= 41.0 + 1e-9 && min_depth > 38.0, "{min_depth}..{max_depth}");
    assert!(
        (one.depth() - 40.0).abs() < 0.5,
        "settles near the layer: {}",
        one.depth()
    );
}

#[test]
fn a_compressible_hull_loses_buoyancy_with_depth_as_kappa_p_v() {
    let mut p = quiet_auv();
    p.water.hull_compressibility = 2e-10;
    let auv = Auv::new(&p);
    let c = nominal_conditions(&p);
    let z = 50.0;
    let wdot = auv.derivatives(&c, &[0.0, 0.0, 0.0, z, 0.0, 0.0], &[0.0; 2], 0.0)[W];
    let g = p.water.gravity;
    let pressure = p.water.density * g * z;
    let lost = p.water.density * auv.geometry.volume * 2e-10 * pressure; // kg
    let expect = auv.mass_matrix_inverse[0][0] * g * lost;
    assert!(
        wdot > 0.0 && (wdot - expect).abs() < 1e-12 * expect.max(1e-300) + 1e-18,
        "{wdot} vs {expect}"
    );
    // At the surface nothing is lost.
    let wdot0 = auv.derivatives(&c, &[0.0; 6], &[0.0; 2], 0.0)[W];
    assert_eq!(wdot0, 0.0);
}

#[test]
fn a_neutral_vehicle_is_dragged_along_by_a_steady_current() {
    // Quadratic drag on the relative velocity: (M) dw/dt = (1/2) rho C_D A (w_c - w)^2, so
    // w(t) = a - a / (1 + a k t) with k = rho C_D A / (2 M) (the pitch coupling is small).
    let mut p = quiet_auv();
    p.water.current.enabled = true;
    let auv = Auv::new(&p);
    let mut c = nominal_conditions(&p);
    let a = 0.04;
    c.current_amplitude = a;
    c.current_omega = 1e-9;
    c.current_phase = std::f64::consts::FRAC_PI_2;
    let mut s = [0.0, 0.0, 0.0, 40.0, 0.0, 0.0];
    let dt = 0.5;
    let area = auv.geometry.projected_area;
    let k = 0.5 * p.water.density * p.hydrodynamics.drag_coefficient * area * auv.mass_matrix_inverse[0][0];
    for step in 1..=6000 {
        env_core::model::rk4_step(&auv, &c, &mut s, &[0.0; 2], (step - 1) as f64 * dt, dt, 2.5);
        let t = step as f64 * dt;
        if step % 1000 == 0 {
            let expect = a - a / (1.0 + a * k * t);
            assert!((s[W] / expect - 1.0).abs() < 0.02, "t = {t}: w = {} vs {expect}", s[W]);
        }
    }
    assert!(s[W] > 0.9 * a);
    // And the sinusoidal current of the episode draws moves the vehicle both ways.
    let mut p = quiet_auv();
    p.water.current.enabled = true;
    p.water.current.amplitude = [0.05, 0.05];
    p.water.current.period = [300.0, 300.0];
    let mut one = One::new(p);
    one.env.set_state(0, [0.0, 0.0, 0.0, 40.0, 0.0, 0.0]).unwrap();
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for _ in 0..900 {
        one.step(&[0.0, 0.0]);
        lo = lo.min(one.out.heave_velocity[0]);
        hi = hi.max(one.out.heave_velocity[0]);
    }
    assert!(lo < -0.005 && hi > 0.005, "{lo}..{hi}");
}

#[test]
fn payload_release_mirrors_adding_the_same_mass() {
    // Releasing 1 kg at t = 10 s makes a neutral vehicle rise exactly as adding 1 kg makes it sink:
    // the model is odd in (w, q, theta) at U = 0.
    let mut p = quiet_auv();
    p.water.payload.enabled = true;
    p.water.payload.mass = [1.0, 1.0];
    p.water.payload.release_time = [10.0, 10.0];
    let mut rising = One::new(p);
    rising.env.set_state(0, [0.0, 0.0, 0.0, 50.0, 0.0, 0.0]).unwrap();
    let mut q = quiet_auv();
    q.mass.trim_mass = 1.0;
    let mut sinking = One::new(q);
    sinking.env.set_state(0, [0.0, 0.0, 0.0, 50.0, 0.0, 0.0]).unwrap();
    for k in 0..10 {
        rising.step(&[0.0, 0.0]);
        sinking.step(&[0.0, 0.0]);
        // The info reports the release from the step that ends at the release time (the next
        // step's physics has lost the mass).
        let released = if k == 9 { 1.0 } else { 0.0 };
        assert_eq!(rising.out.payload_released[0], released, "step {k}");
        assert_eq!(sinking.out.payload_released[0], 0.0);
    }
    assert_eq!(rising.depth(), 50.0, "nothing happens before the release");
    let sink_start = sinking.depth();
    // Restart the sinking one from 50 m so both start their motion at t = 10 s.
    sinking.env.set_state(0, [0.0, 0.0, 0.0, 50.0, 0.0, 0.0]).unwrap();
    let _ = sink_start;
    for _ in 0..100 {
        rising.step(&[0.0, 0.0]);
        sinking.step(&[0.0, 0.0]);
        let up = 50.0 - rising.depth();
        let down = sinking.depth() - 50.0;
        assert!((up - down).abs() < 1e-9 * down.max(1.0), "{up} vs {down}");
        assert!((rising.out.pitch[0] + sinking.out.pitch[0]).abs() < 1e-12);
    }
    assert!(50.0 - rising.depth() > 10.0);
}

#[test]
fn domain_randomisation_draws_each_episode_within_its_ranges() {
    let mut p = Params::auv();
    p.randomization.enabled = true;
    p.episode.target_depth_range = Some([20.0, 50.0]);
    let n = 64;
    let mut env = BatchEnv::new(p.clone(), n, 11).unwrap();
    let targets: Vec<f64> = (0..n).map(|i| env.target_depth(i).unwrap()).collect();
    assert!(targets.iter().all(|t| (20.0..=50.0).contains(t)));
    let spread = targets.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - targets.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 15.0, "targets barely vary: {spread}");
    // A randomised density makes the nominal vehicle heavy or light: some sink, some float.
    let mut out = StepOutput::new(&env);
    env.set_threads(2).unwrap();
    for i in 0..n {
        env.set_state(i, [0.0, 0.0, 0.0, 30.0, 0.0, 0.0]).unwrap();
    }
    for _ in 0..60 {
        env.step(&vec![0.0; 2 * n], out.buffers()).unwrap();
    }
    let deeper = out.depth.iter().filter(|&&z| z > 30.5).count();
    let shallower = out.depth.iter().filter(|&&z| z < 29.5).count();
    assert!(deeper > 5 && shallower > 5, "{deeper} deeper, {shallower} shallower");
    // A new episode draws again.
    let mut obs = vec![0.0; n * env.obs_dim()];
    env.reset(&vec![true; n], &vec![None; n], &mut obs).unwrap();
    let again: Vec<f64> = (0..n).map(|i| env.target_depth(i).unwrap()).collect();
    assert_ne!(targets, again);
}

#[test]
fn observations_are_scaled_clipped_and_state_mode_is_exact() {
    let mut p = quiet_auv();
    p.observation.mode = ObservationMode::State;
    let mut one = One::new(p.clone());
    one.env.set_state(0, [0.1, 0.01, 0.05, 30.0, 1.0, -0.5]).unwrap();
    one.step(&[0.0, 0.0]);
    let s = one.env.state(0).unwrap();
    let o = &one.out.obs;
    let ob = &p.observation;
    let expect = [
        (s[Z] - 60.0) / ob.depth_error_scale,
        s[Z] / ob.depth_scale,
        s[W] / ob.heave_velocity_scale,
        s[2] / ob.pitch_scale,
        s[1] / ob.pitch_rate_scale,
        s[4] / p.vbs.tank_capacity,
        s[5] / p.vbs.tank_capacity,
        0.0,
        0.0,
    ];
    for k in 0..9 {
        assert!(
            (o[k] as f64 - expect[k]).abs() < 1e-6,
            "obs[{k}] = {} vs {}",
            o[k],
            expect[k]
        );
    }
    // Far past the scales everything stays inside [-1, 1].
    let mut p = Params::auv();
    p.observation.heave_velocity_scale = 1e-3;
    let mut one = One::new(p);
    for _ in 0..100 {
        one.step(&[1.0, 1.0]);
        assert!(one.out.obs.iter().all(|x| x.is_finite() && (-1.0..=1.0).contains(x)));
    }
    assert_eq!(one.out.obs[2], 1.0);
}

#[test]
fn the_reward_is_the_weighted_vector_and_the_vector_the_objectives_costs() {
    use env_core::objectives::COUNT;
    let mut p = Params::auv();
    p.reward.weights = [0.5, 2.0, 1.5];
    let rw = p.reward.clone();
    let scales = p.objective_scales();
    let costs = p.termination_costs();
    let mut one = One::new(p);
    let mut arrived = false;
    let mut seen = [false; 2];
    for k in 0..400 {
        let c = if k < 120 { [1.0, 1.0] } else { [-0.3, -0.3] };
        one.step(&c);
        let o = &one.out;
        let e = o.depth[0] - 60.0;
        assert!((o.depth_error[0] - e).abs() < 1e-12);
        // By hand: the period until the first step within the band, then the squared error
        // (counted up to the band); the step's energy; the termination costs on top.
        arrived |= e.abs() <= rw.arrival_band;
        seen[arrived as usize] = true;
        assert_eq!(o.arrived[0], if arrived { 1.0 } else { 0.0 });
        let mut expected = if arrived {
            [0.0, e.abs().min(1.0).powi(2), o.step_energy[0]]
        } else {
            [1.0, 0.0, o.step_energy[0]]
        };
        if o.terminated[0] {
            for j in 0..COUNT {
                expected[j] += costs[j];
            }
        }
        let v = &o.vector_reward[..COUNT];
        for j in 0..COUNT {
            assert!(
                (v[j] + expected[j] / scales[j]).abs() < 1e-12,
                "step {k}, objective {j}: {v:?}"
            );
        }
        assert_eq!(&o.reward_weights[..], &rw.weights[..]);
        assert_eq!(
            o.reward[0],
            (rw.weights[0] * v[0] + rw.weights[1] * v[1]) + rw.weights[2] * v[2]
        );
        if o.terminated[0] {
            break;
        }
    }
    assert_eq!(seen, [true, true], "the episode must arrive in the run");
}

#[test]
fn episodes_truncate_at_max_time_and_terminate_at_crush_depth() {
    let mut one = One::new(quiet_auv());
    for k in 1..=1200 {
        one.step(&[0.0, 0.0]);
        assert_eq!(one.out.truncated[0], k == 1200, "step {k}");
        assert!(!one.out.terminated[0]);
    }
    let mut one = One::new(quiet_auv());
    one.env.set_state(0, [0.3, 0.0, 0.0, 98.0, 2.5, 2.5]).unwrap();
    let mut steps = 0;
    while !one.out.terminated[0] {
        one.step(&[1.0, 1.0]);
        steps += 1;
        assert!(steps < 60, "never reached the seabed");
    }
    assert!(one.depth() >= 100.0);
}

#[test]
fn episodes_start_at_the_surface_at_rest_neutral() {
    let env = BatchEnv::new(Params::auv(), 3, 0).unwrap();
    for i in 0..3 {
        assert_eq!(env.state(i).unwrap(), [0.0; 6]);
        assert_eq!(env.target_depth(i).unwrap(), 60.0);
        assert_eq!(env.time(i).unwrap(), 0.0);
    }
}

/// Exploring starts: with `episode.start_depth_range` each episode starts at rest at a depth
/// drawn in the range, a new one at each reset, and the seed's other draws keep their meaning
/// (the start is drawn after them).
#[test]
fn episodes_start_at_a_drawn_depth_when_a_start_range_is_given() {
    let mut surface = Params::auv();
    surface.randomization.enabled = true;
    surface.episode.target_depth_range = Some([10.0, 60.0]);
    surface.observation.mode = ObservationMode::State;
    let mut deep = surface.clone();
    deep.episode.start_depth_range = Some([20.0, 40.0]);
    let n = 64;
    let mut env = BatchEnv::new(deep, n, 3).unwrap();
    let reference = BatchEnv::new(surface, n, 3).unwrap();
    let starts: Vec<f64> = (0..n).map(|i| env.state(i).unwrap()[Z]).collect();
    for i in 0..n {
        let s = env.state(i).unwrap();
        assert!((20.0..=40.0).contains(&s[Z]), "start {} m", s[Z]);
        assert_eq!([s[0], s[1], s[2], s[4], s[5]], [0.0; 5], "not at rest and neutral");
        assert_eq!(env.time(i).unwrap(), 0.0);
        assert_eq!(env.target_depth(i).unwrap(), reference.target_depth(i).unwrap());
    }
    let spread =
        starts.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - starts.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 15.0, "starts barely vary: {spread}");
    // The first observation shows the start (state mode: the true depth on its 100 m scale).
    let mut obs = vec![0.0; n * env.obs_dim()];
    env.reset(&vec![true; n], &vec![None; n], &mut obs).unwrap();
    let again: Vec<f64> = (0..n).map(|i| env.state(i).unwrap()[Z]).collect();
    assert_ne!(starts, again, "a reset draws a new start");
    for i in 0..n {
        let depth_entry = obs[i * env.obs_dim() + 1];
        assert_eq!(depth_entry, (again[i] / 100.0) as f32);
    }
}

/// A goal-conditioned reset sets the target of the masked environments only, and changes
/// nothing else about the episode: the physics, the sensor errors and the random stream are
/// those of a plain reset with the same seed.
#[test]
fn a_reset_with_a_target_depth_changes_the_target_and_nothing_else() {
    let mut p = Params::auv();
    p.randomization.enabled = true;
    p.episode.target_depth_range = Some([10.0, 60.0]);
    let n = 3;
    let mut plain = BatchEnv::new(p.clone(), n, 5).unwrap();
    let mut goal = BatchEnv::new(p, n, 5).unwrap();
    let seeds = vec![Some(11), Some(12), Some(13)];
    let mut obs_plain = vec![0.0; n * plain.obs_dim()];
    let mut obs_goal = obs_plain.clone();
    plain.reset(&[true; 3], &seeds, &mut obs_plain).unwrap();
    goal.reset_to(&[true; 3], &seeds, Some(&[None, Some(30.0), None]), &mut obs_goal)
        .unwrap();
    assert_eq!(goal.target_depth(1).unwrap(), 30.0);
    for i in [0, 2] {
        assert_eq!(goal.target_depth(i).unwrap(), plain.target_depth(i).unwrap());
    }
    let dim = plain.obs_dim();
    // Only the depth error of environment 1 differs (its first entry).
    for k in 0..n * dim {
        if k != dim {
            assert_eq!(obs_goal[k].to_bits(), obs_plain[k].to_bits(), "obs entry {k}");
        }
    }
    let (mut a, mut b) = (StepOutput::new(&plain), StepOutput::new(&goal));
    for _ in 0..100 {
        plain.step(&[0.8, 0.7, 0.3, 0.2, -0.1, 0.4], a.buffers()).unwrap();
        goal.step(&[0.8, 0.7, 0.3, 0.2, -0.1, 0.4], b.buffers()).unwrap();
        assert_eq!(a.depth, b.depth);
        assert_eq!(a.step_energy, b.step_energy);
    }
    let shift = b.depth_error[1] - a.depth_error[1];
    assert!((shift - (plain.target_depth(1).unwrap() - 30.0)).abs() < 1e-9);
}

#[test]
fn a_target_depth_out_of_range_is_refused_and_changes_nothing() {
    let mut env = BatchEnv::new(Params::auv(), 2, 0).unwrap();
    let mut out = StepOutput::new(&env);
    env.step(&[0.5; 4], out.buffers()).unwrap();
    let before = env.snapshot();
    let mut obs = vec![0.0; 2 * env.obs_dim()];
    for bad in [f64::NAN, -1.0, 100.5, f64::INFINITY] {
        let e = env
            .reset_to(&[true, true], &[None, None], Some(&[None, Some(bad)]), &mut obs)
            .unwrap_err();
        assert!(e.to_string().contains("target_depth"), "{e}");
    }
    let e = env
        .reset_to(&[true, true], &[None, None], Some(&[None]), &mut obs)
        .unwrap_err();
    assert!(e.to_string().contains("target_depth"), "{e}");
    assert_eq!(env.snapshot(), before);
    assert!(obs.iter().all(|&x| x == 0.0));
}

#[test]
fn preference_conditioned_episodes_draw_observe_and_take_their_weights() {
    use env_core::params::Preference;
    use env_core::{objectives, Goals};
    let mut p = Params::auv();
    p.reward.preference = Preference::Simplex;
    let n = 64;
    let mut env = BatchEnv::new(p.clone(), n, 5).unwrap();
    assert_eq!(env.obs_dim(), 14 + objectives::COUNT);
    let mut obs = vec![0.0; n * env.obs_dim()];
    env.reset(&vec![true; n], &vec![None; n], &mut obs).unwrap();
    let mut out = StepOutput::new(&env);
    env.step(&vec![0.2; n * 2], out.buffers()).unwrap();
    let dim = env.obs_dim();
    let mut distinct = std::collections::BTreeSet::new();
    for i in 0..n {
        let w = &out.reward_weights[i * 3..i * 3 + 3];
        assert!((w.iter().sum::<f64>() - 3.0).abs() < 1e-12 && w.iter().all(|x| *x >= 0.0));
        // The observation ends with the weights over their sum.
        for (x, wj) in out.obs[i * dim + 14..i * dim + 17].iter().zip(w) {
            assert_eq!(*x, (wj / 3.0) as f32);
        }
        let v = &out.vector_reward[i * 3..i * 3 + 3];
        assert_eq!(out.reward[i], (w[0] * v[0] + w[1] * v[1]) + w[2] * v[2]);
        distinct.insert((w[0] * 1e9) as i64);
    }
    assert!(distinct.len() > n / 2, "each episode draws its own weights");
    // Given weights replace the draw, and only they: the physics of the seed is unchanged.
    let given = vec![Some([0.0, 2.0, 1.0]); n];
    let goals = Goals {
        target_depths: None,
        weights: Some(&given),
    };
    let mut a = BatchEnv::new(p.clone(), n, 9).unwrap();
    let mut b = BatchEnv::new(p.clone(), n, 9).unwrap();
    a.reset_with(&vec![true; n], &vec![Some(3); n], &goals, &mut obs)
        .unwrap();
    b.reset(&vec![true; n], &vec![Some(3); n], &mut obs).unwrap();
    let (mut oa, mut ob) = (StepOutput::new(&a), StepOutput::new(&b));
    a.step(&vec![0.5; n * 2], oa.buffers()).unwrap();
    b.step(&vec![0.5; n * 2], ob.buffers()).unwrap();
    assert_eq!(oa.depth, ob.depth);
    assert_eq!(oa.vector_reward, ob.vector_reward);
    assert_eq!(&oa.reward_weights[..3], &[0.0, 2.0, 1.0]);
    assert_eq!(oa.obs[14..17], [0.0, (2.0f64 / 3.0) as f32, (1.0f64 / 3.0) as f32]);
    // Refused: bad weights, and per-episode weights without the preference option.
    let bad = vec![Some([0.0, 0.0, 0.0]); n];
    let goals = Goals {
        target_depths: None,
        weights: Some(&bad),
    };
    assert!(a.reset_with(&vec![true; n], &vec![None; n], &goals, &mut obs).is_err());
    let mut fixed = BatchEnv::new(Params::auv(), n, 9).unwrap();
    let mut obs14 = vec![0.0; n * 14];
    let goals = Goals {
        target_depths: None,
        weights: Some(&given),
    };
    assert!(fixed
        .reset_with(&vec![true; n], &vec![None; n], &goals, &mut obs14)
        .is_err());
}
