//! The vector kernels chosen at run time (AVX2, AVX-512) give the same bits as the portable
//! (SSE2 baseline) one: plain IEEE arithmetic, no fused multiply-add, so a seed gives the same
//! trajectory on every x86-64 machine. One test: the kernel switch is process-wide.

use env_core::batch::dispatch::detected_simd;
use env_core::batch::{force_portable_kernel, simd, Simd};
use env_core::layout::BLOCK;
use env_core::{BatchEnv, Params, StepOutput};

fn scenarios() -> Vec<Params> {
    let mut noisy = Params::auv();
    noisy.mass.trim_moment = 2.5;
    noisy.randomization.enabled = true;
    noisy.water.current.enabled = true;
    noisy.water.payload.enabled = true;
    noisy.water.payload.release_time = [5.0, 40.0];
    noisy.episode.target_depth_range = Some([10.0, 60.0]);
    let mut layered = noisy.clone();
    layered.water.pycnocline.enabled = true;
    layered.water.hull_compressibility = 2e-10;
    layered.hydrodynamics.surge_speed = 0.5;
    // A hull outside the closed-form family: the drag comes from the moment table.
    let mut tabulated = noisy.clone();
    tabulated.hull.tail_exponent = 2.5;
    let mut buoy = Params::buoy();
    buoy.randomization.enabled = true;
    vec![noisy, layered, tabulated, buoy]
}

fn trajectory(p: &Params, n: usize, threads: usize, steps: usize) -> Vec<u64> {
    let mut env = BatchEnv::new(p.clone(), n, 7).unwrap();
    env.set_threads(threads).unwrap();
    let tanks = env.tanks();
    let mut out = StepOutput::new(&env);
    let mut bits = vec![];
    for k in 0..steps {
        let actions: Vec<f64> = (0..tanks * n)
            .map(|j| (((j * 7 + k * 13) % 17) as f64 / 8.0 - 1.0) * 1.1)
            .collect();
        env.step(&actions, out.buffers()).unwrap();
        bits.extend(out.obs.iter().map(|x| x.to_bits() as u64));
        bits.extend(
            out.reward
                .iter()
                .chain(&out.depth)
                .chain(&out.heave_velocity)
                .chain(&out.pitch)
                .chain(&out.pitch_rate)
                .chain(&out.ballast)
                .chain(&out.pump_flow)
                .chain(&out.step_energy)
                .map(|x| x.to_bits()),
        );
    }
    bits
}

#[test]
fn every_kernel_gives_the_same_bits() {
    let wide = detected_simd();
    eprintln!("kernel on this machine: {wide:?}");
    if wide == Simd::Portable {
        // Nothing wider to compare the portable kernel with: say so rather than compare it with
        // itself and pass.
        eprintln!("SKIPPED: this CPU has no AVX2 or AVX-512F kernel to compare");
        return;
    }
    assert_eq!(simd(), wide, "the stepper uses the widest kernel unless told otherwise");
    for p in scenarios() {
        for (n, threads) in [(1, 1), (37, 1), (37, 2), (70, 2)] {
            force_portable_kernel(false);
            let a = trajectory(&p, n, threads, 120);
            force_portable_kernel(true);
            assert_eq!(simd(), Simd::Portable);
            let b = trajectory(&p, n, threads, 120);
            force_portable_kernel(false);
            assert!(
                a == b,
                "{wide:?} and the portable kernel differ ({:?}, n={n})",
                p.vehicle
            );
        }
    }
}

/// Blocks with one or two running lanes take the scalar path, full blocks the vector kernel:
/// environment i of a batch of BLOCK + 2 (a full block, then a block of two) steps exactly as a
/// lone environment seeded with seed + i.
#[test]
fn lone_lanes_and_full_blocks_agree() {
    for p in scenarios() {
        let n = BLOCK + 2;
        let per_env = |bits: &[u64], n: usize, i: usize, steps: usize, env: &BatchEnv| -> Vec<u64> {
            // Rows of environment i out of a trajectory of n environments.
            let dim = env.obs_dim();
            let tanks = env.tanks();
            let per_step = n * dim + 6 * n + 2 * n * tanks;
            let mut rows = vec![];
            for k in 0..steps {
                let base = k * per_step;
                rows.extend_from_slice(&bits[base + i * dim..base + (i + 1) * dim]);
                let mut off = base + n * dim;
                for _ in 0..5 {
                    rows.push(bits[off + i]);
                    off += n;
                }
                for _ in 0..2 {
                    rows.extend_from_slice(&bits[off + i * tanks..off + (i + 1) * tanks]);
                    off += n * tanks;
                }
                rows.push(bits[off + i]);
            }
            rows
        };
        let steps = 60;
        let batch = trajectory_seeded(&p, n, 7, steps, n);
        let shape = BatchEnv::new(p.clone(), 1, 0).unwrap();
        for i in [0, 5, BLOCK - 1, BLOCK, BLOCK + 1] {
            let lone = trajectory_seeded(&p, 1, 7 + i as u64, steps, n);
            assert!(
                per_env(&batch, n, i, steps, &shape) == lone,
                "environment {i} of {n} differs from a lone one ({:?})",
                p.vehicle
            );
        }
    }
}

/// As [`trajectory`], with environment i's actions taken from a batch of `width` (so that a lone
/// environment seeded with seed + i gets the same commands as environment i of the batch).
fn trajectory_seeded(p: &Params, n: usize, seed: u64, steps: usize, width: usize) -> Vec<u64> {
    let mut env = BatchEnv::new(p.clone(), n, seed).unwrap();
    let tanks = env.tanks();
    let offset = (seed - 7) as usize;
    let mut out = StepOutput::new(&env);
    let mut bits = vec![];
    for k in 0..steps {
        let all: Vec<f64> = (0..tanks * width)
            .map(|j| (((j * 7 + k * 13) % 17) as f64 / 8.0 - 1.0) * 1.1)
            .collect();
        let actions = if n == 1 {
            all[offset * tanks..(offset + 1) * tanks].to_vec()
        } else {
            all
        };
        env.step(&actions, out.buffers()).unwrap();
        bits.extend(out.obs.iter().map(|x| x.to_bits() as u64));
        bits.extend(
            out.reward
                .iter()
                .chain(&out.depth)
                .chain(&out.heave_velocity)
                .chain(&out.pitch)
                .chain(&out.pitch_rate)
                .chain(&out.ballast)
                .chain(&out.pump_flow)
                .chain(&out.step_energy)
                .map(|x| x.to_bits()),
        );
    }
    bits
}
