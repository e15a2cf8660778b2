//! The baselines crate in Python: the Riccati solvers and gains (python-control's conventions),
//! the paper's LQR design, and `BaselinePolicy` (LQR, LQG, PID), batched over environments.
//! The Python classes `vbs_gym.baselines.LQR`, `LQG` and `PID` wrap these.

use crate::batch::params_from;
use crate::errors::{catch, err, Kind, VbsResult};
use numpy::ndarray::{Array1, Array2};
use numpy::{PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vbs_baselines::design::{design_depth, measurement_noise as sensor_noise, KalmanDesign, LqrDesign, NU};
use vbs_baselines::nalgebra::DMatrix;
use vbs_baselines::policy::{LqgPolicy, LqrMode, LqrPolicy, PidGains, PidPolicy, Policy};
use vbs_baselines::{riccati, DEFAULT_PROCESS_NOISE, PAPER_Q, PAPER_R};

fn to_dm(name: &str, a: &PyReadonlyArray2<'_, f64>) -> VbsResult<DMatrix<f64>> {
    let shape = a.shape();
    let view = a.as_array();
    let m = DMatrix::from_fn(shape[0], shape[1], |i, j| view[(i, j)]);
    if m.iter().any(|x| !x.is_finite()) {
        return Err(err(Kind::Option, format!("{name} has NaN or infinite entries")));
    }
    Ok(m)
}

fn to_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]))
}

fn arr2<'py, const R: usize, const C: usize>(py: Python<'py>, m: &[[f64; C]; R]) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((R, C), |(i, j)| m[i][j]))
}

fn arr1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_owned_array(py, Array1::from(v.to_vec()))
}

/// What a solver returns, as NumPy arrays.
trait IntoArrays<'py> {
    type Out;
    fn into_arrays(self, py: Python<'py>) -> Self::Out;
}

impl<'py> IntoArrays<'py> for DMatrix<f64> {
    type Out = Bound<'py, PyArray2<f64>>;
    fn into_arrays(self, py: Python<'py>) -> Self::Out {
        to_py(py, &self)
    }
}

impl<'py> IntoArrays<'py> for (DMatrix<f64>, DMatrix<f64>) {
    type Out = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);
    fn into_arrays(self, py: Python<'py>) -> Self::Out {
        (to_py(py, &self.0), to_py(py, &self.1))
    }
}

/// The one path of every matrix function: check and convert the named arrays, run `solve` on
/// them (a panic or a solver error becomes an exception), and return fresh arrays.
fn solve<'py, const N: usize, T: IntoArrays<'py>>(
    py: Python<'py>,
    inputs: [(&str, PyReadonlyArray2<'py, f64>); N],
    solve: impl FnOnce(&[DMatrix<f64>; N]) -> vbs_baselines::Result<T>,
) -> VbsResult<T::Out> {
    let mut m: [DMatrix<f64>; N] = std::array::from_fn(|_| DMatrix::zeros(0, 0));
    for (slot, (name, a)) in m.iter_mut().zip(&inputs) {
        *slot = to_dm(name, a)?;
    }
    Ok(catch(|| solve(&m))?.into_arrays(py))
}

type Arr<'py> = PyReadonlyArray2<'py, f64>;
type Matrix<'py> = Bound<'py, PyArray2<f64>>;
type Pair<'py> = (Matrix<'py>, Matrix<'py>);

/// Stabilising solution X of A'X + XA - XBR⁻¹B'X + Q = 0.
#[pyfunction]
fn care<'py>(py: Python<'py>, a: Arr<'py>, b: Arr<'py>, q: Arr<'py>, r: Arr<'py>) -> VbsResult<Matrix<'py>> {
    solve(py, [("A", a), ("B", b), ("Q", q), ("R", r)], |[a, b, q, r]| {
        riccati::care(a, b, q, r)
    })
}

/// Stabilising solution X of X = A'XA - A'XB(R + B'XB)⁻¹B'XA + Q.
#[pyfunction]
fn dare<'py>(py: Python<'py>, a: Arr<'py>, b: Arr<'py>, q: Arr<'py>, r: Arr<'py>) -> VbsResult<Matrix<'py>> {
    solve(py, [("A", a), ("B", b), ("Q", q), ("R", r)], |[a, b, q, r]| {
        riccati::dare(a, b, q, r)
    })
}

/// python-control's `lqr(A, B, Q, R)`: (K, X).
#[pyfunction]
fn lqr<'py>(py: Python<'py>, a: Arr<'py>, b: Arr<'py>, q: Arr<'py>, r: Arr<'py>) -> VbsResult<Pair<'py>> {
    solve(py, [("A", a), ("B", b), ("Q", q), ("R", r)], |[a, b, q, r]| {
        riccati::lqr(a, b, q, r)
    })
}

/// python-control's `dlqr(A, B, Q, R)`: (K, X).
#[pyfunction]
fn dlqr<'py>(py: Python<'py>, a: Arr<'py>, b: Arr<'py>, q: Arr<'py>, r: Arr<'py>) -> VbsResult<Pair<'py>> {
    solve(py, [("A", a), ("B", b), ("Q", q), ("R", r)], |[a, b, q, r]| {
        riccati::dlqr(a, b, q, r)
    })
}

/// python-control's `lqe(A, G, C, QN, RN)`: (L, P).
#[pyfunction]
fn lqe<'py>(
    py: Python<'py>,
    a: Arr<'py>,
    g: Arr<'py>,
    c: Arr<'py>,
    qn: Arr<'py>,
    rn: Arr<'py>,
) -> VbsResult<Pair<'py>> {
    let inputs = [("A", a), ("G", g), ("C", c), ("QN", qn), ("RN", rn)];
    solve(py, inputs, |[a, g, c, qn, rn]| riccati::lqe(a, g, c, qn, rn))
}

/// python-control's `dlqe(A, G, C, QN, RN)`: (L, P), L the predictor gain.
#[pyfunction]
fn dlqe<'py>(
    py: Python<'py>,
    a: Arr<'py>,
    g: Arr<'py>,
    c: Arr<'py>,
    qn: Arr<'py>,
    rn: Arr<'py>,
) -> VbsResult<Pair<'py>> {
    let inputs = [("A", a), ("G", g), ("C", c), ("QN", qn), ("RN", rn)];
    solve(py, inputs, |[a, g, c, qn, rn]| riccati::dlqe(a, g, c, qn, rn))
}

/// Zero-order hold at period t: (A_d, B_d).
#[pyfunction]
fn c2d<'py>(py: Python<'py>, a: Arr<'py>, b: Arr<'py>, t: f64) -> VbsResult<Pair<'py>> {
    solve(py, [("A", a), ("B", b)], |[a, b]| riccati::c2d(a, b, t))
}

fn vec_n<const N: usize>(name: &str, v: Option<Vec<f64>>, default: [f64; N]) -> VbsResult<[f64; N]> {
    match v {
        None => Ok(default),
        Some(v) => v
            .try_into()
            .map_err(|v: Vec<f64>| err(Kind::Shape, format!("{name} must have {N} values, got {}", v.len()))),
    }
}

fn design_dict<'py>(py: Python<'py>, d: &LqrDesign) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("target_depth", d.target_depth)?;
    out.set_item("control_period", d.control_period)?;
    out.set_item("q", arr1(py, &d.q))?;
    out.set_item("r", arr1(py, &d.r))?;
    out.set_item("a", arr2(py, &d.a))?;
    out.set_item("b", arr2(py, &d.b))?;
    out.set_item("equilibrium", arr1(py, &d.equilibrium))?;
    out.set_item("gain_continuous", arr2(py, &d.gain_continuous))?;
    out.set_item("riccati_continuous", arr2(py, &d.riccati_continuous))?;
    out.set_item("a_d", arr2(py, &d.a_d))?;
    out.set_item("b_d", arr2(py, &d.b_d))?;
    out.set_item("gain_digital", arr2(py, &d.gain_digital))?;
    out.set_item("riccati_digital", arr2(py, &d.riccati_digital))?;
    out.set_item("care_residual", d.care_residual())?;
    out.set_item("dare_residual", d.dare_residual())?;
    let poles: Vec<(f64, f64)> = d.closed_loop_poles();
    out.set_item("closed_loop_poles", poles)?;
    Ok(out)
}

fn kalman_dict<'py>(py: Python<'py>, k: &KalmanDesign) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("process_noise", arr1(py, &k.process_noise))?;
    out.set_item("measurement_noise", arr1(py, &k.measurement_noise))?;
    out.set_item("qn", arr1(py, &k.qn))?;
    out.set_item("rn", arr1(py, &k.rn))?;
    out.set_item("predictor_gain", arr2(py, &k.predictor_gain))?;
    out.set_item("filter_gain", arr2(py, &k.filter_gain))?;
    out.set_item("covariance", arr2(py, &k.covariance))?;
    Ok(out)
}

fn design_target(p: &env_core::Params, target_depth: Option<f64>) -> f64 {
    target_depth.unwrap_or_else(|| design_depth(p))
}

/// The paper's LQR design (or other diagonal weights) as a dict of arrays.
#[pyfunction]
#[pyo3(signature = (params_json=None, target_depth=None, q=None, r=None, control_period=None, base="auv"))]
fn lqr_design<'py>(
    py: Python<'py>,
    params_json: Option<&str>,
    target_depth: Option<f64>,
    q: Option<Vec<f64>>,
    r: Option<Vec<f64>>,
    control_period: Option<f64>,
    base: &str,
) -> VbsResult<Bound<'py, PyDict>> {
    let p = params_from(params_json, base)?;
    let (q, r) = (vec_n("q", q, PAPER_Q)?, vec_n("r", r, PAPER_R)?);
    let t = control_period.unwrap_or(p.timing.control_period);
    let z = design_target(&p, target_depth);
    let d = catch(|| LqrDesign::new(&p, z, q, r, t))?;
    Ok(design_dict(py, &d)?)
}

const PID_KEYS: [&str; 15] = [
    "depth_kp",
    "depth_ki",
    "depth_kd",
    "depth_integral_band",
    "depth_integral_speed",
    "depth_integral_limit",
    "sum_limit",
    "pitch_kp",
    "pitch_ki",
    "pitch_kd",
    "pitch_integral_limit",
    "diff_limit",
    "ballast_gain",
    "ballast_deadband",
    "filter_time",
];

fn pid_fields(g: &mut PidGains) -> [&mut f64; 15] {
    [
        &mut g.depth_kp,
        &mut g.depth_ki,
        &mut g.depth_kd,
        &mut g.depth_integral_band,
        &mut g.depth_integral_speed,
        &mut g.depth_integral_limit,
        &mut g.sum_limit,
        &mut g.pitch_kp,
        &mut g.pitch_ki,
        &mut g.pitch_kd,
        &mut g.pitch_integral_limit,
        &mut g.diff_limit,
        &mut g.ballast_gain,
        &mut g.ballast_deadband,
        &mut g.filter_time,
    ]
}

fn pid_gains(d: Option<&Bound<'_, PyDict>>) -> PyResult<PidGains> {
    let mut g = PidGains::default();
    if let Some(d) = d {
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let idx = PID_KEYS.iter().position(|n| *n == key).ok_or_else(|| {
                err(
                    Kind::Argument,
                    format!("unknown PID gain {key:?}; the gains are {}", PID_KEYS.join(", ")),
                )
            })?;
            let x: f64 = v.extract()?;
            *pid_fields(&mut g)[idx] = x;
        }
    }
    Ok(g)
}

enum Inner {
    Lqr(Box<LqrPolicy>),
    Lqg(Box<LqgPolicy>),
    Pid(Box<PidPolicy>),
}

impl Inner {
    fn policy(&mut self) -> &mut dyn Policy {
        match self {
            Inner::Lqr(p) => p.as_mut(),
            Inner::Lqg(p) => p.as_mut(),
            Inner::Pid(p) => p.as_mut(),
        }
    }
}

/// A batched baseline policy: `kind` is "lqr", "lqg" or "pid". `act(obs)` maps an (n, 9)
/// float32 array of observations to (n, 2) pump commands; `reset(mask)` forgets the state of
/// the masked environments.
#[pyclass(module = "vbs_gym._core", name = "BaselinePolicy", unsendable)]
pub struct BaselinePolicy {
    inner: Inner,
    kind: String,
    num_envs: usize,
    obs: Vec<f32>,
    actions: Vec<f64>,
}

#[pymethods]
impl BaselinePolicy {
    #[new]
    #[pyo3(signature = (kind, num_envs=1, params_json=None, target_depth=None, mode="digital", q=None, r=None,
                        process_noise=None, measurement_noise=None, pid=None, base="auv"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        kind: &str,
        num_envs: usize,
        params_json: Option<&str>,
        target_depth: Option<f64>,
        mode: &str,
        q: Option<Vec<f64>>,
        r: Option<Vec<f64>>,
        process_noise: Option<Vec<f64>>,
        measurement_noise: Option<Vec<f64>>,
        pid: Option<&Bound<'_, PyDict>>,
        base: &str,
    ) -> VbsResult<Self> {
        let p = params_from(params_json, base)?;
        let mode = match mode {
            "digital" => LqrMode::Digital,
            "continuous" => LqrMode::Continuous,
            other => {
                return Err(err(
                    Kind::Option,
                    format!("mode must be \"digital\" or \"continuous\", got {other:?}"),
                ))
            }
        };
        let (q, r) = (vec_n("q", q, PAPER_Q)?, vec_n("r", r, PAPER_R)?);
        let z = design_target(&p, target_depth);
        let inner = match kind {
            "lqr" => {
                let d = catch(|| LqrDesign::new(&p, z, q, r, p.timing.control_period))?;
                Inner::Lqr(Box::new(catch(|| LqrPolicy::new(&p, d, mode, num_envs))?))
            }
            "lqg" => {
                let d = catch(|| LqrDesign::new(&p, z, q, r, p.timing.control_period))?;
                let w = vec_n("process_noise", process_noise, DEFAULT_PROCESS_NOISE)?;
                let v = vec_n("measurement_noise", measurement_noise, sensor_noise(&p))?;
                let kf = catch(|| KalmanDesign::new(&d, w, v))?;
                Inner::Lqg(Box::new(catch(|| LqgPolicy::new(&p, d, kf, mode, num_envs))?))
            }
            "pid" => {
                let g = pid_gains(pid)?;
                Inner::Pid(Box::new(catch(|| PidPolicy::new(&p, g, num_envs))?))
            }
            other => {
                return Err(err(
                    Kind::Option,
                    format!("kind must be \"lqr\", \"lqg\" or \"pid\", got {other:?}"),
                ))
            }
        };
        Ok(BaselinePolicy {
            inner,
            kind: kind.to_string(),
            num_envs,
            obs: vec![0.0; num_envs * env_core::AUV_OBS_DIM],
            actions: vec![0.0; num_envs * NU],
        })
    }

    #[getter]
    fn kind(&self) -> &str {
        &self.kind
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Pump commands (n, 2) for the observations `obs` (n, 9) float32, C-contiguous.
    fn act<'py>(&mut self, py: Python<'py>, obs: PyReadonlyArray2<'py, f32>) -> VbsResult<Bound<'py, PyArray2<f64>>> {
        let shape = obs.shape();
        if shape != [self.num_envs, env_core::AUV_OBS_DIM] {
            return Err(err(
                Kind::Shape,
                format!(
                    "obs must have shape ({}, {}), got {:?}",
                    self.num_envs,
                    env_core::AUV_OBS_DIM,
                    shape
                ),
            ));
        }
        match obs.as_slice() {
            Ok(s) => self.obs.copy_from_slice(s),
            Err(_) => {
                for (dst, src) in self.obs.iter_mut().zip(obs.as_array().iter()) {
                    *dst = *src;
                }
            }
        }
        let (inner, o, a) = (&mut self.inner, &self.obs, &mut self.actions);
        catch(|| inner.policy().act(o, a))?;
        let out = Array2::from_shape_vec((self.num_envs, NU), self.actions.clone()).expect("action length");
        Ok(PyArray2::from_owned_array(py, out))
    }

    /// Forget the per-environment state where `mask` is true (all when None).
    #[pyo3(signature = (mask=None))]
    fn reset(&mut self, mask: Option<Vec<bool>>) -> VbsResult<()> {
        match mask {
            None => {
                self.inner.policy().reset_all();
                Ok(())
            }
            Some(m) => {
                let inner = &mut self.inner;
                catch(|| inner.policy().reset(&m))
            }
        }
    }

    /// The LQR design (dict of arrays); None for the PID.
    fn design<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        match &self.inner {
            Inner::Lqr(p) => Ok(Some(design_dict(py, &p.design)?)),
            Inner::Lqg(p) => Ok(Some(design_dict(py, &p.lqr)?)),
            Inner::Pid(_) => Ok(None),
        }
    }

    /// The Kalman filter design of the LQG (dict of arrays); None otherwise.
    fn kalman<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        match &self.inner {
            Inner::Lqg(p) => Ok(Some(kalman_dict(py, &p.kalman)?)),
            _ => Ok(None),
        }
    }

    /// The applied 2x6 gain (LQR, LQG); None for the PID.
    fn gain<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        match &self.inner {
            Inner::Lqr(p) => Some(arr2(py, p.gain())),
            Inner::Lqg(p) => Some(arr2(py, p.gain())),
            Inner::Pid(_) => None,
        }
    }

    /// The PID gains as a dict; None otherwise.
    fn pid_gains<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        match &mut self.inner {
            Inner::Pid(p) => {
                let out = PyDict::new(py);
                let mut g = p.gains;
                for (k, v) in PID_KEYS.iter().zip(pid_fields(&mut g)) {
                    out.set_item(*k, *v)?;
                }
                Ok(Some(out))
            }
            _ => Ok(None),
        }
    }
}

/// The design of an LQG (R = `r`, Q the paper's, the default Kalman filter of the sensor
/// model, the digital gain, linearised at the parameters' design depth) as env-core's
/// `estimator` parameter, JSON: what the residual action mode and the estimate observation run
/// beside the step. `params_json` is resolved over `base`'s defaults; its own `estimator`,
/// action mode and estimate flag do not enter the design.
#[pyfunction]
#[pyo3(signature = (params_json=None, base="auv", r=None))]
fn lqg_estimator(params_json: Option<&str>, base: &str, r: Option<Vec<f64>>) -> VbsResult<String> {
    let mut p = params_from(params_json, base)?;
    p.estimator = None;
    p.action.mode = env_core::params::ActionMode::Flow;
    p.observation.estimate = false;
    let r = vec_n("r", r, PAPER_R)?;
    let d = catch(|| LqrDesign::new(&p, design_depth(&p), PAPER_Q, r, p.timing.control_period))?;
    let kf = catch(|| KalmanDesign::default_for(&d, &p))?;
    Ok(serde_json::to_string(&vbs_baselines::design::estimator(&d, &kf)).expect("an estimator serialises"))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(lqg_estimator, m)?)?;
    m.add_function(wrap_pyfunction!(care, m)?)?;
    m.add_function(wrap_pyfunction!(dare, m)?)?;
    m.add_function(wrap_pyfunction!(lqr, m)?)?;
    m.add_function(wrap_pyfunction!(dlqr, m)?)?;
    m.add_function(wrap_pyfunction!(lqe, m)?)?;
    m.add_function(wrap_pyfunction!(dlqe, m)?)?;
    m.add_function(wrap_pyfunction!(c2d, m)?)?;
    m.add_function(wrap_pyfunction!(lqr_design, m)?)?;
    m.add_class::<BaselinePolicy>()?;
    m.add("PAPER_Q", PAPER_Q.to_vec())?;
    m.add("PAPER_R", PAPER_R.to_vec())?;
    m.add("DEFAULT_PROCESS_NOISE", DEFAULT_PROCESS_NOISE.to_vec())?;
    Ok(())
}
