//! Pump invariants over arbitrary command sequences, the pressure limit in the full model, and
//! the energy of a scripted sequence against a hand calculation.

mod common;
use common::{quiet_auv, One};
use env_core::params::Params;
use env_core::pump::{Pump, PumpState};
use proptest::prelude::*;

fn command() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(1.0),
        Just(-1.0),
        -1.0f64..=1.0,
        Just(1e-300),
        Just(-1e-300)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Valve delay, slew limit and tank limits for any command sequence, pressure and step.
    #[test]
    fn valve_slew_and_tank_limits_hold(
        commands in prop::collection::vec((command(), 1usize..8), 1..40),
        depth in 0.0f64..80.0,
        dt in prop_oneof![Just(0.1), Just(0.05), Just(0.25), 0.01f64..0.5],
    ) {
        let pump = Pump::new(&Params::auv().vbs);
        let pressure = 1025.0 * 9.81 * depth;
        let mut st = PumpState::default();
        let mut ballast = 0.0;
        let mut prev_flow: f64 = 0.0;
        // When the flow was last non-zero at a step end, and its direction then.
        let mut last_flow_time = f64::NEG_INFINITY;
        let mut last_direction = 0.0;
        let mut time = 0.0;
        for (c, hold) in commands {
            for _ in 0..hold {
                let mean = pump.advance(&mut st, c, ballast, pressure, pressure, dt);
                ballast += mean * dt;
                time += dt;
                // Tank limits.
                prop_assert!(ballast.abs() <= pump.capacity + 1e-12, "ballast {ballast}");
                // Slew limit on the instantaneous flow (a full or empty tank may stop it at once).
                let at_limit = (ballast.abs() - pump.capacity).abs() < 1e-9;
                let limited = st.flow < 0.0 && pump.expel_fraction(pressure) < 1.0;
                if !at_limit && !limited {
                    prop_assert!((st.flow - prev_flow).abs() <= pump.slew_rate * dt * (1.0 + 1e-9) + 1e-15,
                        "flow jumped {prev_flow} -> {}", st.flow);
                }
                // Never more than max flow, and never expelling against more than rated pressure.
                prop_assert!(st.flow.abs() <= pump.max_flow * (1.0 + 1e-12));
                prop_assert!(mean >= -pump.max_flow * pump.expel_fraction(pressure) - 1e-15);
                // A change of direction needs the valve's full switching time between the last
                // flow one way and the first flow the other way; so does the first flow of all.
                let direction = if st.flow > 0.0 { 1.0 } else if st.flow < 0.0 { -1.0 } else { 0.0 };
                if direction != 0.0 {
                    if last_direction == 0.0 {
                        prop_assert!(time >= pump.valve_delay - 1e-9, "first flow after {time} s");
                    } else if direction != last_direction {
                        prop_assert!(time - last_flow_time >= pump.valve_delay - 1e-9,
                            "reversed {} s after the last flow", time - last_flow_time);
                    }
                    last_flow_time = time;
                    last_direction = direction;
                }
                prev_flow = st.flow;
            }
        }
    }
}

#[test]
fn no_water_is_expelled_below_65_m() {
    let mut p = quiet_auv();
    p.episode.max_time = 1e5;
    let rated_depth = p.vbs.rated_pressure / (p.water.density * p.water.gravity);
    assert!((rated_depth - 64.64).abs() < 0.01);
    let mut one = One::new(p);
    one.env
        .set_state(0, [0.0, 0.0, 0.0, rated_depth + 0.05, 1.0, 1.0])
        .unwrap();
    for _ in 0..300 {
        let before = one.env.state(0).unwrap();
        one.step(&[-1.0, -1.0]);
        if before[3] >= rated_depth {
            assert!(
                one.out.ballast[0] >= before[4] && one.out.ballast[1] >= before[5],
                "expelled at {} m",
                before[3]
            );
        }
    }
    assert!(one.depth() > rated_depth, "heavy and unable to expel, it keeps sinking");
    assert_eq!(one.out.ballast[0], 1.0);
}

#[test]
fn pump_energy_of_a_scripted_sequence_matches_a_hand_calculation() {
    let pump = Pump::new(&Params::auv().vbs);
    let (q, p0, eta, rho) = (pump.max_flow, pump.idle_power, pump.efficiency, 1025.0);
    let pressure = 3.0e5;
    let dt = 0.1;
    let mut st = PumpState::default();
    let mut energy = 0.0;
    let mut ballast = 0.0;
    // 3 s flooding at full command, then 3 s expelling at full command.
    for k in 0..60 {
        let c = if k < 30 { 1.0 } else { -1.0 };
        let mean = pump.advance(&mut st, c, ballast, pressure, pressure, dt);
        ballast += mean * dt;
        energy += pump.power(mean, pressure, rho) * dt;
    }
    // By hand: flooding: valve 0.5 s, ramp 0.5 s (0.25 s at full equivalent), 2 s full, then the
    // reversal ramp down 0.5 s (0.25 s equivalent): 2.5 Qmax-seconds at P0 each.
    // Expelling: valve 0.5 s, ramp 0.5 s (0.25 s equivalent), 1.5 s full: 1.75 Qmax-seconds,
    // each costing P0 + p Qmax / (rho eta).
    let flood = 2.5 * p0;
    let expel = 1.75 * (p0 + pressure * q / (rho * eta));
    assert!((energy - (flood + expel)).abs() < 1e-9, "{energy} vs {}", flood + expel);
    assert!((ballast - (2.5 - 1.75) * q).abs() < 1e-12, "{ballast}");
}

#[test]
fn flooding_energy_in_the_full_model_is_idle_power_per_unit_flow() {
    // Flooding pays no head: E = P0 / Qmax * (water moved), whatever the depth.
    let p = quiet_auv();
    let (p0, qmax) = (p.vbs.idle_power, p.vbs.max_flow);
    let mut one = One::new(p);
    one.env.set_state(0, [0.0, 0.0, 0.0, 40.0, -2.0, -2.0]).unwrap();
    let mut energy = 0.0;
    for k in 0..60 {
        let c = if k < 40 { [0.7, 0.3] } else { [0.0, 0.0] };
        one.step(&c);
        energy += one.out.step_energy[0];
    }
    let moved = (one.out.ballast[0] + 2.0) + (one.out.ballast[1] + 2.0);
    assert!(moved > 1.5);
    assert!(
        (energy - p0 / qmax * moved).abs() < 1e-9 * energy,
        "{energy} vs {}",
        p0 / qmax * moved
    );
    assert!((one.env.episode_energy(0).unwrap() - energy).abs() < 1e-9);
}
