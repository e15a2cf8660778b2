//! Open-loop dive: both pumps flood at half flow until 2.5 kg are in, then hold; prints depth.

use env_core::{BatchEnv, Params, StepOutput};

fn main() {
    let mut p = Params::auv();
    p.sensors.enabled = false;
    let mut env = BatchEnv::new(p, 1, 0).expect("default parameters are valid");
    let mut out = StepOutput::new(&env);
    let mut cmd = 0.5;
    for t in 1..=300 {
        env.step(&[cmd, cmd], out.buffers()).expect("finite actions");
        let total = out.ballast[0] + out.ballast[1];
        if total >= 2.5 {
            cmd = 0.0;
        }
        if t % 20 == 0 {
            println!(
                "t={t:4} s  depth={:7.3} m  w={:6.4} m/s  pitch={:7.4} rad  ballast={:.3} kg  energy={:.1} J",
                out.depth[0],
                out.heave_velocity[0],
                out.pitch[0],
                total,
                env.episode_energy(0).unwrap()
            );
        }
    }
}
