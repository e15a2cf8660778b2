//! The observation: which quantity each entry holds, the scale it is divided by, and the two
//! directions between a physical reading and its float32 row. The one place the layout is
//! written: the batched stepper scales with it, the baselines un-scale with it, and the Python
//! bindings export its names and scales (`_core.AUV_OBS_NAMES`, `_core.observation_scales`).

use crate::params::{Params, Preference, Vehicle};
use crate::sensors::Readings;

/// One entry of an observation row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entry {
    /// Measured depth minus the target depth (m, positive when too deep).
    DepthError,
    /// Depth (m, down positive).
    Depth,
    /// Heave velocity w (m/s, down positive).
    HeaveVelocity,
    /// Pitch theta (rad, nose-up positive).
    Pitch,
    /// Pitch rate q (rad/s).
    PitchRate,
    /// Ballast of tank k relative to neutral (kg).
    Ballast(usize),
    /// Pump flow of tank k (kg/s, positive floods).
    PumpFlow(usize),
    /// The depth error again, as tanh(e / depth_error_fine_scale): hover errors of centimetres
    /// span a good part of [-1, 1] where the 100 m scale shows them as 1e-4.
    DepthErrorFine,
    /// The heave velocity again, as tanh(w / heave_velocity_fine_scale) (hover: cm/s).
    HeaveVelocityFine,
    /// The agent's last action, entry k (clipped to [-1, 1]; 0 after a reset).
    LastCommand(usize),
    /// Integral of the observed depth error (m s), accumulated while |e| < integral_band and
    /// clamped to +-integral_limit; what a memoryless policy needs against a steady offset.
    DepthErrorIntegral,
}

use Entry::*;

/// The AUV's observation, in row order. The first nine entries are the measured quantities on
/// their dive scales (the layout before the learning entries were added, which models trained
/// on it read as a prefix); the rest are the learning entries.
pub const AUV: [Entry; 14] = [
    DepthError,
    Depth,
    HeaveVelocity,
    Pitch,
    PitchRate,
    Ballast(0),
    Ballast(1),
    PumpFlow(0),
    PumpFlow(1),
    DepthErrorFine,
    HeaveVelocityFine,
    LastCommand(0),
    LastCommand(1),
    DepthErrorIntegral,
];

/// The buoy's observation (no pitch, one tank), in row order: five measured entries, then the
/// learning entries.
pub const BUOY: [Entry; 9] = [
    DepthError,
    Depth,
    HeaveVelocity,
    Ballast(0),
    PumpFlow(0),
    DepthErrorFine,
    HeaveVelocityFine,
    LastCommand(0),
    DepthErrorIntegral,
];

/// `row[i] = scale_entry(layout[i])` for each listed index: the indices must be those of the
/// layout, which the arrays' types check (an index past the end does not compile, and a missing
/// one fails the `every_entry_is_written` test).
macro_rules! unrolled {
    ($scales:ident, $m:ident, $fine:ident, $row:ident, $layout:ident, $($i:literal)*) => {
        $($row[$i] = $scales.scale_entry($layout[$i], $m, $fine);)*
    };
}

/// Observation length of the AUV.
pub const AUV_OBS_DIM: usize = AUV.len();
/// Observation length of the buoy.
pub const BUOY_OBS_DIM: usize = BUOY.len();

/// The names of the entries a preference-conditioned observation appends
/// (`reward.preference = "simplex"`): the episode's objective weights over their sum.
pub const WEIGHT_NAMES: [&str; crate::objectives::COUNT] =
    ["weight_arrival_time", "weight_hover_error", "weight_energy"];

/// Whether the observation ends with the objective weights.
pub fn observes_weights(p: &Params) -> bool {
    p.reward.preference != Preference::Fixed
}

/// The names of the entries the estimate observation appends (`observation.estimate`): the
/// tuned LQG's Kalman estimate, deviations from hover, each over its scale and clipped
/// ([`Scales::estimate`]).
pub const ESTIMATE_NAMES: [&str; 6] = [
    "estimate_heave_velocity",
    "estimate_pitch_rate",
    "estimate_pitch",
    "estimate_depth_error",
    "estimate_ballast1",
    "estimate_ballast2",
];

/// The observation's length under `p`: the vehicle's layout, then the weights when
/// preference-conditioned, then the Kalman estimate when asked for.
pub fn obs_dim(p: &Params) -> usize {
    let weights = if observes_weights(p) { WEIGHT_NAMES.len() } else { 0 };
    let estimate = if p.observation.estimate {
        ESTIMATE_NAMES.len()
    } else {
        0
    };
    layout(p.vehicle).len() + weights + estimate
}

/// The names of the observation's entries under `p`, in row order.
pub fn names(p: &Params) -> Vec<&'static str> {
    let mut names: Vec<_> = layout(p.vehicle).iter().map(|e| e.name()).collect();
    if observes_weights(p) {
        names.extend(WEIGHT_NAMES);
    }
    if p.observation.estimate {
        names.extend(ESTIMATE_NAMES);
    }
    names
}

/// The entries of `vehicle`'s observation, in row order.
pub fn layout(vehicle: Vehicle) -> &'static [Entry] {
    match vehicle {
        Vehicle::Auv => &AUV,
        Vehicle::Buoy => &BUOY,
    }
}

impl Entry {
    /// The entry's name as the bindings export it (`ballast1`, `pump_flow2`: tanks count from 1).
    pub fn name(self) -> &'static str {
        match self {
            DepthError => "depth_error",
            Depth => "depth",
            HeaveVelocity => "heave_velocity",
            Pitch => "pitch",
            PitchRate => "pitch_rate",
            Ballast(0) => "ballast1",
            Ballast(_) => "ballast2",
            PumpFlow(0) => "pump_flow1",
            PumpFlow(_) => "pump_flow2",
            DepthErrorFine => "depth_error_fine",
            HeaveVelocityFine => "heave_velocity_fine",
            LastCommand(0) => "last_command1",
            LastCommand(_) => "last_command2",
            DepthErrorIntegral => "depth_error_integral",
        }
    }

    /// Whether the row holds tanh(x / scale) (the fine entries) rather than clip(x / scale).
    #[inline(always)]
    pub fn saturates(self) -> bool {
        matches!(self, DepthErrorFine | HeaveVelocityFine)
    }
}

/// A physical observation before scaling: the readings (or the true state), the depth error,
/// the last action and the depth-error integral.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measured {
    /// Depth minus target (m, positive too deep).
    pub depth_error: f64,
    pub readings: Readings,
    /// The agent's last action (clipped to [-1, 1]).
    pub last_command: [f64; 2],
    /// m s.
    pub depth_error_integral: f64,
    /// The episode's objective weights over their sum (shown only when preference-conditioned).
    pub weights: [f64; crate::objectives::COUNT],
    /// The Kalman estimate (shown only with `observation.estimate`).
    pub estimate: [f64; 6],
}

impl Measured {
    /// The value of one entry, in SI units.
    #[inline(always)]
    pub fn value(&self, e: Entry) -> f64 {
        let r = &self.readings;
        match e {
            DepthError => self.depth_error,
            Depth => r.depth,
            HeaveVelocity => r.heave_velocity,
            Pitch => r.pitch,
            PitchRate => r.pitch_rate,
            Ballast(k) => r.ballast[k],
            PumpFlow(k) => r.pump_flow[k],
            DepthErrorFine => self.depth_error,
            HeaveVelocityFine => r.heave_velocity,
            LastCommand(k) => self.last_command[k],
            DepthErrorIntegral => self.depth_error_integral,
        }
    }

    /// Set one entry's value (the fine entries repeat a dive-scale entry and set nothing).
    #[inline(always)]
    fn set(&mut self, e: Entry, x: f64) {
        let r = &mut self.readings;
        match e {
            DepthError => self.depth_error = x,
            Depth => r.depth = x,
            HeaveVelocity => r.heave_velocity = x,
            Pitch => r.pitch = x,
            PitchRate => r.pitch_rate = x,
            Ballast(k) => r.ballast[k] = x,
            PumpFlow(k) => r.pump_flow[k] = x,
            DepthErrorFine | HeaveVelocityFine => {}
            LastCommand(k) => self.last_command[k] = x,
            DepthErrorIntegral => self.depth_error_integral = x,
        }
    }
}

/// The divisor of each entry: `observation.*_scale` for the motion, the tank capacity for the
/// ballast, the maximum flow for the pump flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    pub vehicle: Vehicle,
    /// m.
    pub depth_error: f64,
    /// m.
    pub depth: f64,
    /// m/s.
    pub heave_velocity: f64,
    /// rad.
    pub pitch: f64,
    /// rad/s.
    pub pitch_rate: f64,
    /// Tank capacity (kg).
    pub capacity: f64,
    /// Maximum pump flow (kg/s).
    pub max_flow: f64,
    /// m.
    pub depth_error_fine: f64,
    /// m/s.
    pub heave_velocity_fine: f64,
    /// m s.
    pub depth_error_integral: f64,
    /// Whether rows end with the objective weights.
    pub weights: bool,
    /// The divisors of the Kalman estimate's entries when the rows end with it: the fine scales
    /// for the heave velocity and the depth error (the estimate is for the hover), the motion
    /// scales for pitch and pitch rate, the capacity for the ballasts.
    pub estimate: Option<[f64; 6]>,
}

impl Scales {
    pub fn new(p: &Params) -> Self {
        let o = &p.observation;
        Scales {
            vehicle: p.vehicle,
            depth_error: o.depth_error_scale,
            depth: o.depth_scale,
            heave_velocity: o.heave_velocity_scale,
            pitch: o.pitch_scale,
            pitch_rate: o.pitch_rate_scale,
            capacity: p.vbs.tank_capacity,
            max_flow: p.vbs.max_flow,
            depth_error_fine: o.depth_error_fine_scale,
            heave_velocity_fine: o.heave_velocity_fine_scale,
            depth_error_integral: o.integral_limit,
            weights: observes_weights(p),
            estimate: p.observation.estimate.then_some([
                o.heave_velocity_fine_scale,
                o.pitch_rate_scale,
                o.pitch_scale,
                o.depth_error_fine_scale,
                p.vbs.tank_capacity,
                p.vbs.tank_capacity,
            ]),
        }
    }

    /// The divisor of one entry.
    #[inline(always)]
    pub fn of(&self, e: Entry) -> f64 {
        match e {
            DepthError => self.depth_error,
            Depth => self.depth,
            HeaveVelocity => self.heave_velocity,
            Pitch => self.pitch,
            PitchRate => self.pitch_rate,
            Ballast(_) => self.capacity,
            PumpFlow(_) => self.max_flow,
            DepthErrorFine => self.depth_error_fine,
            HeaveVelocityFine => self.heave_velocity_fine,
            LastCommand(_) => 1.0,
            DepthErrorIntegral => self.depth_error_integral,
        }
    }

    /// Each entry divided by its scale and clipped to [-1, 1] (the fine entries: tanh of the
    /// ratio), as f32, into `row`.
    #[inline]
    pub fn scale_into(&self, m: &Measured, row: &mut [f32]) {
        let fine = self.fine_ratios(m).map(crate::tanh::tanh);
        self.scale_into_with_fine(m, &fine, row);
    }

    /// The ratios whose tanh the fine entries hold: [depth error / its fine scale, heave
    /// velocity / its fine scale]. The batched stepper takes the tanh of a block's ratios in a
    /// lane loop (two divisions each: one lane at a time they were a chain the core waited on)
    /// and passes them to [`Scales::scale_into_with_fine`].
    #[inline(always)]
    pub fn fine_ratios(&self, m: &Measured) -> [f64; 2] {
        [
            m.value(DepthErrorFine) / self.of(DepthErrorFine),
            m.value(HeaveVelocityFine) / self.of(HeaveVelocityFine),
        ]
    }

    /// [`Scales::scale_into`] given the fine entries' values, tanh of [`Scales::fine_ratios`]
    /// (libm's tanh, in its branch-free form: glibc picks its tanh/expm1 by the CPU's
    /// features, so the same binary could round differently on another machine).
    #[inline]
    pub fn scale_into_with_fine(&self, m: &Measured, fine: &[f64; 2], row: &mut [f32]) {
        // Unrolled per vehicle over its constant layout, so that each entry's match is resolved
        // at compile time: a loop over `layout(vehicle)` evaluated both matches at run time for
        // every entry of every row.
        match self.vehicle {
            Vehicle::Auv => {
                let row: &mut [f32; AUV_OBS_DIM] = (&mut row[..AUV_OBS_DIM]).try_into().unwrap();
                unrolled!(self, m, fine, row, AUV, 0 1 2 3 4 5 6 7 8 9 10 11 12 13);
            }
            Vehicle::Buoy => {
                let row: &mut [f32; BUOY_OBS_DIM] = (&mut row[..BUOY_OBS_DIM]).try_into().unwrap();
                unrolled!(self, m, fine, row, BUOY, 0 1 2 3 4 5 6 7 8);
            }
        }
        let mut base = layout(self.vehicle).len();
        if self.weights {
            for (x, w) in row[base..base + crate::objectives::COUNT].iter_mut().zip(m.weights) {
                *x = w as f32;
            }
            base += crate::objectives::COUNT;
        }
        if let Some(scales) = self.estimate {
            for ((x, v), s) in row[base..base + 6].iter_mut().zip(m.estimate).zip(scales) {
                *x = (v / s).clamp(-1.0, 1.0) as f32;
            }
        }
    }

    /// One entry divided by its scale and clipped to [-1, 1], as f32; the fine entries are
    /// given.
    #[inline(always)]
    fn scale_entry(&self, e: Entry, m: &Measured, fine: &[f64; 2]) -> f32 {
        (match e {
            DepthErrorFine => fine[0],
            HeaveVelocityFine => fine[1],
            _ => (m.value(e) / self.of(e)).clamp(-1.0, 1.0),
        }) as f32
    }

    /// Undo [`Scales::scale_into`] on one row (values the env clipped at ±1 stay clipped;
    /// entries the vehicle lacks stay 0; the fine entries repeat dive-scale ones and are
    /// skipped).
    #[inline]
    pub fn unscale(&self, row: &[f32]) -> Measured {
        let mut m = Measured::default();
        for (&x, &e) in row.iter().zip(layout(self.vehicle)) {
            m.set(e, x as f64 * self.of(e));
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_layouts_match_the_dims() {
        for layout in [&AUV[..], &BUOY[..]] {
            let names: Vec<_> = layout.iter().map(|e| e.name()).collect();
            let mut sorted = names.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), names.len(), "{names:?}");
        }
        assert_eq!(layout(Vehicle::Auv).len(), 14);
        assert_eq!(layout(Vehicle::Buoy).len(), 9);
    }

    /// A reading with a different value in every entry.
    fn sample() -> Measured {
        Measured {
            depth_error: -3.0,
            readings: Readings {
                depth: 57.0,
                heave_velocity: 0.1,
                pitch: 0.05,
                pitch_rate: -0.01,
                ballast: [0.5, -1.0],
                pump_flow: [0.02, -0.03],
            },
            last_command: [0.25, -1.0],
            depth_error_integral: -42.0,
            weights: [0.5, 0.25, 0.25],
            estimate: [0.0; 6],
        }
    }

    #[test]
    fn scale_then_unscale_returns_the_reading_within_f32_rounding() {
        let s = Scales::new(&Params::auv());
        let m = sample();
        let mut row = [0.0f32; AUV_OBS_DIM];
        s.scale_into(&m, &mut row);
        assert_eq!(row[0], (-3.0 / 100.0) as f32);
        assert_eq!(row[5], (0.5 / s.capacity) as f32);
        // The learning entries, by hand: tanh(-3 m / 1 m), tanh(0.1 / 0.05), the action, and
        // the integral over its 100 m s limit.
        assert_eq!(row[9], libm::tanh(-3.0) as f32);
        assert_eq!(row[10], libm::tanh(2.0) as f32);
        assert_eq!(row[11], 0.25);
        assert_eq!(row[12], -1.0);
        assert_eq!(row[13], -0.42);
        let back = s.unscale(&row);
        for e in AUV.into_iter().filter(|e| !e.saturates()) {
            let (a, b) = (back.value(e), m.value(e));
            assert!((a - b).abs() <= 1e-6 * s.of(e), "{e:?}: {a} vs {b}");
        }
    }

    #[test]
    fn every_entry_is_written() {
        // The unrolled rows against the layouts entry by entry, with a distinct value per entry
        // and a row that starts as NaN, so a missing or misplaced index shows.
        let m = sample();
        for p in [Params::auv(), Params::buoy()] {
            let s = Scales::new(&p);
            let layout = layout(p.vehicle);
            let mut row = vec![f32::NAN; layout.len()];
            s.scale_into(&m, &mut row);
            for (i, &e) in layout.iter().enumerate() {
                let fine = s.fine_ratios(&m).map(libm::tanh);
                assert_eq!(
                    row[i].to_bits(),
                    s.scale_entry(e, &m, &fine).to_bits(),
                    "{:?} entry {i}",
                    p.vehicle
                );
            }
        }
    }

    #[test]
    fn values_beyond_the_scale_are_clipped() {
        let s = Scales::new(&Params::buoy());
        let m = Measured {
            depth_error: -500.0,
            readings: Readings {
                depth: 500.0,
                ..Readings::default()
            },
            ..Measured::default()
        };
        let mut row = [0.0f32; BUOY_OBS_DIM];
        s.scale_into(&m, &mut row);
        assert_eq!(row[0], -1.0);
        assert_eq!(row[1], 1.0);
    }
}
