//! The sweep behind the PID defaults: `cargo run --release -p vbs-baselines --example tune_pid [-- pitch]`
//! prints, per gain set, the noise-free and the noisy (4 envs) dive metrics.
use baselines::sim::run;
use baselines::{PidGains, PidPolicy};
use env_core::{BatchEnv, Params};
fn eval(g: PidGains, noisy: bool, n: usize) -> (f64, f64, f64, f64, f64, f64) {
    let mut p = Params::auv();
    p.sensors.enabled = noisy;
    let mut pol = PidPolicy::new(&p, g, n).unwrap();
    let mut env = BatchEnv::new(p, n, 0).unwrap();
    let tr = run(&mut env, &mut pol, 1200, 0).unwrap();
    let ms: Vec<_> = tr.iter().map(|t| t.metrics(200.0)).collect();
    let m = |f: &dyn Fn(&baselines::sim::Metrics) -> f64| ms.iter().map(f).sum::<f64>() / ms.len() as f64;
    (
        m(&|x| x.overshoot_m),
        m(&|x| x.settling_time_s),
        m(&|x| x.depth_rmse_m),
        m(&|x| x.energy_wh),
        m(&|x| x.mean_abs_pitch_deg),
        m(&|x| x.steady_state_error_m),
    )
}
fn main() {
    let mode = std::env::args().nth(1).unwrap_or_default();
    if mode == "pitch" {
        for bg in [0.1, 0.2, 0.5] {
            for kp in [0.0, 0.5, 1.0, 2.0] {
                for kd in [0.0, 2.0, 5.0, 10.0, 20.0, 40.0] {
                    let g = PidGains {
                        pitch_kp: kp,
                        pitch_kd: kd,
                        ballast_gain: bg,
                        ..Default::default()
                    };
                    let r = eval(g, true, 4);
                    println!(
                        "bg {bg} kp {kp} kd {kd}: pitch {:.3} rmse {:.3} energy {:.2}",
                        r.4, r.2, r.3
                    );
                }
            }
        }
    } else {
        for kp in [0.3, 0.4, 0.5, 0.6] {
            for kd in [8.0, 10.0, 12.0, 15.0] {
                for sl in [0.0, 0.01, 0.02] {
                    let g = PidGains {
                        depth_kp: kp,
                        depth_kd: kd,
                        ballast_deadband: sl,
                        ..Default::default()
                    };
                    let r = eval(g, false, 1);
                    let s = eval(g, true, 4);
                    println!(
                        "   noisy: over {:.2} settle {:.0} rmse {:.3} energy {:.2} pitch {:.3}",
                        s.0, s.1, s.2, s.3, s.4
                    );
                    println!(
                        "kp {kp} kd {kd} sl {sl}: over {:.2} settle {:.0} rmse {:.3} energy {:.2} sse {:.4}",
                        r.0, r.1, r.2, r.3, r.5
                    );
                }
            }
        }
    }
}
