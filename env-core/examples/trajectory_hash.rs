//! A digest of every output bit of a few thousand environment-steps per configuration, so that
//! a change meant to keep the arithmetic (a faster kernel, a refactor) can be checked bit for bit
//! against an earlier commit: run this example on both and compare the lines.
//!
//! `cargo run --release -p env-core --example trajectory_hash -- [num_envs] [steps] [threads]`
//!
//! Configurations: the default AUV (sensor noise, a 60 m target), the AUV with the pycnocline,
//! the vertical current, the payload release and randomised parameters all on and targets drawn
//! in [10, 62] m, and the stand-alone VBS. Actions are the bench's (fixed, different per
//! environment, with reversals) with every 7th environment reversing its command every 37
//! steps; environments that end start again (next-step autoreset), so resets are hashed too.
//! `VBS_PORTABLE=1` forces the baseline kernel (its digests must be the same).

use env_core::batch::force_portable_kernel;
use env_core::throughput::bench_actions;
use env_core::{BatchEnv, Params, StepOutput};

/// FNV-1a over 64-bit words.
struct Digest(u64);

impl Digest {
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

fn run(params: Params, n: usize, steps: usize, threads: usize) -> u64 {
    let mut env = BatchEnv::new(params, n, 7).expect("valid parameters");
    env.set_threads(threads).expect("a valid thread count");
    let mut out = StepOutput::new(&env);
    let base = bench_actions(n, env.tanks());
    let mut done = vec![false; n];
    let mut d = Digest(0xcbf2_9ce4_8422_2325);
    for step in 0..steps {
        let actions: Vec<f64> = base
            .iter()
            .enumerate()
            .map(|(k, &a)| {
                let env_index = k / env.tanks();
                if env_index.is_multiple_of(7) && (step / 37) % 2 == 1 {
                    -a
                } else {
                    a
                }
            })
            .collect();
        env.step_autoreset(&actions, &done, out.buffers())
            .expect("valid actions");
        for &x in &out.obs {
            d.word(x.to_bits() as u64);
        }
        for &x in &out.reward {
            d.word(x.to_bits());
        }
        for ((flag, &term), &trunc) in done.iter_mut().zip(&out.terminated).zip(&out.truncated) {
            *flag = term || trunc;
            d.word(u64::from(term) | (u64::from(trunc) << 1));
        }
        let mut out_info = out.clone();
        for column in out_info.take_info() {
            for x in column.values {
                d.word(x.to_bits());
            }
        }
    }
    d.0
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer arguments"))
        .collect();
    let n = args.first().copied().unwrap_or(300);
    let steps = args.get(1).copied().unwrap_or(1300);
    let threads = args.get(2).copied().unwrap_or(1);
    if std::env::var("VBS_PORTABLE").is_ok_and(|v| v == "1") {
        force_portable_kernel(true);
    }
    let mut disturbed = Params::auv();
    disturbed.water.pycnocline.enabled = true;
    disturbed.water.current.enabled = true;
    disturbed.water.payload.enabled = true;
    disturbed.randomization.enabled = true;
    disturbed.episode.target_depth_range = Some([10.0, 62.0]);
    let configs = [
        ("auv", Params::auv()),
        ("auv_disturbed", disturbed),
        ("buoy", Params::buoy()),
    ];
    for (name, params) in configs {
        println!("{name}: {:016x}", run(params, n, steps, threads));
    }
}
