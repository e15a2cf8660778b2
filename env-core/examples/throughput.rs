//! Environment-steps per second of the batched stepper, no Python:
//! `cargo run --release -p env-core --example throughput -- [num_envs] [steps] [threads] [repeats]`.
//!
//! Prints one line per repeat and the median; with `--json` (anywhere in the arguments) prints
//! one JSON object instead: `{"num_envs", "threads", "steps", "simd", "rates": [...],
//! "median": env-steps/s, "control_period": s}`. `VBS_PORTABLE=1` forces the baseline kernel.
//! The loop itself is [`env_core::throughput::measure`], the one `vbs-gym bench` runs.

use env_core::batch::{force_portable_kernel, simd};
use env_core::throughput::{measure, median};
use env_core::Params;

fn main() {
    let raw: Vec<String> = std::env::args().skip(1).collect();
    let json = raw.iter().any(|a| a == "--json");
    let args: Vec<usize> = raw
        .iter()
        .filter(|a| !a.starts_with("--"))
        .map(|a| a.parse().expect("integer arguments"))
        .collect();
    let n = args.first().copied().unwrap_or(4096);
    let steps = args.get(1).copied().unwrap_or(200);
    let threads = args.get(2).copied().unwrap_or(1);
    let repeats = args.get(3).copied().unwrap_or(1).max(1);
    if std::env::var("VBS_PORTABLE").is_ok_and(|v| v == "1") {
        force_portable_kernel(true);
    }
    let params = Params::auv();
    let control_period = params.timing.control_period;
    let rates = measure(params, n, steps, threads, repeats).expect("valid defaults and thread count");
    let median = median(&rates);
    if json {
        let rates: Vec<String> = rates.iter().map(|r| format!("{r:.1}")).collect();
        println!(
            "{{\"num_envs\": {n}, \"threads\": {threads}, \"steps\": {steps}, \"simd\": \"{:?}\", \"rates\": [{}], \"median\": {median:.1}, \"control_period\": {control_period}}}",
            simd(),
            rates.join(", ")
        );
    } else {
        for rate in &rates {
            println!(
                "num_envs={n} threads={threads} steps={steps} simd={:?}: {rate:.0} env-steps/s, {:.1} ns per env-step",
                simd(),
                1e9 / rate
            );
        }
        if repeats > 1 {
            println!("median: {median:.0} env-steps/s, {:.1} ns per env-step", 1e9 / median);
        }
    }
}
