//! Same seed, same numbers: whatever the thread count, the batch size or the reset pattern.

use env_core::{BatchEnv, Params, StepOutput};

/// Sensors, randomisation, current and payload on, targets drawn: every random draw matters.
fn noisy_params() -> Params {
    let mut p = Params::auv();
    p.randomization.enabled = true;
    p.water.current.enabled = true;
    p.water.payload.enabled = true;
    p.water.payload.release_time = [5.0, 40.0];
    p.episode.target_depth_range = Some([10.0, 60.0]);
    p
}

/// [`noisy_params`] with the per-episode weights drawn and observed, and the LQG beside the step
/// (the residual action mode and the estimate observation) on a synthetic, stable design: every
/// new state of the lanes (weights, arrival, estimate) is in play.
fn conditioned_params() -> Params {
    use env_core::estimator::Estimator;
    use env_core::params::{ActionMode, Preference};
    let mut p = noisy_params();
    p.reward.preference = Preference::Simplex;
    p.action.mode = ActionMode::Residual;
    p.observation.estimate = true;
    let mut e = Estimator {
        equilibrium: [0.0; 6],
        a_d: [[0.0; 6]; 6],
        b_d: [[0.0; 2]; 6],
        filter_gain: [[0.0; 6]; 6],
        gain: [[0.0; 6]; 2],
    };
    for k in 0..6 {
        e.a_d[k][k] = 0.95;
        e.filter_gain[k][k] = 0.4;
    }
    e.b_d[4][0] = 1.0;
    e.b_d[5][1] = 1.0;
    e.gain = [[0.2, 0.0, 0.1, 0.002, 0.01, 0.0], [0.2, 0.0, -0.1, 0.002, 0.0, 0.01]];
    p.estimator = Some(e);
    p
}

fn actions(n: usize, k: usize) -> Vec<f64> {
    (0..2 * n)
        .map(|j| (((j * 7 + k * 13) % 17) as f64 / 8.0 - 1.0) * 1.1)
        .collect()
}

/// Steps and returns every output, flattened to bits.
fn trajectory(n: usize, threads: usize, seeds: &[u64], steps: usize) -> Vec<u64> {
    trajectory_of(noisy_params(), n, threads, seeds, steps)
}

fn trajectory_of(p: Params, n: usize, threads: usize, seeds: &[u64], steps: usize) -> Vec<u64> {
    let mut env = BatchEnv::new(p, n, 0).unwrap();
    env.set_threads(threads).unwrap();
    let mut obs = vec![0.0; n * env.obs_dim()];
    env.reset(
        &vec![true; n],
        &seeds.iter().map(|&s| Some(s)).collect::<Vec<_>>(),
        &mut obs,
    )
    .unwrap();
    let mut out = StepOutput::new(&env);
    let mut bits: Vec<u64> = obs.iter().map(|x| x.to_bits() as u64).collect();
    for k in 0..steps {
        env.step(&actions(n, k), out.buffers()).unwrap();
        bits.extend(out.obs.iter().map(|x| x.to_bits() as u64));
        bits.extend(
            out.reward
                .iter()
                .chain(&out.depth)
                .chain(&out.ballast)
                .chain(&out.step_energy)
                .chain(&out.vector_reward)
                .chain(&out.reward_weights)
                .chain(&out.arrived)
                .map(|x| x.to_bits()),
        );
        // Reset a rotating subset mid-run, continuing their streams.
        if k % 7 == 3 {
            let mask: Vec<bool> = (0..n).map(|i| (i + k) % 3 == 0).collect();
            env.reset(&mask, &vec![None; n], &mut obs).unwrap();
            bits.extend(obs.iter().map(|x| x.to_bits() as u64));
        }
    }
    bits
}

#[test]
fn the_same_seed_gives_identical_results() {
    let seeds: Vec<u64> = (100..137).collect();
    assert_eq!(trajectory(37, 1, &seeds, 30), trajectory(37, 1, &seeds, 30));
    let other: Vec<u64> = (200..237).collect();
    assert_ne!(trajectory(37, 1, &seeds, 30), trajectory(37, 1, &other, 30));
}

#[test]
fn one_and_two_threads_are_bit_identical() {
    let seeds: Vec<u64> = (0..100).map(|i| 5 * i + 1).collect();
    assert_eq!(trajectory(100, 1, &seeds, 25), trajectory(100, 2, &seeds, 25));
    assert_eq!(trajectory(100, 1, &seeds, 25), trajectory(100, 3, &seeds, 25));
}

#[test]
fn drawn_weights_and_the_lqg_beside_the_step_are_bit_identical_across_threads() {
    let seeds: Vec<u64> = (0..70).map(|i| 3 * i + 2).collect();
    let p = conditioned_params;
    let one = trajectory_of(p(), 70, 1, &seeds, 25);
    assert_eq!(one, trajectory_of(p(), 70, 2, &seeds, 25));
    assert_eq!(one, trajectory_of(p(), 70, 3, &seeds, 25));
    // And env i of the batch is env i alone (the block and the scalar kernels agree).
    check_batch_equals_singles(p());
}

#[test]
fn a_batch_of_n_equals_n_batches_of_one() {
    check_batch_equals_singles(noisy_params());
}

fn check_batch_equals_singles(p: Params) {
    let n = 19;
    let seeds: Vec<u64> = (0..n as u64).map(|i| 1000 + 3 * i).collect();
    let mut batch = BatchEnv::new(p.clone(), n, 0).unwrap();
    let mut obs = vec![0.0; n * batch.obs_dim()];
    batch
        .reset(
            &vec![true; n],
            &seeds.iter().map(|&s| Some(s)).collect::<Vec<_>>(),
            &mut obs,
        )
        .unwrap();
    let mut singles: Vec<(BatchEnv, StepOutput)> = seeds
        .iter()
        .map(|&s| {
            let mut e = BatchEnv::new(p.clone(), 1, 0).unwrap();
            let mut o = vec![0.0; e.obs_dim()];
            e.reset(&[true], &[Some(s)], &mut o).unwrap();
            let out = StepOutput::new(&e);
            (e, out)
        })
        .collect();
    let mut out = StepOutput::new(&batch);
    for k in 0..40 {
        let a = actions(n, k);
        batch.step(&a, out.buffers()).unwrap();
        for (i, (e, o)) in singles.iter_mut().enumerate() {
            e.step(&a[2 * i..2 * i + 2], o.buffers()).unwrap();
            let d = e.obs_dim();
            assert_eq!(o.obs[..], out.obs[d * i..d * (i + 1)], "env {i} step {k}");
            assert_eq!(o.reward[0].to_bits(), out.reward[i].to_bits());
            assert_eq!(o.depth[0].to_bits(), out.depth[i].to_bits());
            assert_eq!(o.vector_reward[..], out.vector_reward[3 * i..3 * i + 3]);
        }
    }
}

#[test]
fn env_i_of_a_batch_built_with_seed_s_uses_the_stream_of_seed_s_plus_i() {
    let batch = BatchEnv::new(noisy_params(), 4, 50).unwrap();
    for i in 0..4 {
        let single = BatchEnv::new(noisy_params(), 1, 50 + i as u64).unwrap();
        assert_eq!(batch.target_depth(i).unwrap(), single.target_depth(0).unwrap());
    }
}

#[test]
fn snapshot_restores_a_bit_identical_continuation() {
    let mut a = BatchEnv::new(noisy_params(), 5, 9).unwrap();
    let mut out = StepOutput::new(&a);
    for k in 0..10 {
        a.step(&actions(5, k), out.buffers()).unwrap();
    }
    let mut b = BatchEnv::restore(&a.snapshot()).unwrap();
    let mut out_b = StepOutput::new(&b);
    for k in 10..30 {
        a.step(&actions(5, k), out.buffers()).unwrap();
        b.step(&actions(5, k), out_b.buffers()).unwrap();
        assert_eq!(out, out_b);
    }
}

#[test]
fn bad_actions_are_refused_and_change_nothing() {
    let mut env = BatchEnv::new(noisy_params(), 3, 1).unwrap();
    let mut out = StepOutput::new(&env);
    let before = env.snapshot();
    let mut a = actions(3, 0);
    a[3] = f64::NAN;
    let e = env.step(&a, out.buffers()).unwrap_err();
    assert!(e.to_string().contains("environment 1"), "{e}");
    a[3] = f64::INFINITY;
    assert!(env.step(&a, out.buffers()).is_err());
    assert!(env.step(&a[..5], out.buffers()).is_err());
    assert_eq!(env.snapshot(), before, "a refused step must not touch the state");
}

#[test]
fn a_masked_step_leaves_inactive_environments_and_their_rows_untouched() {
    let n = 20;
    let seeds: Vec<Option<u64>> = (0..n as u64).map(|i| Some(40 + i)).collect();
    let make = || {
        let mut env = BatchEnv::new(noisy_params(), n, 0).unwrap();
        let mut obs = vec![0.0; n * env.obs_dim()];
        env.reset(&vec![true; n], &seeds, &mut obs).unwrap();
        env
    };
    let (mut masked, mut full) = (make(), make());
    let mut out_m = StepOutput::new(&masked);
    let mut out_f = StepOutput::new(&full);
    let active: Vec<bool> = (0..n).map(|i| i % 3 != 1).collect();
    for k in 0..15 {
        out_m.reward.iter_mut().for_each(|r| *r = 12345.0);
        let before: Vec<_> = (0..n).map(|i| masked.state(i).unwrap()).collect();
        masked
            .step_where(&actions(n, k), Some(&active), out_m.buffers())
            .unwrap();
        full.step(&actions(n, k), out_f.buffers()).unwrap();
        for i in 0..n {
            if active[i] {
                assert_eq!(out_m.reward[i].to_bits(), out_f.reward[i].to_bits(), "env {i}");
                let d = full.obs_dim();
                assert_eq!(out_m.obs[d * i..d * (i + 1)], out_f.obs[d * i..d * (i + 1)]);
            } else {
                assert_eq!(masked.state(i).unwrap(), before[i], "inactive env {i} moved");
                assert_eq!(out_m.reward[i], 12345.0, "inactive env {i}'s row was written");
            }
        }
    }
    // The inactive environments' streams did not advance: stepped now, they match a fresh
    // twin stepped the same number of times it was active (zero).
    let mut twin = make();
    let mut out_t = StepOutput::new(&twin);
    let only_inactive: Vec<bool> = active.iter().map(|a| !a).collect();
    masked
        .step_where(&actions(n, 99), Some(&only_inactive), out_m.buffers())
        .unwrap();
    twin.step(&actions(n, 99), out_t.buffers()).unwrap();
    for i in (0..n).filter(|&i| !active[i]) {
        let d = twin.obs_dim();
        assert_eq!(out_m.obs[d * i..d * (i + 1)], out_t.obs[d * i..d * (i + 1)], "env {i}");
    }
    assert!(masked
        .step_where(&actions(n, 0), Some(&[true; 3]), out_m.buffers())
        .is_err());
}

/// Every output of a step as bits, row-major per output.
fn output_bits(out: &StepOutput) -> Vec<u64> {
    let mut bits: Vec<u64> = out.obs.iter().map(|x| x.to_bits() as u64).collect();
    bits.extend(out.reward.iter().map(|x| x.to_bits()));
    bits.extend(out.terminated.iter().chain(&out.truncated).map(|&b| b as u64));
    let mut o = out.clone();
    for c in o.take_info() {
        bits.extend(c.values.iter().map(|x| x.to_bits()));
    }
    bits
}

/// The snapshot (state, streams, parameters) but for the thread count.
fn without_threads(env: &BatchEnv) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(&env.snapshot()).unwrap();
    v.as_object_mut().unwrap().remove("threads");
    v
}

#[test]
fn step_autoreset_equals_a_masked_step_then_a_reset_for_any_thread_count() {
    let n = 70; // two full blocks of 32 and a partial one
    let seeds: Vec<Option<u64>> = (0..n as u64).map(|i| Some(7 + 3 * i)).collect();
    let make = |threads| {
        let mut env = BatchEnv::new(noisy_params(), n, 0).unwrap();
        env.set_threads(threads).unwrap();
        let mut obs = vec![0.0; n * env.obs_dim()];
        env.reset(&vec![true; n], &seeds, &mut obs).unwrap();
        env
    };
    for threads in [1, 2, 3] {
        let (mut fused, mut twin) = (make(threads), make(1));
        let mut out_f = StepOutput::new(&fused);
        let mut out_t = StepOutput::new(&twin);
        let mut obs_t = vec![0.0; n * twin.obs_dim()];
        for k in 0..25 {
            // Masks of every shape: none, a few lanes, whole blocks, all but one, all.
            let reset: Vec<bool> = match k % 5 {
                0 => vec![false; n],
                1 => (0..n).map(|i| (i * 5 + k) % 11 == 0).collect(),
                2 => (0..n).map(|i| i < 32 || i % 2 == 0).collect(),
                3 => (0..n).map(|i| i != 40).collect(),
                _ => vec![true; n],
            };
            let mut a = actions(n, k);
            // The actions of the environments being reset are ignored, NaN included.
            for i in (0..n).filter(|&i| reset[i]) {
                a[2 * i] = f64::NAN;
            }
            // A sentinel in every output: the fused step must write every row.
            out_f.obs.iter_mut().for_each(|x| *x = f32::NAN);
            out_f.reward.iter_mut().for_each(|x| *x = f64::NAN);
            out_f.terminated.iter_mut().for_each(|x| *x = true);
            out_f.truncated.iter_mut().for_each(|x| *x = true);
            out_f
                .depth
                .iter_mut()
                .chain(out_f.reward_termination.iter_mut())
                .for_each(|x| *x = f64::NAN);
            fused.step_autoreset(&a, &reset, out_f.buffers()).unwrap();

            let stepping: Vec<bool> = reset.iter().map(|r| !r).collect();
            let mut a_t = a.clone();
            a_t.iter_mut().filter(|x| x.is_nan()).for_each(|x| *x = 0.0);
            twin.step_where(&a_t, Some(&stepping), out_t.buffers()).unwrap();
            twin.reset(&reset, &vec![None; n], &mut obs_t).unwrap();
            let mut info_t = StepOutput::new(&twin);
            twin.reset_info(&reset, info_t.buffers()).unwrap();
            let d = twin.obs_dim();
            for i in (0..n).filter(|&i| reset[i]) {
                out_t.obs[d * i..d * (i + 1)].copy_from_slice(&obs_t[d * i..d * (i + 1)]);
                out_t.reward[i] = 0.0;
                out_t.terminated[i] = false;
                out_t.truncated[i] = false;
            }
            let mut merged = output_bits(&out_t);
            let reset_rows = output_bits(&info_t);
            // The info columns of the reset rows come from reset_info.
            let head = n * d + 3 * n;
            let mut off = head;
            for c in StepOutput::new(&twin).take_info() {
                let width = c.values.len() / n;
                for i in (0..n).filter(|&i| reset[i]) {
                    for w in 0..width {
                        merged[off + i * width + w] = reset_rows[off + i * width + w];
                    }
                }
                off += c.values.len();
            }
            assert_eq!(output_bits(&out_f), merged, "threads {threads}, step {k}");
            assert_eq!(
                without_threads(&fused),
                without_threads(&twin),
                "threads {threads}, step {k}"
            );
        }
    }
}

#[test]
fn step_autoreset_refuses_bad_input_and_changes_nothing() {
    let n = 5;
    let mut env = BatchEnv::new(noisy_params(), n, 1).unwrap();
    let mut out = StepOutput::new(&env);
    let before = env.snapshot();
    let mut a = actions(n, 0);
    a[5] = f64::NAN; // environment 2, stepped
    let reset = [true, false, false, true, false];
    let e = env.step_autoreset(&a, &reset, out.buffers()).unwrap_err();
    assert!(e.to_string().contains("environment 2"), "{e}");
    assert!(env.step_autoreset(&actions(n, 0), &reset[..4], out.buffers()).is_err());
    assert!(env.step_autoreset(&actions(n, 0)[..9], &reset, out.buffers()).is_err());
    assert_eq!(env.snapshot(), before, "a refused step must not touch the state");
}

/// FNV-1a over the bits: a digest that any change of the arithmetic changes.
fn digest(bits: &[u64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bits {
        for byte in b.to_le_bytes() {
            h ^= byte as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The trajectory of a fixed run (every random draw and model term in play, the estimate and
/// the weights too), pinned: a change of the arithmetic anywhere (an operation reordered, a
/// fused multiply-add where there was none, a kernel that drifts from the others) changes it,
/// and the value must then be updated on purpose, with the reason in the commit. The kernels,
/// thread counts and batch sizes give the same bits (the tests above), so every machine gives
/// this value.
#[test]
fn the_trajectory_digest_is_pinned() {
    let seeds: Vec<u64> = (500..540).collect();
    let noisy = digest(&trajectory_of(noisy_params(), 40, 1, &seeds, 60));
    let conditioned = digest(&trajectory_of(conditioned_params(), 40, 2, &seeds, 60));
    assert_eq!(
        (noisy, conditioned),
        (0xb130_8fc6_85a7_ae78, 0xd2fc_10ff_60ed_9002),
        "the trajectory digests changed: (noisy, conditioned) = ({noisy:#018x}, {conditioned:#018x})"
    );
}
