//! `vbs_gym._core.BatchEnv`: N environments of the core stepped together.

use crate::convert;
use crate::errors::{catch, err, Kind, VbsErr, VbsResult};
use crate::outputs::Outputs;
use env_core::batch::{InfoColumn, Width};
use env_core::{BatchEnv as CoreBatch, Params, StepOutput, Vehicle};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::{Mutex, MutexGuard, TryLockError};

/// The defaults a parameter file is read over: "auv", "buoy" (tank test) or "buoy_sea".
pub fn base_params(base: &str) -> VbsResult<Params> {
    match base {
        "auv" => Ok(Params::auv()),
        "buoy" => Ok(Params::buoy()),
        "buoy_sea" => Ok(Params::buoy_sea()),
        other => Err(VbsErr::Raise(
            Kind::Option,
            format!("unknown base {other:?}: use \"auv\", \"buoy\" or \"buoy_sea\""),
        )),
    }
}

/// Parameters from an optional (partial) JSON document over a base.
pub fn params_from(params_json: Option<&str>, base: &str) -> VbsResult<Params> {
    let base = base_params(base)?;
    match params_json {
        None => Ok(base),
        Some(json) => catch(|| Params::from_json_over(&base, json)),
    }
}

/// A batch of `num_envs` environments stepped together by the Rust core.
///
/// `params_json` is a whole or partial parameter document (JSON text) read over the defaults
/// named by `base` ("auv", "buoy" or "buoy_sea"). Environment i starts on the stream of seed
/// `seed + i`. Every method returns fresh NumPy arrays.
///
/// One batch must not be used from two threads at once: a call made while another thread is
/// inside a method of the same batch (a step or reset runs without the GIL) raises
/// `ConcurrentUseError` and changes nothing. Separate batches step in parallel freely.
#[pyclass(module = "vbs_gym._core", name = "BatchEnv", frozen)]
pub struct BatchEnv {
    /// The core and its latest observations; the lock is only ever tried, never waited for.
    shared: Mutex<Shared>,
    num_envs: usize,
    obs_dim: usize,
    tanks: usize,
    vehicle: &'static str,
}

struct Shared {
    inner: CoreBatch,
    /// The latest observation of every environment (n x obs_dim).
    obs: Vec<f32>,
}

impl BatchEnv {
    fn from_core(inner: CoreBatch) -> Self {
        let obs = vec![0.0; inner.num_envs() * inner.obs_dim()];
        BatchEnv::from_shared(Shared { inner, obs })
    }

    fn from_shared(shared: Shared) -> Self {
        let inner = &shared.inner;
        BatchEnv {
            num_envs: inner.num_envs(),
            obs_dim: inner.obs_dim(),
            tanks: inner.tanks(),
            vehicle: match inner.params().vehicle {
                Vehicle::Auv => "auv",
                Vehicle::Buoy => "buoy",
            },
            shared: Mutex::new(shared),
        }
    }

    /// The core, or `ConcurrentUseError` if another thread is using it right now.
    fn lock(&self) -> VbsResult<MutexGuard<'_, Shared>> {
        match self.shared.try_lock() {
            Ok(g) => Ok(g),
            // Panics are caught inside the lock (`guard`), so this is not expected; the data
            // is consistent either way (every core call validates before it changes anything).
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(err(
                Kind::Busy,
                "this environment is in use by another thread (a step or reset is running); one \
                 environment cannot be used from two threads at once: give each thread its own \
                 environment, or serialise the calls with a lock",
            )),
        }
    }
}

impl Shared {
    fn obs_array<'py>(&self, py: Python<'py>, data: Vec<f32>) -> Bound<'py, PyArray2<f32>> {
        let shape = (self.inner.num_envs(), self.inner.obs_dim());
        PyArray2::from_owned_array(py, Array2::from_shape_vec(shape, data).expect("obs length"))
    }

    /// An (n, width) array of a per-tank or per-objective output.
    fn per_row<'py>(&self, py: Python<'py>, data: Vec<f64>, width: usize) -> Bound<'py, PyArray2<f64>> {
        let shape = (self.inner.num_envs(), width);
        PyArray2::from_owned_array(py, Array2::from_shape_vec(shape, data).expect("per-row length"))
    }

    fn index(&self, i: usize) -> VbsResult<usize> {
        if i >= self.inner.num_envs() {
            return Err(err(
                Kind::Option,
                format!(
                    "environment index {i} out of range for {} environments",
                    self.inner.num_envs()
                ),
            ));
        }
        Ok(i)
    }

    /// A step's `(obs, reward, terminated, truncated, info)` as fresh NumPy arrays.
    fn step_items<'py>(&self, py: Python<'py>, mut out: StepOutput) -> VbsResult<[Bound<'py, PyAny>; 5]> {
        let info = self.info_dict(py, out.take_info())?;
        let StepOutput {
            obs,
            reward,
            terminated,
            truncated,
            ..
        } = out;
        Ok([
            self.obs_array(py, obs).into_any(),
            PyArray1::from_vec(py, reward).into_any(),
            PyArray1::from_vec(py, terminated).into_any(),
            PyArray1::from_vec(py, truncated).into_any(),
            info.into_any(),
        ])
    }

    /// The info dict of a step's (or a reset's) info columns, per-tank ones as (n, tanks),
    /// per-objective ones as (n, objectives).
    fn info_dict<'py>(
        &self,
        py: Python<'py>,
        columns: [InfoColumn; env_core::INFO_KEYS.len()],
    ) -> VbsResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for c in columns {
            match c.width {
                Width::Tank | Width::Objective => {
                    let width = self.inner.dims().of(c.width);
                    d.set_item(c.name, self.per_row(py, c.values, width))?
                }
                _ => d.set_item(c.name, PyArray1::from_vec(py, c.values))?,
            }
        }
        Ok(d)
    }
}

#[pymethods]
impl BatchEnv {
    #[new]
    #[pyo3(signature = (params_json=None, *, base="auv", num_envs=1, seed=0, threads=1))]
    fn new(
        py: Python<'_>,
        params_json: Option<&str>,
        base: &str,
        num_envs: usize,
        seed: u64,
        threads: usize,
    ) -> VbsResult<Self> {
        let params = params_from(params_json, base)?;
        let inner = py.detach(|| {
            catch(|| {
                let mut b = CoreBatch::new(params, num_envs, seed)?;
                b.set_threads(threads)?;
                Ok::<_, env_core::Error>(b)
            })
        })?;
        Ok(BatchEnv::from_core(inner))
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Observation length per environment (9 for the AUV, 5 for the buoy).
    #[getter]
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Pumps (and tanks) per environment: 2 for the AUV, 1 for the buoy.
    #[getter]
    fn tanks(&self) -> usize {
        self.tanks
    }

    /// "auv" or "buoy".
    #[getter]
    fn vehicle(&self) -> &'static str {
        self.vehicle
    }

    /// Worker threads used by `step` (results do not depend on it).
    #[getter]
    fn get_threads(&self) -> VbsResult<usize> {
        Ok(self.lock()?.inner.threads())
    }

    #[setter]
    fn set_threads(&self, threads: usize) -> VbsResult<()> {
        let mut g = self.lock()?;
        catch(|| g.inner.set_threads(threads))
    }

    /// The whole parameter tree in use, as JSON text.
    #[getter]
    fn params_json(&self) -> VbsResult<String> {
        Ok(self.lock()?.inner.params().to_json())
    }

    /// Reset the environments selected by `mask` (a bool array or list of length num_envs;
    /// None: all). `seeds` is None (continue each stream) or a list of num_envs ints or Nones.
    /// `target_depths` is None or num_envs floats or Nones: the new episode's target depth (m)
    /// of each environment, None keeping the episode's own (docs/model.md section 12).
    /// `weights` is None or num_envs rows of the objective weights (3 non-negative floats, not
    /// all 0) or Nones, with `reward.preference = "simplex"` only.
    /// Returns `(obs, info)`: the observation of every environment (rows not reset keep their
    /// latest observation) and the reset state as info arrays.
    #[pyo3(signature = (mask=None, seeds=None, target_depths=None, weights=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        mask: Option<&Bound<'py, PyAny>>,
        seeds: Option<&Bound<'py, PyAny>>,
        target_depths: Option<&Bound<'py, PyAny>>,
        weights: Option<&Bound<'py, PyAny>>,
    ) -> VbsResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let n = self.num_envs;
        let mask = convert::mask(mask, n)?;
        let seeds = convert::seeds(seeds, n)?;
        let targets = convert::targets(target_depths, n)?;
        let weights = convert::weights(weights, n)?;
        let mut g = self.lock()?;
        let Shared { inner, obs } = &mut *g;
        let goals = env_core::Goals {
            target_depths: targets.as_deref(),
            weights: weights.as_deref(),
        };
        py.detach(|| catch(|| inner.reset_with(&mask, &seeds, &goals, obs)))?;
        let mut out = StepOutput::new(&g.inner);
        catch(|| g.inner.reset_info(&mask, out.buffers()))?;
        let info = g.info_dict(py, out.take_info())?;
        Ok((g.obs_array(py, g.obs.clone()), info))
    }

    /// Step every environment by one control period. `actions`: float32/float64 array of shape
    /// (num_envs, tanks) (or (tanks,) for one environment), or a list of floats; values outside
    /// [-1, 1] are clipped, NaN or infinite ones raise ActionError before anything changes.
    /// With `active` (bool array or list), only those environments advance; the others keep
    /// their state, stream and latest observation, and get zeros in the other outputs.
    /// Returns `(obs, reward, terminated, truncated, info)`. An environment whose physics went
    /// non-finite in this step is kept at its last finite state and terminated; `faults()`
    /// tells which.
    #[pyo3(signature = (actions, active=None))]
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        active: Option<&Bound<'py, PyAny>>,
    ) -> VbsResult<Bound<'py, PyTuple>> {
        let n = self.num_envs;
        let tanks = self.tanks;
        let actions = convert::actions(actions, n, tanks)?;
        let active = match active.filter(|a| !a.is_none()) {
            None => None,
            Some(a) => Some(convert::active(a, n)?),
        };
        let mut g = self.lock()?;
        let mut out = StepOutput::new(&g.inner);
        out.obs.copy_from_slice(&g.obs);
        let inner = &mut g.inner;
        py.detach(|| catch(|| inner.step_where(&actions, active.as_deref(), out.buffers())))?;
        g.obs.copy_from_slice(&out.obs);
        Ok(PyTuple::new(py, g.step_items(py, out)?)?)
    }

    /// One step of Gymnasium's next-step autoreset in one call: the environments where `reset`
    /// (a bool array or list of num_envs; all False is fine) is set start a new episode
    /// instead of stepping, as `reset(reset)` would start them, and their actions are ignored
    /// (NaN included); the others step under `actions` as `step` does. Returns `(obs, reward,
    /// terminated, truncated, info, faults)`: every row filled (a reset row: its first
    /// observation, its reset info, reward 0, neither terminated nor truncated) and `faults()`
    /// after the step. The same bits as `step(actions, ~reset)` followed by `reset(reset)`.
    ///
    /// `out`: None (fresh arrays) or the `(obs, reward, terminated, truncated, info)` of an
    /// earlier call, whose arrays are then overwritten in place and returned again: no
    /// allocation, for callers that consume each step before the next (`copy=False`).
    #[pyo3(signature = (actions, reset, out=None))]
    fn step_autoreset<'py>(
        &self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        reset: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> VbsResult<Bound<'py, PyTuple>> {
        let n = self.num_envs;
        let actions = convert::actions(actions, n, self.tanks)?;
        let reset = convert::autoreset(reset, n)?;
        let arrays = match out.filter(|o| !o.is_none()) {
            None => Outputs::fresh(py, n, self.obs_dim, self.tanks),
            Some(o) => Outputs::given(o, n, self.obs_dim, self.tanks)?,
        };
        let mut g = self.lock()?;
        let faults = {
            let mut borrowed = arrays.borrow()?;
            let buffers = borrowed.buffers();
            let inner = &mut g.inner;
            py.detach(|| catch(|| inner.step_autoreset(&actions, &reset, buffers)))?;
            g.obs.copy_from_slice(borrowed.obs());
            let mut faults = vec![false; n];
            g.inner.faults(&mut faults)?;
            faults
        };
        arrays.into_tuple(py, vec![PyArray1::from_vec(py, faults).into_any()])
    }

    /// Which environments' latest step went non-finite (a fresh bool array of num_envs). Such
    /// an environment kept its last finite state and its episode terminated; a reset clears
    /// the flag.
    fn faults<'py>(&self, py: Python<'py>) -> VbsResult<Bound<'py, PyArray1<bool>>> {
        let g = self.lock()?;
        let mut v = vec![false; self.num_envs];
        g.inner.faults(&mut v)?;
        Ok(PyArray1::from_vec(py, v))
    }

    /// The latest observation of every environment (a fresh copy).
    fn observations<'py>(&self, py: Python<'py>) -> VbsResult<Bound<'py, PyArray2<f32>>> {
        let g = self.lock()?;
        Ok(g.obs_array(py, g.obs.clone()))
    }

    /// The true plant state of environment i: [w, q, theta, z, m1, m2].
    fn state<'py>(&self, py: Python<'py>, i: usize) -> VbsResult<Bound<'py, PyArray1<f64>>> {
        let g = self.lock()?;
        let i = g.index(i)?;
        let s = g.inner.state(i)?;
        Ok(PyArray1::from_slice(py, &s))
    }

    /// Overwrite the plant state of environment i ([w, q, theta, z, m1, m2]).
    fn set_state(&self, i: usize, state: Vec<f64>) -> VbsResult<()> {
        let mut g = self.lock()?;
        let i = g.index(i)?;
        let s: [f64; 6] = state.as_slice().try_into().map_err(|_| {
            err(
                Kind::Shape,
                format!("state must have 6 values [w, q, theta, z, m1, m2], got {}", state.len()),
            )
        })?;
        catch(|| g.inner.set_state(i, s))
    }

    /// Target depth of each environment's episode (m).
    fn target_depths<'py>(&self, py: Python<'py>) -> VbsResult<Bound<'py, PyArray1<f64>>> {
        let g = self.lock()?;
        let v = (0..self.num_envs)
            .map(|i| g.inner.target_depth(i))
            .collect::<env_core::Result<Vec<_>>>()?;
        Ok(PyArray1::from_vec(py, v))
    }

    /// Elapsed episode time of each environment (s).
    fn times<'py>(&self, py: Python<'py>) -> VbsResult<Bound<'py, PyArray1<f64>>> {
        let g = self.lock()?;
        let v = (0..self.num_envs)
            .map(|i| g.inner.time(i))
            .collect::<env_core::Result<Vec<_>>>()?;
        Ok(PyArray1::from_vec(py, v))
    }

    /// Pump energy used so far in each environment's episode (J).
    fn episode_energies<'py>(&self, py: Python<'py>) -> VbsResult<Bound<'py, PyArray1<f64>>> {
        let g = self.lock()?;
        let v = (0..self.num_envs)
            .map(|i| g.inner.episode_energy(i))
            .collect::<env_core::Result<Vec<_>>>()?;
        Ok(PyArray1::from_vec(py, v))
    }

    /// Everything needed to continue bit-identically (state, parameters, random streams and
    /// the latest observations), as JSON text.
    fn snapshot(&self) -> VbsResult<String> {
        let g = self.lock()?;
        let core = g.inner.snapshot();
        let obs: Vec<f64> = g.obs.iter().map(|&x| x as f64).collect();
        Ok(serde_json::json!({ "core": core, "obs": obs }).to_string())
    }

    /// Rebuild a batch from `snapshot()`.
    #[staticmethod]
    fn restore(py: Python<'_>, snapshot: &str) -> VbsResult<Self> {
        let value: serde_json::Value =
            serde_json::from_str(snapshot).map_err(|e| err(Kind::Snapshot, format!("invalid snapshot: {e}")))?;
        let core = value
            .get("core")
            .and_then(|v| v.as_str())
            .ok_or_else(|| err(Kind::Snapshot, "invalid snapshot: no `core` field"))?
            .to_string();
        let obs: Vec<f32> = value
            .get("obs")
            .and_then(|v| v.as_array())
            .ok_or_else(|| err(Kind::Snapshot, "invalid snapshot: no `obs` field"))?
            .iter()
            .map(|x| x.as_f64().map(|f| f as f32))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| err(Kind::Snapshot, "invalid snapshot: `obs` must hold numbers"))?;
        let inner = py.detach(|| catch(|| CoreBatch::restore(&core)))?;
        if obs.len() != inner.num_envs() * inner.obs_dim() {
            return Err(err(Kind::Snapshot, "invalid snapshot: `obs` length does not match"));
        }
        Ok(BatchEnv::from_shared(Shared { inner, obs }))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> VbsResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let restore = slf.get_type().getattr("restore")?;
        let snap = slf.get().snapshot()?;
        Ok(PyTuple::new(py, [restore, PyTuple::new(py, [snap])?.into_any()])?)
    }

    fn __copy__(&self) -> VbsResult<Self> {
        let g = self.lock()?;
        Ok(BatchEnv::from_shared(Shared {
            inner: g.inner.clone(),
            obs: g.obs.clone(),
        }))
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> VbsResult<Self> {
        self.__copy__()
    }

    fn __repr__(&self) -> String {
        // Never fails: the thread count is left out while another thread uses the batch.
        let threads = match self.shared.try_lock() {
            Ok(g) => format!(", threads={}", g.inner.threads()),
            Err(_) => String::new(),
        };
        format!(
            "BatchEnv(vehicle={:?}, num_envs={}{threads})",
            self.vehicle, self.num_envs
        )
    }
}
