//! The analytic linearisation against central differences of the full model.

use env_core::linearize::{linearize, linearize_numeric};
use env_core::params::{HydroPreset, Params};

fn max_abs(m: &[[f64; 6]; 6]) -> f64 {
    m.iter().flatten().fold(0.0, |a: f64, &b| a.max(b.abs()))
}

fn check(p: &Params, depth: f64) {
    let lin = linearize(p, depth).unwrap();
    let num = linearize_numeric(p, depth).unwrap();
    let scale = max_abs(&lin.a);
    for i in 0..6 {
        for j in 0..6 {
            let (a, n) = (lin.a[i][j], num.a[i][j]);
            assert!(
                (a - n).abs() <= 1e-6 * scale.max(a.abs()),
                "A[{i}][{j}] = {a} vs {n} (depth {depth})"
            );
        }
        for j in 0..2 {
            assert!((lin.b[i][j] - num.b[i][j]).abs() <= 1e-9, "B[{i}][{j}]");
        }
    }
}

#[test]
fn analytic_jacobians_match_central_differences() {
    check(&Params::auv(), 60.0);
    check(&Params::auv(), 10.0);
    let mut p = Params::auv();
    p.hydrodynamics.surge_speed = 1.2;
    p.hydrodynamics.preset = HydroPreset::Strip;
    p.mass.cg_x = 0.01;
    p.mass.cb_z = -0.005;
    check(&p, 35.0);
    let mut p = Params::auv();
    p.water.pycnocline.enabled = true;
    p.water.hull_compressibility = 2e-10;
    check(&p, 40.0);
    check(&p, 55.0);
}

#[test]
fn hover_is_neutral_and_the_pitch_restores() {
    let lin = linearize(&Params::auv(), 60.0).unwrap();
    assert_eq!(lin.equilibrium, [0.0, 0.0, 0.0, 60.0, 0.0, 0.0]);
    // Ballast makes the vehicle sink (w grows with m1 + m2) and the forward tank pitches it
    // nose-down; the metacentric term makes the pitch restore.
    assert!(lin.a[0][4] > 0.0 && lin.a[0][5] > 0.0);
    assert!(lin.a[1][4] < 0.0 && lin.a[1][5] > 0.0);
    assert!(lin.a[1][2] < 0.0);
    assert_eq!(lin.a[3][0], 1.0);
    // With a pycnocline the equilibrium needs ballast to match the denser water.
    let mut p = Params::auv();
    p.water.pycnocline.enabled = true;
    let lin = linearize(&p, 60.0).unwrap();
    assert!(lin.equilibrium[4] > 0.0 && lin.equilibrium[5] > 0.0);
}

#[test]
fn bad_requests_are_refused() {
    assert!(linearize(&Params::auv(), f64::NAN).is_err());
    assert!(linearize(&Params::auv(), 150.0).is_err());
    assert!(linearize(&Params::buoy(), 1.0).is_err());
}
