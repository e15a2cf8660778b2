//! The vector kernels chosen at run time (AVX2, AVX-512) give the same bits as the portable
//! (SSE2 baseline) one: plain IEEE arithmetic, no fused multiply-add, so a seed gives the same
//! trajectory on every x86-64 machine. One test: the kernel switch is process-wide.

use env_core::batch::{force_portable_kernel, simd, Simd};
use env_core::{BatchEnv, Params, StepOutput};

fn scenarios() -> Vec<Params> {
    let mut noisy = Params::auv();
    noisy.randomization.enabled = true;
    noisy.water.current.enabled = true;
    noisy.water.payload.enabled = true;
    noisy.water.payload.release_time = [5.0, 40.0];
    noisy.episode.target_depth_range = Some([10.0, 60.0]);
    let mut layered = noisy.clone();
    layered.water.pycnocline.enabled = true;
    layered.water.hull_compressibility = 2e-10;
    layered.hydrodynamics.surge_speed = 0.5;
    let mut buoy = Params::buoy();
    buoy.randomization.enabled = true;
    vec![noisy, layered, buoy]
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
    let wide = simd();
    eprintln!("kernel on this machine: {wide:?}");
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
