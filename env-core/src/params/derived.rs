//! Quantities computed from the parameter tree: step counts, the objectives' per-step bounds,
//! scales and termination costs, the number of tanks.

use super::*;

impl Params {
    /// Physics steps per control step.
    pub fn substeps(&self) -> usize {
        (self.timing.control_period / self.timing.physics_step).round() as usize
    }

    /// Control steps in the horizon, `max_time / control_period` rounded up.
    pub fn horizon_steps(&self) -> u64 {
        (self.episode.max_time / self.timing.control_period - 1e-9)
            .ceil()
            .max(1.0) as u64
    }

    /// The largest per-step cost of each objective on a step the vehicle survives, in SI units
    /// ([`crate::objectives::NAMES`] order; the costs are clipped to them, which only a
    /// terminating step can need):
    /// - arrival time: one control period T (s);
    /// - hover error: arrival_band^2 T (the error counts up to the band);
    /// - energy: each pump draws at most idle_power + rated_pressure max_flow / (rho eta) (it
    ///   cannot expel against more than its rated head), over one control period, with rho the
    ///   lowest water density the parameters allow (J).
    pub fn objective_bounds(&self) -> [f64; crate::objectives::COUNT] {
        let rw = &self.reward;
        let w = &self.water;
        let mut density = w.density;
        if self.randomization.enabled {
            density = density.min(self.randomization.water_density[0]);
        }
        if w.pycnocline.enabled {
            density -= w.pycnocline.density_jump.abs();
        }
        let v = &self.vbs;
        let period = self.timing.control_period;
        let power = v.idle_power + v.rated_pressure * v.max_flow / (density.max(1.0) * v.efficiency);
        [
            period,
            rw.arrival_band * rw.arrival_band * period,
            self.tanks() as f64 * power * period,
        ]
    }

    /// Each objective's cost on a terminating step, in SI units: `reward.termination_cost`, or
    /// by default (horizon_steps + 1) x [`Params::objective_bounds`]. Then in every objective a
    /// terminated episode costs more than horizon_steps steps at the largest cost, the most any
    /// surviving episode can cost, undiscounted or discounted (docs/model.md section 12).
    pub fn termination_costs(&self) -> [f64; crate::objectives::COUNT] {
        self.reward.termination_cost.unwrap_or_else(|| {
            // In f64: a huge max_time saturates horizon_steps at u64::MAX, where + 1 would overflow.
            let steps = self.horizon_steps() as f64 + 1.0;
            self.objective_bounds().map(|b| steps * b)
        })
    }

    /// The objectives' scales in SI units, [`crate::objectives::NAMES`] order: the vector
    /// reward is minus each cost over its scale.
    pub fn objective_scales(&self) -> [f64; crate::objectives::COUNT] {
        let rw = &self.reward;
        [rw.time_scale, rw.hover_scale, rw.energy_scale]
    }

    /// The scalar cost of a terminating step at weights `w`: sum_j w_j C_j / scale_j.
    pub fn termination_cost(&self, w: &[f64; crate::objectives::COUNT]) -> f64 {
        crate::objectives::weighted(
            w,
            &crate::objectives::scaled(&self.termination_costs(), &self.objective_scales()),
        )
    }

    /// Number of pumps (and tanks) of the vehicle.
    pub fn tanks(&self) -> usize {
        match self.vehicle {
            Vehicle::Auv => 2,
            Vehicle::Buoy => 1,
        }
    }
}
