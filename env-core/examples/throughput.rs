//! Environment-steps per second of the batched stepper, no Python:
//! `cargo run --release -p env-core --example throughput -- [num_envs] [steps] [threads]`.

use env_core::{BatchEnv, Params, StepOutput};
use std::time::Instant;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer arguments"))
        .collect();
    let n = args.first().copied().unwrap_or(4096);
    let steps = args.get(1).copied().unwrap_or(200);
    let threads = args.get(2).copied().unwrap_or(1);
    let mut env = BatchEnv::new(Params::auv(), n, 0).expect("valid defaults");
    env.set_threads(threads).expect("valid thread count");
    let mut out = StepOutput::new(&env);
    let actions: Vec<f64> = (0..2 * n).map(|k| ((k * 37) % 200) as f64 / 100.0 - 1.0).collect();
    env.step(&actions, out.buffers()).unwrap();
    let start = Instant::now();
    for _ in 0..steps {
        env.step(&actions, out.buffers()).unwrap();
    }
    let secs = start.elapsed().as_secs_f64();
    let rate = (n * steps) as f64 / secs;
    println!(
        "num_envs={n} threads={threads} steps={steps}: {rate:.0} env-steps/s, {:.1} ns per env-step",
        1e9 / rate
    );
}
