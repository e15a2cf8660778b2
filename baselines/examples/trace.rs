//! Print one environment's dive under a baseline, every N seconds.
//! `cargo run --release -p vbs-baselines --example trace -- lqr|lqg|pid [noisy] [EVERY]`

use baselines::sim::run;
use baselines::{LqgPolicy, LqrPolicy, PidGains, PidPolicy, Policy};
use env_core::{BatchEnv, Params};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("lqr");
    let noisy = args.get(2).map(|s| s == "noisy").unwrap_or(false);
    let every: usize = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(20);
    let mut p = Params::auv();
    p.sensors.enabled = noisy;
    let mut pol: Box<dyn Policy> = match name {
        "lqr" => Box::new(LqrPolicy::paper(&p, 1)?),
        "lqg" => Box::new(LqgPolicy::paper(&p, 1)?),
        _ => Box::new(PidPolicy::new(&p, PidGains::default(), 1)?),
    };
    let mut env = BatchEnv::new(p, 1, 0)?;
    let t = &run(&mut env, pol.as_mut(), 1200, 0)?[0];
    println!(
        "{:>6} {:>8} {:>8} {:>7} {:>7} {:>7} {:>6} {:>6}",
        "t", "z", "w", "pitch", "m1", "m2", "c1", "c2"
    );
    for k in (0..t.time.len()).step_by(every) {
        println!(
            "{:>6.0} {:>8.3} {:>8.4} {:>7.3} {:>7.3} {:>7.3} {:>6.2} {:>6.2}",
            t.time[k],
            t.depth[k],
            t.heave_velocity[k],
            t.pitch[k].to_degrees(),
            t.ballast[k][0],
            t.ballast[k][1],
            t.command[k][0],
            t.command[k][1]
        );
    }
    Ok(())
}
