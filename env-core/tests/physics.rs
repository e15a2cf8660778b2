//! Physical properties of the AUV model: equilibrium, symmetry, the pitch oscillator, the
//! speed-dependent terms.

mod common;
use common::{quiet_auv, One};
use env_core::auv::Auv;
use env_core::hull::{radius, DragIntegrals};
use env_core::linearize::nominal_conditions;
use env_core::model::{rk4_step, State, THETA, W, Z};
use env_core::params::{HydroPreset, Params};
use env_core::quadrature;

#[test]
fn a_neutral_vehicle_at_rest_stays_at_rest_for_an_hour() {
    let mut one = One::new(quiet_auv());
    one.env.set_state(0, [0.0, 0.0, 0.0, 30.0, 0.0, 0.0]).unwrap();
    for _ in 0..3600 {
        one.step(&[0.0, 0.0]);
    }
    let s = one.env.state(0).unwrap();
    assert!((s[Z] - 30.0).abs() < 1e-9, "drifted to {}", s[Z]);
    assert!(s[W].abs() < 1e-12 && s[THETA].abs() < 1e-12, "{s:?}");
}

/// A fore-aft symmetric hull: two equal cones on the mid-body, strip-theory added mass (the
/// paper's Z_qdot' would couple heave into pitch), tanks at equal arms.
fn symmetric() -> Params {
    let mut p = quiet_auv();
    p.hull.nose_exponent = 1.0;
    p.hull.tail_exponent = 1.0;
    p.hull.nose_length = 0.7;
    p.hull.tail_length = 0.7;
    p.hydrodynamics.preset = HydroPreset::Strip;
    p
}

/// A constant trim moment M (nose-up positive) is balanced by moving ballast aft: the
/// hover ballast of the linearisation satisfies g (-l1 m1 + l2 m2) = -M with m1 + m2 = 0 (uniform
/// water, neutral hull), and held there the vehicle stays level and at rest; without that
/// ballast it pitches nose-up.
#[test]
fn a_trim_moment_is_held_by_the_hover_ballast_and_pitches_the_vehicle_without_it() {
    let mut p = quiet_auv();
    p.mass.trim_moment = 4.0;
    let eq = env_core::linearize(&p, 30.0).unwrap().equilibrium;
    let (l1, l2, g) = (p.vbs.forward_tank_arm, p.vbs.aft_tank_arm, p.water.gravity);
    assert!((eq[4] + eq[5]).abs() < 1e-12, "no net ballast in uniform water: {eq:?}");
    assert!(
        (g * (-l1 * eq[4] + l2 * eq[5]) + p.mass.trim_moment).abs() < 1e-9,
        "the ballast moment cancels the trim moment: {eq:?}"
    );
    // Held at the hover ballast, in a batch (the block kernel) and alone (the scalar path).
    for n in [1, 16] {
        let mut env = env_core::BatchEnv::new(p.clone(), n, 0).unwrap();
        let mut out = env_core::StepOutput::new(&env);
        for i in 0..n {
            env.set_state(i, [0.0, 0.0, 0.0, 30.0, eq[4], eq[5]]).unwrap();
        }
        for _ in 0..600 {
            env.step(&vec![0.0; 2 * n], out.buffers()).unwrap();
        }
        for i in 0..n {
            let s = env.state(i).unwrap();
            assert!(
                (s[Z] - 30.0).abs() < 1e-6 && s[THETA].abs() < 1e-9,
                "n={n} env {i}: {s:?}"
            );
        }
    }
    // Without it, the vehicle pitches nose-up, both paths alike.
    let mut pitch = vec![];
    for n in [1, 16] {
        let mut env = env_core::BatchEnv::new(p.clone(), n, 0).unwrap();
        let mut out = env_core::StepOutput::new(&env);
        env.set_state(0, [0.0, 0.0, 0.0, 30.0, 0.0, 0.0]).unwrap();
        for _ in 0..60 {
            env.step(&vec![0.0; 2 * n], out.buffers()).unwrap();
        }
        pitch.push(out.pitch[0]);
    }
    assert!(pitch[0] > 1e-3, "nose-up: {pitch:?}");
    assert_eq!(pitch[0].to_bits(), pitch[1].to_bits());
}

#[test]
fn equal_fill_on_a_symmetric_hull_keeps_pitch_at_zero() {
    let mut one = One::new(symmetric());
    let mut max_pitch: f64 = 0.0;
    for k in 0..300 {
        let c = if k < 30 { 0.5 } else { 0.0 };
        one.step(&[c, c]);
        max_pitch = max_pitch.max(one.out.pitch[0].abs());
    }
    assert!(one.depth() > 20.0, "it sinks: {}", one.depth());
    assert!(max_pitch < 1e-12, "pitch reached {max_pitch}");
}

#[test]
fn mirrored_tank_commands_give_mirrored_pitch() {
    let mut a = One::new(symmetric());
    let mut b = One::new(symmetric());
    for k in 0..400 {
        let (c1, c2) = if k < 40 {
            (0.7, 0.2)
        } else if k < 200 {
            (0.0, 0.0)
        } else {
            (-0.3, 0.1)
        };
        a.step(&[c1, c2]);
        b.step(&[c2, c1]);
        let (pa, pb) = (a.out.pitch[0], b.out.pitch[0]);
        assert!((pa + pb).abs() <= 1e-9 * pa.abs().max(1e-6), "step {k}: {pa} vs {pb}");
        assert!((a.depth() - b.depth()).abs() <= 1e-9 * a.depth().max(1.0), "step {k}");
    }
    assert!(a.out.pitch[0].abs() > 1e-3, "the test must actually pitch the vehicle");
}

/// Integrate the bare model with RK4 from `s0` (no pumps, nominal conditions).
fn integrate(p: &Params, s0: State, dt: f64, duration: f64, mut each: impl FnMut(f64, &State)) -> State {
    let auv = Auv::new(p);
    let c = nominal_conditions(p);
    let mut s = s0;
    let steps = (duration / dt).round() as usize;
    for k in 0..steps {
        rk4_step(&auv, &c, &mut s, &[0.0; 2], k as f64 * dt, dt, p.vbs.tank_capacity);
        each((k + 1) as f64 * dt, &s);
    }
    s
}

/// Mean period between upward zero crossings of the pitch.
fn pitch_period(p: &Params, theta0: f64) -> f64 {
    let mut crossings = vec![];
    let mut prev = theta0;
    let mut prev_t = 0.0;
    integrate(p, [0.0, 0.0, theta0, 50.0, 0.0, 0.0], 0.01, 400.0, |t, s| {
        if prev < 0.0 && s[THETA] >= 0.0 {
            crossings.push(prev_t + (t - prev_t) * (-prev) / (s[THETA] - prev));
        }
        prev = s[THETA];
        prev_t = t;
    });
    assert!(crossings.len() >= 3, "{crossings:?}");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

#[test]
fn small_pitch_oscillations_have_the_pendulum_period() {
    let mut p = quiet_auv();
    p.hydrodynamics.drag_coefficient = 0.0;
    // Without the heave-pitch added-mass coupling the pitch is a pendulum of its own.
    p.hydrodynamics.z_qdot = 0.0;
    p.hydrodynamics.m_wdot = 0.0;
    for cg_z in [0.010, 0.015, 0.020] {
        p.mass.cg_z = cg_z;
        let auv = Auv::new(&p);
        let weight = auv.mass * p.water.gravity;
        let expect =
            2.0 * std::f64::consts::PI * ((auv.pitch_inertia - auv.derivatives.m_qdot) / (cg_z * weight)).sqrt();
        let got = pitch_period(&p, 0.01);
        assert!((got / expect - 1.0).abs() < 0.01, "z_G {cg_z}: {got} s vs {expect} s");
    }
}

#[test]
fn surge_speed_terms_act_as_their_signs_say() {
    let mut p = quiet_auv();
    p.hydrodynamics.drag_coefficient = 0.0;
    // Heave: Z_w < 0 damps w; at U = 0 (drag off) nothing does.
    let still = integrate(&p, [0.05, 0.0, 0.0, 50.0, 0.0, 0.0], 0.05, 20.0, |_, _| {});
    assert!((still[W] - 0.05).abs() < 1e-12, "{still:?}");
    p.hydrodynamics.surge_speed = 1.0;
    let moving = integrate(&p, [0.05, 0.0, 0.0, 50.0, 0.0, 0.0], 0.05, 20.0, |_, _| {});
    assert!(moving[W].abs() < 0.5 * 0.05, "Z_w should damp heave: {moving:?}");

    // Pitch: M_q < 0 damps the oscillation; the U = 0 pendulum keeps its amplitude.
    let amplitude = |u: f64| {
        let mut p = quiet_auv();
        p.hydrodynamics.drag_coefficient = 0.0;
        p.hydrodynamics.surge_speed = u;
        let mut late_max: f64 = 0.0;
        integrate(&p, [0.0, 0.0, 0.02, 50.0, 0.0, 0.0], 0.05, 300.0, |t, s| {
            if t > 200.0 {
                late_max = late_max.max(s[THETA].abs());
            }
        });
        late_max
    };
    assert!(amplitude(0.0) > 0.019, "{}", amplitude(0.0));
    assert!(
        amplitude(0.5) < 0.5 * amplitude(0.0),
        "{} vs {}",
        amplitude(0.5),
        amplitude(0.0)
    );

    // Kinematics: nose-up pitch with forward speed rises (z decreases): zdot = -U sin(theta).
    let mut p = quiet_auv();
    p.hydrodynamics.surge_speed = 1.0;
    let s = integrate(&p, [0.0, 0.0, 0.05, 50.0, 0.0, 0.0], 0.05, 1.0, |_, _| {});
    assert!(s[Z] < 50.0 - 0.04, "{s:?}");
    p.hydrodynamics.surge_speed = 0.0;
    let s = integrate(&p, [0.0, 0.0, 0.05, 50.0, 0.0, 0.0], 0.05, 1.0, |_, _| {});
    assert!((s[Z] - 50.0).abs() < 1e-3, "{s:?}");
}

#[test]
fn the_surface_holds_a_light_vehicle() {
    let mut one = One::new(quiet_auv());
    for _ in 0..200 {
        one.step(&[-1.0, -1.0]);
        assert!(one.depth() >= 0.0);
        assert!(one.out.heave_velocity[0] >= 0.0);
    }
    assert_eq!(one.depth(), 0.0);
    assert!(
        one.out.ballast[0] < -2.4,
        "expelled at the surface: {}",
        one.out.ballast[0]
    );
}

/// Reference drag sums by brute force: composite Gauss-Legendre over many pieces, with the
/// kink of w_l |w_l| (at x = w_r / q) as a piece boundary.
fn reference_drag(p: &Params, w_r: f64, q: f64) -> (f64, f64) {
    let auv = Auv::new(p);
    let cb = auv.geometry.cb_from_nose;
    let (x_min, x_max) = (cb - p.hull.length, cb);
    let mut cuts: Vec<f64> = (0..=4000)
        .map(|k| x_min + (x_max - x_min) * k as f64 / 4000.0)
        .collect();
    if q != 0.0 && (x_min..x_max).contains(&(w_r / q)) {
        cuts.push(w_r / q);
    }
    cuts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let (mut f, mut m) = (0.0, 0.0);
    for pair in cuts.windows(2) {
        let g = |x: f64| {
            let b = 2.0 * radius(&p.hull, cb - x);
            let wl = w_r - x * q;
            b * wl * wl.abs()
        };
        f += quadrature::integrate(6, pair[0], pair[1], g);
        m += quadrature::integrate(6, pair[0], pair[1], |x| g(x) * x);
    }
    (f, m)
}

/// (relative heave velocity, pitch rate) pairs for the drag tests: no pitch rate, a split point
/// on the hull and off it, both signs.
const DRAG_CASES: [(f64, f64); 6] = [
    (0.25, 0.0),
    (0.2, 0.02),
    (0.01, 0.05),
    (-0.1, -0.01),
    (0.0, 0.03),
    (0.3, -0.4),
];

#[test]
fn drag_integrals_converge_and_match_a_brute_force_reference() {
    // The default hull takes the closed-form moments; a tail exponent of 2.5 takes the table,
    // and doubling its intervals must change the drag by little.
    for tail_exponent in [2.0, 2.5] {
        let mut p = Params::auv();
        p.hull.tail_exponent = tail_exponent;
        assert_eq!(Auv::new(&p).drag.is_closed_form(), tail_exponent == 2.0);
        for (w, q) in DRAG_CASES {
            p.hydrodynamics.drag_table_intervals = Params::auv().hydrodynamics.drag_table_intervals;
            let base = Auv::new(&p).drag_sums(w, q);
            p.hydrodynamics.drag_table_intervals *= 2;
            let fine = Auv::new(&p).drag_sums(w, q);
            let reference = reference_drag(&p, w, q);
            // Scale: the drag of the same speeds with no cancellation.
            let scale = Auv::new(&p).drag_sums(w.abs() + 1.5 * q.abs(), 0.0).0;
            for (got, name) in [(base, "default"), (fine, "doubled")] {
                assert!(
                    (got.0 - reference.0).abs() < 1e-6 * scale,
                    "n_t {tail_exponent}, {name} force at ({w}, {q}): {got:?} vs {reference:?}"
                );
                assert!(
                    (got.1 - reference.1).abs() < 1e-6 * scale,
                    "n_t {tail_exponent}, {name} moment at ({w}, {q}): {got:?} vs {reference:?}"
                );
            }
            assert!((base.0 - fine.0).abs() < 1e-4 * scale && (base.1 - fine.1).abs() < 1e-4 * scale);
        }
    }
}

#[test]
fn closed_form_drag_agrees_with_the_table_on_the_default_hull() {
    let p = Params::auv();
    let auv = Auv::new(&p);
    let cb = auv.geometry.cb_from_nose;
    let table = DragIntegrals::tabulated(&p.hull, cb, 4 * p.hydrodynamics.drag_table_intervals);
    for (w, q) in DRAG_CASES.into_iter().chain([(-0.02, 0.3)]) {
        let (closed, tabulated) = (auv.drag_sums(w, q), table.integrals(w, q));
        let scale = auv.drag_sums(w.abs() + 1.5 * q.abs(), 0.0).0;
        assert!(
            (closed.0 - tabulated.0).abs() < 1e-7 * scale,
            "({w}, {q}): {closed:?} vs {tabulated:?}"
        );
        assert!(
            (closed.1 - tabulated.1).abs() < 1e-7 * scale,
            "({w}, {q}): {closed:?} vs {tabulated:?}"
        );
    }
}

#[test]
fn block_derivatives_equal_the_scalar_model_lane_by_lane() {
    use env_core::model::{BlockConditions, Dynamics, LANES};
    // Setup 3 has a hull outside the closed-form family: the drag comes from the table.
    for setup in 0..4 {
        let mut p = quiet_auv();
        if setup > 0 {
            p.mass.trim_moment = 3.0 * setup as f64 - 4.5;
        }
        if setup == 1 {
            p.water.pycnocline.enabled = true;
            p.water.hull_compressibility = 2e-10;
            p.hydrodynamics.surge_speed = 0.7;
        }
        if setup == 3 {
            p.hull.tail_exponent = 2.5;
        }
        if setup == 2 {
            p.water.current.enabled = true;
            p.hydrodynamics.preset = HydroPreset::Strip;
        }
        let auv = Auv::new(&p);
        let mut c = BlockConditions::default();
        let mut s = [[0.0; LANES]; 6];
        let mut flow = [[0.0; LANES]; 2];
        let mut t = [0.0; LANES];
        for l in 0..LANES {
            let x = l as f64 / LANES as f64 - 0.4;
            c.drag_coefficient[l] = 0.8 + 0.1 * x;
            c.cg_z[l] = 0.015 + 0.01 * x;
            c.trim_mass[l] = x;
            c.water_density[l] = 1025.0 + 3.0 * x;
            c.current_amplitude[l] = 0.03;
            c.current_omega[l] = 0.01;
            c.current_phase[l] = 5.0 * x;
            c.released_mass[l] = if l % 3 == 0 { 1.0 } else { 0.0 };
            s[0][l] = 0.3 * x;
            s[1][l] = if l == 5 { 0.0 } else { 0.02 * x };
            s[2][l] = if l == 7 { 2.5 } else { 0.2 * x };
            s[3][l] = 60.0 * (x + 0.5);
            s[4][l] = 2.0 * x;
            s[5][l] = -x;
            flow[0][l] = 0.05 * x;
            flow[1][l] = -0.02;
            t[l] = 100.0 * l as f64;
        }
        let mut block = [[0.0; LANES]; 6];
        auv.derivatives_block(&c, &s, &flow, &t, &mut block, LANES);
        for l in 0..LANES {
            let scalar = auv.derivatives(
                &c.lane(l),
                &[s[0][l], s[1][l], s[2][l], s[3][l], s[4][l], s[5][l]],
                &[flow[0][l], flow[1][l]],
                t[l],
            );
            for i in 0..6 {
                assert_eq!(
                    block[i][l].to_bits(),
                    scalar[i].to_bits(),
                    "setup {setup} lane {l} component {i}"
                );
            }
        }
    }
}
