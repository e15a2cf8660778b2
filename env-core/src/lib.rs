//! # env-core: the physics of vbs-gym
//!
//! An AUV of 3 m with two pump-driven variable-buoyancy systems, hovering with the propeller off
//! (Tiwari and Sharma), and the stand-alone VBS, as specified in the project's `docs/model.md`: Myring hull,
//! the paper's hydrodynamic derivatives (or strip theory), cross-flow drag by quadrature, pumps
//! with valve delay, slew and pressure limits, sensors with noise, bias and quantisation, and
//! optional pycnocline, hull compressibility, vertical current and payload release.
//!
//! ## Batched stepping
//! [`BatchEnv`] holds N environments in struct-of-arrays blocks and steps all of them by one
//! control period (default 1 s = 5 RK4 steps of 0.2 s) per call, filling caller-provided
//! buffers ([`StepBuffers`]) without allocating. Threads split the batch into contiguous
//! blocks; every environment owns its random stream, so the results do not depend on the
//! thread count or the batch size.
//!
//! ## Observation
//! Built from the sensor readings (or, with `observation.mode = "state"`, from the true state),
//! each divided by its scale and clipped to [-1, 1], as f32:
//! AUV `[depth error, depth, heave velocity, pitch, pitch rate, ballast 1, ballast 2,
//! pump flow 1, pump flow 2]`; buoy `[depth error, depth, heave velocity, ballast, pump flow]`.
//! Depth error is measured depth minus target (positive too deep); ballast is divided by the
//! tank capacity, pump flow by the maximum flow, the rest by `observation.*_scale`.
//!
//! ## Action
//! One command per pump in [-1, 1] (positive floods, heavier), the fraction of the maximum flow;
//! values outside are clipped, non-finite values are refused.
//!
//! ## Reward
//! A vector of the benchmark's three objectives ([`objectives`]: arrival time, hover squared
//! error, pump energy), each minus the step's cost over its scale, and the scalar reward, their
//! weighted sum; both are in the step's outputs (`vector_reward`, `reward`).
//!
//! ## Episode
//! Starts at the surface, at rest, neutrally ballasted, pumps off with the valve set for neither
//! direction; target depth `episode.target_depth` or drawn from `episode.target_depth_range`.
//! Terminated at `episode.crush_depth` (seabed or crush depth, default 100 m); truncated when the
//! time reaches `episode.max_time` (default 1200 s).

pub mod auv;
pub mod batch;
pub mod buoy;
pub mod error;
pub mod estimator;
pub mod hull;
pub mod layout;
pub mod linearize;
pub mod log;
pub mod model;
pub mod objectives;
pub mod observation;
pub mod params;
pub mod pump;
pub mod quadrature;
pub mod rng;
pub mod sensors;
pub mod tanh;
pub mod throughput;
pub mod trig;

pub use batch::{BatchEnv, Goals, Plant, StepBuffers, StepOutput, INFO_KEYS, PER_OBJECTIVE_KEYS, PER_TANK_KEYS};
pub use error::{Error, Result};
pub use linearize::{linearize, Linearization};
pub use observation::{AUV_OBS_DIM, BUOY_OBS_DIM};
pub use params::{Params, Vehicle};
