//! Property tests over random valid parameter sets, command sequences and seeds.

use env_core::params::{HydroPreset, ObservationMode};
use env_core::{BatchEnv, Params, StepOutput};
use proptest::prelude::*;

/// A random but valid parameter set: every section varied within its rules.
fn params() -> impl Strategy<Value = Params> {
    (
        (
            0.2f64..0.5,
            0.3f64..1.0,
            0.3f64..1.0,
            1.0f64..3.0,
            1.0f64..3.0,
            prop::bool::ANY,
        ),
        (
            0.005f64..0.03,
            0.5f64..5.0,
            0.02f64..0.2,
            0.0f64..1.0,
            0.1f64..1.0,
            0.5f64..0.99,
        ),
        (
            prop::bool::ANY,
            prop::bool::ANY,
            prop::bool::ANY,
            prop::bool::ANY,
            prop::bool::ANY,
            prop::bool::ANY,
        ),
        (
            prop::sample::select(vec![0.05, 0.1, 0.2, 0.25, 0.5]),
            0.0f64..1.5,
            0.0f64..4e-10,
            prop::bool::ANY,
        ),
        prop::bool::ANY,
    )
        .prop_map(|(hull, vbs, switches, misc, buoy)| {
            let mut p = if buoy { Params::buoy_sea() } else { Params::auv() };
            let (d, ln, lt, en, et, strip) = hull;
            p.hull.max_diameter = d;
            p.hull.nose_length = ln;
            p.hull.tail_length = lt;
            p.hull.mid_length = 3.0 - ln - lt;
            p.hull.nose_exponent = en;
            p.hull.tail_exponent = et;
            if strip {
                p.hydrodynamics.preset = HydroPreset::Strip;
            }
            let (cg_z, cap, qmax, valve, slew, knee) = vbs;
            p.mass.cg_z = cg_z;
            p.vbs.tank_capacity = cap;
            p.vbs.max_flow = qmax;
            p.vbs.valve_delay = valve;
            p.vbs.slew_time = slew;
            p.vbs.pressure_knee = knee;
            let (sensors, pyc, current, payload, random, state_obs) = switches;
            p.sensors.enabled = sensors;
            p.water.pycnocline.enabled = pyc;
            p.water.current.enabled = current;
            p.water.payload.enabled = payload;
            p.water.payload.release_time = [1.0, 30.0];
            p.randomization.enabled = random;
            if state_obs {
                p.observation.mode = ObservationMode::State;
            }
            let (dt, u, kappa, range) = misc;
            p.timing.physics_step = dt;
            p.hydrodynamics.surge_speed = u;
            p.water.hull_compressibility = kappa;
            if range {
                p.episode.target_depth_range = Some([5.0, p.episode.crush_depth * 0.8]);
            }
            p.validate().expect("the strategy builds valid parameters");
            p
        })
}

fn commands(n: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
    let value = prop_oneof![
        Just(0.0),
        Just(1.0),
        Just(-1.0),
        Just(5.0),
        Just(-1e300),
        Just(f64::MIN_POSITIVE / 2.0),
        -1.0f64..1.0
    ];
    prop::collection::vec(prop::collection::vec(value, 2 * n), 1..60)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn the_state_stays_physical(p in params(), cmds in commands(4), seed in any::<u64>(), threads in 1usize..3) {
        let n = 4;
        // One physics step per env step, so the slew limit is visible step by step.
        let mut p = p;
        p.timing.control_period = p.timing.physics_step;
        let knee_depth = 0.9 * p.vbs.pressure_knee * p.vbs.rated_pressure / (1030.0 * p.water.gravity);
        let mut env = BatchEnv::new(p.clone(), n, seed).unwrap();
        env.set_threads(threads).unwrap();
        let tanks = env.tanks();
        let cap = p.vbs.tank_capacity;
        let slew = p.vbs.max_flow / p.vbs.slew_time * p.timing.control_period;
        let mut out = StepOutput::new(&env);
        let mut energy = vec![0.0; n];
        let mut prev_flow = vec![0.0; n * tanks];
        for c in &cmds {
            let actions: Vec<f64> = c[..n * tanks].to_vec();
            env.step(&actions, out.buffers()).unwrap();
            for i in 0..n {
                let s = env.state(i).unwrap();
                prop_assert!(s.iter().all(|x| x.is_finite()), "{s:?}");
                prop_assert!(s[3] >= 0.0);
                prop_assert!(s[4].abs() <= cap && s[5].abs() <= cap, "{s:?}");
                prop_assert!(out.step_energy[i] >= 0.0 && out.step_energy[i].is_finite());
                let total = env.episode_energy(i).unwrap();
                prop_assert!(total >= energy[i]);
                energy[i] = total;
                prop_assert!(out.reward[i].is_finite());
                for t in 0..tanks {
                    let f = out.pump_flow[i * tanks + t];
                    prop_assert!(f.abs() <= p.vbs.max_flow * (1.0 + 1e-12));
                    // Slew: between two steps the flow moves at most max_flow/slew_time per second,
                    // unless a full or empty tank stopped it or the pressure limits it.
                    let m = out.ballast[i * tanks + t];
                    let stopped = (m.abs() - cap).abs() < 1e-6 || f == 0.0 || (f < 0.0 && s[3] > knee_depth);
                    if !stopped {
                        prop_assert!((f - prev_flow[i * tanks + t]).abs() <= slew * (1.0 + 1e-9) + 1e-12,
                            "flow {} -> {f} (ballast {m}, depth {}, cap {cap})", prev_flow[i * tanks + t], s[3]);
                    }
                    prev_flow[i * tanks + t] = f;
                }
            }
            prop_assert!(out.obs.iter().all(|x| x.is_finite() && (-1.0..=1.0).contains(x)));
        }
    }

    #[test]
    fn a_reset_restores_exactly_what_a_fresh_env_has(p in params(), cmds in commands(3), seeds in prop::collection::vec(any::<u64>(), 3)) {
        let n = 3;
        let seeds: Vec<Option<u64>> = seeds.into_iter().map(Some).collect();
        let mut fresh = BatchEnv::new(p.clone(), n, 0).unwrap();
        let mut fresh_obs = vec![0.0; n * fresh.obs_dim()];
        fresh.reset(&[true; 3], &seeds, &mut fresh_obs).unwrap();
        let mut used = BatchEnv::new(p.clone(), n, 0).unwrap();
        let mut out = StepOutput::new(&used);
        let tanks = used.tanks();
        for c in &cmds {
            used.step(&c[..n * tanks], out.buffers()).unwrap();
        }
        let mut used_obs = vec![0.0; n * used.obs_dim()];
        used.reset(&[true; 3], &seeds, &mut used_obs).unwrap();
        prop_assert!(fresh.snapshot() == used.snapshot(), "the reset state differs from a fresh one");
        prop_assert!(fresh_obs == used_obs);
    }
}

#[test]
fn an_unstable_parameter_set_is_caught_not_returned_as_nan() {
    // A light, strip-theory vehicle with a huge physics step: RK4 is far outside its stability
    // region under the quadratic drag, and the state would blow up.
    let mut p = Params::auv();
    p.hydrodynamics.preset = HydroPreset::Strip;
    p.hull.max_diameter = 0.05;
    p.vbs.tank_capacity = 50.0;
    p.vbs.max_flow = 50.0;
    p.vbs.slew_time = 0.01;
    p.vbs.valve_delay = 0.0;
    p.timing.physics_step = 10.0;
    p.timing.control_period = 10.0;
    p.episode.max_time = 1e5;
    let mut wide = BatchEnv::new(p.clone(), 20, 0).unwrap();
    let mut env = BatchEnv::new(p, 2, 0).unwrap();
    let mut out = StepOutput::new(&env);
    let mut faulted = false;
    for _ in 0..50 {
        env.step(&[1.0, 1.0, 0.0, 0.0], out.buffers()).unwrap();
        assert!(out.obs.iter().all(|x| x.is_finite()));
        assert!(out.reward.iter().all(|x| x.is_finite()));
        assert!(env.state(0).unwrap().iter().all(|x| x.is_finite()));
        if env.fault(0).unwrap() {
            faulted = true;
            assert!(out.terminated[0]);
            break;
        }
    }
    assert!(
        faulted,
        "the set was meant to blow up; state {:?}",
        env.state(0).unwrap()
    );
    assert!(!env.fault(1).unwrap(), "the quiet environment is unaffected");
    // faults() reads the same flags as fault(i), across blocks: only environment 17 is driven.
    let mut wide_out = StepOutput::new(&wide);
    let mut actions = vec![0.0; 40];
    actions[34] = 1.0;
    actions[35] = 1.0;
    for _ in 0..50 {
        wide.step(&actions, wide_out.buffers()).unwrap();
    }
    let mut flags = vec![false; 20];
    wide.faults(&mut flags).unwrap();
    let one_by_one: Vec<bool> = (0..20).map(|i| wide.fault(i).unwrap()).collect();
    assert_eq!(flags, one_by_one);
    assert_eq!(flags.iter().filter(|&&f| f).count(), 1, "{flags:?}");
    assert!(flags[17], "{flags:?}");
}
