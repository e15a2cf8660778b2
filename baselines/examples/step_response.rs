//! Dive to the target under each baseline and print the step-response metrics.
//! `cargo run --release -p vbs-baselines --example step_response [-- ENVS SECONDS]`

use baselines::sim::run;
use baselines::{LqgPolicy, LqrDesign, LqrMode, LqrPolicy, PidGains, PidPolicy, Policy};
use env_core::{BatchEnv, Params};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let envs: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(8);
    let seconds: f64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(1200.0);
    for noisy in [false, true] {
        let mut p = Params::auv();
        p.sensors.enabled = noisy;
        let steps = (seconds / p.timing.control_period).round() as usize;
        let n = if noisy { envs } else { 1 };
        let design = LqrDesign::paper(&p, p.episode.target_depth)?;
        let mut policies: Vec<(&str, Box<dyn Policy>)> = vec![
            (
                "lqr",
                Box::new(LqrPolicy::new(&p, design.clone(), LqrMode::Digital, n)?),
            ),
            (
                "lqr-continuous",
                Box::new(LqrPolicy::new(&p, design.clone(), LqrMode::Continuous, n)?),
            ),
            ("lqg", Box::new(LqgPolicy::paper(&p, n)?)),
            ("pid", Box::new(PidPolicy::new(&p, PidGains::default(), n)?)),
        ];
        println!(
            "sensors {}: {n} env(s), {seconds} s, target {} m",
            if noisy { "on" } else { "off" },
            p.episode.target_depth
        );
        println!(
            "{:<15} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6}",
            "policy", "overshoot", "max_z", "settle_s", "sse_m", "rmse_m", "energy_Wh", "pitch_deg", "revs"
        );
        for (name, pol) in policies.iter_mut() {
            let mut env = BatchEnv::new(p.clone(), n, 0)?;
            let traces = run(&mut env, pol.as_mut(), steps, 0)?;
            let ms: Vec<_> = traces.iter().map(|t| t.metrics(200.0)).collect();
            let mean = |f: &dyn Fn(&baselines::sim::Metrics) -> f64| ms.iter().map(f).sum::<f64>() / ms.len() as f64;
            println!(
                "{:<15} {:>9.3} {:>9.3} {:>9.1} {:>9.4} {:>9.4} {:>9.3} {:>9.3} {:>6.1}",
                name,
                mean(&|m| m.overshoot_m),
                ms.iter().map(|m| m.max_depth_m).fold(f64::NEG_INFINITY, f64::max),
                mean(&|m| m.settling_time_s),
                mean(&|m| m.steady_state_error_m),
                mean(&|m| m.depth_rmse_m),
                mean(&|m| m.energy_wh),
                mean(&|m| m.mean_abs_pitch_deg),
                mean(&|m| m.pump_reversals as f64),
            );
        }
        println!();
    }
    Ok(())
}
