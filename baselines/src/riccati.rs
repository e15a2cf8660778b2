//! Riccati and Lyapunov solvers on nalgebra, and the zero-order-hold discretisation.
//!
//! These run at design time (once per controller), so they work on heap matrices
//! ([`DMatrix`]) of any size; nothing here runs per control step.
//!
//! - [`care`]: A'X + XA - XBR⁻¹B'X + Q = 0, by the matrix sign function of the Hamiltonian
//!   (Newton iteration with determinant scaling), then polished by Newton-Kleinman steps, each a
//!   Kronecker-form Lyapunov solve ([`lyap`]) started from the sign function's stabilising gain.
//! - [`dare`]: X = A'XA - A'XB(R + B'XB)⁻¹B'XA + Q, by the structure-preserving doubling
//!   algorithm, then polished by Hewer (discrete Newton) steps, each a Kronecker-form Stein solve
//!   ([`dlyap`]).
//! - [`lqr`], [`dlqr`], [`lqe`], [`dlqe`]: the gains, with python-control's conventions.
//! - [`c2d`]: the zero-order hold, exp([[A, B], [0, 0]] T) = [[A_d, B_d], [0, I]].

use crate::error::{Error, Result};
use nalgebra::DMatrix;

/// Most sign-function or doubling iterations before giving up.
const MAX_ITER: usize = 100;
/// Most polishing (Newton) steps.
const MAX_POLISH: usize = 20;

fn check_square(name: &str, m: &DMatrix<f64>, n: usize) -> Result<()> {
    if m.nrows() != n || m.ncols() != n {
        return Err(Error::Shape {
            name: name.into(),
            expected: format!("{n}x{n}"),
            got: format!("{}x{}", m.nrows(), m.ncols()),
        });
    }
    Ok(())
}

fn check_finite(name: &str, m: &DMatrix<f64>) -> Result<()> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::Solver(format!("{name} has non-finite entries")))
    }
}

fn check_problem(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<()> {
    let n = a.nrows();
    check_square("A", a, n)?;
    if b.nrows() != n {
        return Err(Error::Shape {
            name: "B".into(),
            expected: format!("{n} rows"),
            got: format!("{} rows", b.nrows()),
        });
    }
    check_square("Q", q, n)?;
    check_square("R", r, b.ncols())?;
    for (name, m) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        check_finite(name, m)?;
    }
    Ok(())
}

fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

fn inverse(name: &str, m: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    m.clone()
        .lu()
        .try_inverse()
        .ok_or_else(|| Error::Solver(format!("{name} is singular")))
}

fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Column-major vec of a matrix.
fn vec_of(m: &DMatrix<f64>) -> nalgebra::DVector<f64> {
    nalgebra::DVector::from_column_slice(m.as_slice())
}

fn unvec(v: &nalgebra::DVector<f64>, n: usize) -> DMatrix<f64> {
    DMatrix::from_column_slice(n, n, v.as_slice())
}

/// Solve the continuous Lyapunov equation A'X + XA + C = 0 by its Kronecker form
/// (I ⊗ A' + A' ⊗ I) vec X = -vec C (n² unknowns: for the small systems here).
pub fn lyap(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    check_square("A", a, n)?;
    check_square("C", c, n)?;
    let at = a.transpose();
    let eye = DMatrix::<f64>::identity(n, n);
    let k = eye.kronecker(&at) + at.kronecker(&eye);
    let x = k
        .lu()
        .solve(&(-vec_of(c)))
        .ok_or_else(|| Error::Solver("Lyapunov operator is singular (A has eigenvalues λi + λj = 0)".into()))?;
    Ok(sym(&unvec(&x, n)))
}

/// Solve the discrete Lyapunov (Stein) equation X = A'XA + C by its Kronecker form
/// (I - A' ⊗ A') vec X = vec C.
pub fn dlyap(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    check_square("A", a, n)?;
    check_square("C", c, n)?;
    let at = a.transpose();
    let k = DMatrix::<f64>::identity(n * n, n * n) - at.kronecker(&at);
    let x = k
        .lu()
        .solve(&vec_of(c))
        .ok_or_else(|| Error::Solver("Stein operator is singular (A has eigenvalues λi λj = 1)".into()))?;
    Ok(sym(&unvec(&x, n)))
}

/// Residual of the CARE, ‖A'X + XA - XBR⁻¹B'X + Q‖₁ / max(1, ‖Q‖₁ + 2‖A'X‖₁ + ‖XGX‖₁).
pub fn care_residual(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let rinv = match inverse("R", r) {
        Ok(m) => m,
        Err(_) => return f64::INFINITY,
    };
    let g = b * rinv * b.transpose();
    let ax = a.transpose() * x;
    let xgx = x * &g * x;
    let res = &ax + ax.transpose() - &xgx + q;
    norm1(&res) / (norm1(q) + 2.0 * norm1(&ax) + norm1(&xgx)).max(1.0)
}

/// Residual of the DARE, relative as in [`care_residual`].
pub fn dare_residual(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let s = r + b.transpose() * x * b;
    let sinv = match inverse("R + B'XB", &s) {
        Ok(m) => m,
        Err(_) => return f64::INFINITY,
    };
    let axa = a.transpose() * x * a;
    let cross = a.transpose() * x * b * sinv * b.transpose() * x * a;
    let res = &axa - &cross + q - x;
    norm1(&res) / (norm1(q) + norm1(&axa) + norm1(&cross) + norm1(x)).max(1.0)
}

/// The stabilising solution X of the continuous algebraic Riccati equation
/// A'X + XA - XBR⁻¹B'X + Q = 0 (Q symmetric positive semi-definite, R symmetric positive
/// definite, (A, B) stabilisable and (Q, A) detectable).
pub fn care(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_problem(a, b, q, r)?;
    let n = a.nrows();
    let rinv = inverse("R", r)?;
    let g = sym(&(b * &rinv * b.transpose()));
    let q = sym(q);
    // Hamiltonian H = [[A, -G], [-Q, -A']].
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-&q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    // Sign function by the scaled Newton iteration Z <- (Z/c + c Z⁻¹)/2, c = |det Z|^(1/2n).
    let mut z = h;
    let mut converged = false;
    for _ in 0..MAX_ITER {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let zinv = lu
            .try_inverse()
            .ok_or_else(|| Error::Solver("the Hamiltonian has eigenvalues on the imaginary axis".into()))?;
        let c = if det.is_finite() && det != 0.0 {
            det.abs().powf(1.0 / (2 * n) as f64)
        } else {
            1.0
        };
        let next = (&z / c + zinv * c) * 0.5;
        let change = norm1(&(&next - &z));
        let size = norm1(&z);
        z = next;
        if change <= 1e-13 * size {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(Error::Solver("the sign function iteration did not converge".into()));
    }
    // The stable subspace is null(W + I) = span [I; X]: [W12; W22 + I] X = -[W11 + I; W21].
    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n)).copy_from(&(z.view((n, n), (n, n)) + &eye));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(z.view((0, 0), (n, n)) + &eye)));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-z.view((n, 0), (n, n))));
    let x = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|e| Error::Solver(format!("sign-function subspace solve failed: {e}")))?;
    let mut x = sym(&x);
    // Newton-Kleinman: K = R⁻¹B'X, (A - BK)'X⁺ + X⁺(A - BK) + Q + K'RK = 0.
    let mut best = care_residual(a, b, &q, r, &x);
    for _ in 0..MAX_POLISH {
        let k = &rinv * b.transpose() * &x;
        let acl = a - b * &k;
        let next = match lyap(&acl, &(&q + k.transpose() * r * &k)) {
            Ok(m) => m,
            Err(_) => break,
        };
        let res = care_residual(a, b, &q, r, &next);
        let change = norm1(&(&next - &x)) / norm1(&next).max(f64::MIN_POSITIVE);
        if res > best && change < 1e-12 {
            break;
        }
        if res <= best {
            best = res;
            x = next;
        }
        if change < 1e-15 {
            break;
        }
    }
    check_finite("X", &x)?;
    if best > 1e-8 {
        return Err(Error::Solver(format!("CARE residual {best:.3e} too large")));
    }
    let abscissa = spectral_abscissa(&(a - &g * &x));
    if abscissa >= 0.0 {
        return Err(Error::Solver(format!(
            "no stabilising solution: A - BK has an eigenvalue with real part {abscissa:.3e} \
             ((A, B) not stabilisable or (Q, A) not detectable)"
        )));
    }
    Ok(x)
}

/// The stabilising solution X of the discrete algebraic Riccati equation
/// X = A'XA - A'XB(R + B'XB)⁻¹B'XA + Q.
pub fn dare(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_problem(a, b, q, r)?;
    let n = a.nrows();
    let rinv = inverse("R", r)?;
    let q = sym(q);
    let eye = DMatrix::<f64>::identity(n, n);
    // Structure-preserving doubling: A_k, G_k, H_k with H_k -> X.
    let mut ak = a.clone();
    let mut gk = sym(&(b * &rinv * b.transpose()));
    let mut hk = q.clone();
    let mut converged = false;
    for _ in 0..MAX_ITER {
        let w = inverse("I + G H", &(&eye + &gk * &hk))?;
        let a_next = &ak * &w * &ak;
        let g_next = sym(&(&gk + &ak * &w * &gk * ak.transpose()));
        let h_next = sym(&(&hk + ak.transpose() * &hk * &w * &ak));
        let change = norm1(&(&h_next - &hk));
        let size = norm1(&h_next);
        ak = a_next;
        gk = g_next;
        hk = h_next;
        check_finite("X", &hk)?;
        if change <= 1e-14 * size {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(Error::Solver("the doubling iteration did not converge".into()));
    }
    // Hewer: K = (R + B'XB)⁻¹B'XA, X⁺ = (A - BK)'X⁺(A - BK) + Q + K'RK.
    let mut x = hk;
    let mut best = dare_residual(a, b, &q, r, &x);
    for _ in 0..MAX_POLISH {
        let s = r + b.transpose() * &x * b;
        let k = inverse("R + B'XB", &s)? * b.transpose() * &x * a;
        let acl = a - b * &k;
        let next = match dlyap(&acl, &(&q + k.transpose() * r * &k)) {
            Ok(m) => m,
            Err(_) => break,
        };
        let res = dare_residual(a, b, &q, r, &next);
        let change = norm1(&(&next - &x)) / norm1(&next).max(f64::MIN_POSITIVE);
        if res <= best {
            best = res;
            x = next;
        } else if change < 1e-12 {
            break;
        }
        if change < 1e-15 {
            break;
        }
    }
    if best > 1e-8 {
        return Err(Error::Solver(format!("DARE residual {best:.3e} too large")));
    }
    let s = r + b.transpose() * &x * b;
    let k = inverse("R + B'XB", &s)? * b.transpose() * &x * a;
    let radius = spectral_radius(&(a - b * k));
    if radius >= 1.0 {
        return Err(Error::Solver(format!(
            "no stabilising solution: A - BK has an eigenvalue of modulus {radius:.6} \
             ((A, B) not stabilisable or (Q, A) not detectable)"
        )));
    }
    Ok(x)
}

/// Continuous LQR, python-control's `lqr(A, B, Q, R)`: K = R⁻¹B'X, u = -Kx. Returns (K, X).
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let x = care(a, b, q, r)?;
    let k = inverse("R", r)? * b.transpose() * &x;
    Ok((k, x))
}

/// Discrete LQR, python-control's `dlqr(A, B, Q, R)`: K = (R + B'XB)⁻¹B'XA. Returns (K, X).
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let x = dare(a, b, q, r)?;
    let s = r + b.transpose() * &x * b;
    let k = inverse("R + B'XB", &s)? * b.transpose() * &x * a;
    Ok((k, x))
}

/// Continuous Kalman-Bucy filter, python-control's `lqe(A, G, C, QN, RN)`: dx = Ax + Gw,
/// y = Cx + v; P solves AP + PA' - PC'RN⁻¹CP + G QN G' = 0 and L = PC'RN⁻¹. Returns (L, P).
pub fn lqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let gqg = g * qn * g.transpose();
    let p = care(&a.transpose(), &c.transpose(), &gqg, rn)?;
    let l = &p * c.transpose() * inverse("RN", rn)?;
    Ok((l, p))
}

/// Discrete steady-state Kalman filter, python-control's `dlqe(A, G, C, QN, RN)`:
/// x[n+1] = Ax[n] + Gw[n], y[n] = Cx[n] + v[n]; P (the a-priori covariance) solves the dual
/// DARE and L = APC'(CPC' + RN)⁻¹ is the predictor gain of
/// x̂[n+1] = Ax̂[n] + Bu[n] + L(y[n] - Cx̂[n]). Returns (L, P).
pub fn dlqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let gqg = g * qn * g.transpose();
    let p = dare(&a.transpose(), &c.transpose(), &gqg, rn)?;
    let s = c * &p * c.transpose() + rn;
    let l = a * &p * c.transpose() * inverse("CPC' + RN", &s)?;
    Ok((l, p))
}

/// Zero-order-hold discretisation at period t: exp([[A, B], [0, 0]] t) = [[A_d, B_d], [0, I]]
/// (python-control's `c2d(sys, t, 'zoh')`). Returns (A_d, B_d).
pub fn c2d(a: &DMatrix<f64>, b: &DMatrix<f64>, t: f64) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    check_square("A", a, n)?;
    if b.nrows() != n {
        return Err(Error::Shape {
            name: "B".into(),
            expected: format!("{n} rows"),
            got: format!("{} rows", b.nrows()),
        });
    }
    if !(t.is_finite() && t > 0.0) {
        return Err(Error::Solver(format!("the sample period must be positive, got {t}")));
    }
    check_finite("A", a)?;
    check_finite("B", b)?;
    let m = b.ncols();
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * t));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * t));
    let e = aug.exp();
    Ok((e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, m)).into_owned()))
}

/// Largest real part of the eigenvalues of a square matrix.
pub fn spectral_abscissa(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Largest modulus of the eigenvalues of a square matrix.
pub fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues().iter().map(|l| l.norm()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn double_integrator() -> (DMatrix<f64>, DMatrix<f64>) {
        (
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        )
    }

    #[test]
    fn care_double_integrator_closed_form() {
        // Q = I, R = 1: X = [[√3, 1], [1, √3]], K = [1, √3].
        let (a, b) = double_integrator();
        let (k, x) = lqr(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        let s3 = 3f64.sqrt();
        let expect = DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]);
        assert!((x - expect).abs().max() < 1e-12);
        assert!((k[(0, 0)] - 1.0).abs() < 1e-12 && (k[(0, 1)] - s3).abs() < 1e-12);
    }

    #[test]
    fn dare_scalar_closed_form() {
        // a = 2, b = 1, q = 1, r = 1: x = a²x - a²x²/(1 + x) + 1 -> x² - 4x - 1 = 0.
        let a = DMatrix::from_element(1, 1, 2.0);
        let b = DMatrix::from_element(1, 1, 1.0);
        let one = DMatrix::from_element(1, 1, 1.0);
        let x = dare(&a, &b, &one, &one).unwrap();
        assert!((x[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-12);
    }

    #[test]
    fn c2d_double_integrator() {
        let (a, b) = double_integrator();
        let (ad, bd) = c2d(&a, &b, 0.5).unwrap();
        let ea = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
        let eb = DMatrix::from_row_slice(2, 1, &[0.125, 0.5]);
        assert!((ad - ea).abs().max() < 1e-14);
        assert!((bd - eb).abs().max() < 1e-14);
    }

    #[test]
    fn lyapunov_solvers_satisfy_their_equations() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.3, 0.0, 0.1, -2.0, 0.5, 0.0, -0.4, -0.7]);
        let c = DMatrix::from_row_slice(3, 3, &[2.0, 0.1, 0.0, 0.1, 1.0, 0.2, 0.0, 0.2, 3.0]);
        let x = lyap(&a, &c).unwrap();
        assert!((a.transpose() * &x + &x * &a + &c).abs().max() < 1e-12);
        let ad = &a * 0.3;
        let y = dlyap(&ad, &c).unwrap();
        assert!((ad.transpose() * &y * &ad + &c - &y).abs().max() < 1e-12);
    }

    #[test]
    fn unstable_open_loop_is_stabilised() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, -0.5, 0.3]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::from_element(1, 1, 0.1);
        let (k, x) = lqr(&a, &b, &q, &r).unwrap();
        assert!(care_residual(&a, &b, &q, &r, &x) < 1e-13);
        assert!(spectral_abscissa(&(&a - &b * &k)) < 0.0);
        let (ad, bd) = c2d(&a, &b, 0.2).unwrap();
        let (kd, xd) = dlqr(&ad, &bd, &q, &r).unwrap();
        assert!(dare_residual(&ad, &bd, &q, &r, &xd) < 1e-13);
        assert!(spectral_radius(&(&ad - &bd * &kd)) < 1.0);
    }

    #[test]
    fn undetectable_imaginary_modes_are_refused() {
        // An undamped oscillator that Q does not see and B cannot reach: no stabilising X.
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0]);
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.0, 0.0, 1.0]));
        let r = DMatrix::identity(1, 1);
        assert!(care(&a, &b, &q, &r).is_err());
        let (ad, bd) = c2d(&a, &b, 0.1).unwrap();
        assert!(dare(&ad, &bd, &q, &r).is_err());
    }

    #[test]
    fn bad_shapes_are_refused() {
        let a = DMatrix::<f64>::identity(2, 2);
        let b = DMatrix::<f64>::zeros(3, 1);
        assert!(care(&a, &b, &a, &DMatrix::identity(1, 1)).is_err());
    }
}
