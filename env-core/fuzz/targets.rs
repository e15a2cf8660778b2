//! The fuzz targets' bodies, shared by the cargo-fuzz binaries (`fuzz_targets/`) and the bounded
//! harness that `make test` runs on the stable toolchain (`tests/fuzz.rs`). Each one panics
//! only when an invariant breaks; any error returned to the caller is fine.

use env_core::{BatchEnv, Params, StepOutput};

/// Parse arbitrary bytes as a parameter file, over both vehicles' defaults.
pub fn params(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    for base in [Params::auv(), Params::buoy()] {
        if let Ok(p) = Params::from_json_over(&base, &text) {
            p.validate().expect("an accepted file validates");
            // An accepted file builds an environment and round-trips.
            let back = Params::from_json(&p.to_json()).expect("its own JSON is accepted");
            assert_eq!(back, p);
            let mut env = BatchEnv::new(p, 1, 0).expect("accepted parameters build an env");
            let mut out = StepOutput::new(&env);
            let actions = vec![0.5; env.tanks()];
            env.step(&actions, out.buffers()).expect("a finite action steps");
            assert!(out.obs.iter().all(|x| x.is_finite()));
        }
    }
}

/// Step an environment with commands made of the raw bytes (any f64 bit pattern: NaN,
/// infinities, subnormals, huge values), resetting by a byte-driven mask now and then.
pub fn step(data: &[u8]) {
    if data.len() < 2 {
        return;
    }
    let mut p = if data[0] & 1 == 0 {
        Params::auv()
    } else {
        Params::buoy_sea()
    };
    p.randomization.enabled = data[0] & 2 != 0;
    p.water.current.enabled = data[0] & 4 != 0;
    p.water.payload.enabled = data[0] & 8 != 0;
    p.water.pycnocline.enabled = data[0] & 16 != 0;
    p.sensors.enabled = data[0] & 32 != 0;
    let n = 1 + (data[1] as usize % 5);
    let mut env = BatchEnv::new(p.clone(), n, data[1] as u64).expect("valid parameters");
    if data[0] & 64 != 0 {
        env.set_threads(2).expect("two threads");
    }
    let tanks = env.tanks();
    let cap = p.vbs.tank_capacity;
    let mut out = StepOutput::new(&env);
    let mut obs = vec![0.0; n * env.obs_dim()];
    let width = 8 * n * tanks;
    for (k, chunk) in data[2..].chunks(width).enumerate() {
        if chunk.len() < width {
            // A short tail is a reset mask.
            let mask: Vec<bool> = (0..n).map(|i| chunk.get(i).is_some_and(|b| b & 1 == 1)).collect();
            let seeds: Vec<Option<u64>> = (0..n).map(|i| chunk.get(i).map(|&b| b as u64)).collect();
            env.reset(&mask, &seeds, &mut obs).expect("valid reset");
            assert!(obs.iter().all(|x| x.is_finite()));
            break;
        }
        let actions: Vec<f64> = chunk
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        let before = env.snapshot();
        match env.step(&actions, out.buffers()) {
            Ok(()) => {
                assert!(
                    actions.iter().all(|a| a.is_finite()),
                    "a non-finite action was accepted"
                );
                assert!(out.obs.iter().all(|x| x.is_finite() && (-1.0..=1.0).contains(x)));
                for i in 0..n {
                    let s = env.state(i).unwrap();
                    assert!(s.iter().all(|x| x.is_finite()), "step {k}: {s:?}");
                    assert!(s[3] >= 0.0 && s[4].abs() <= cap && s[5].abs() <= cap, "step {k}: {s:?}");
                    assert!(out.step_energy[i] >= 0.0 && out.reward[i].is_finite());
                }
            }
            Err(_) => {
                assert!(actions.iter().any(|a| !a.is_finite()), "a finite action was refused");
                assert_eq!(env.snapshot(), before, "a refused step changed the state");
            }
        }
    }
}
