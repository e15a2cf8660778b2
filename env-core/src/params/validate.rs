//! The rules every parameter value keeps: [`Params::validate`] checks the whole tree and names
//! the first field that breaks one.

use super::*;
use crate::error::{Error, Result};

impl Params {
    /// Check every value; the first rule broken comes back as [`Error::InvalidParameter`].
    pub fn validate(&self) -> Result<()> {
        let mut v = Validator;
        let h = &self.hull;
        v.positive("hull.length", h.length)?;
        v.positive("hull.max_diameter", h.max_diameter)?;
        v.positive("hull.nose_length", h.nose_length)?;
        v.non_negative("hull.mid_length", h.mid_length)?;
        v.positive("hull.tail_length", h.tail_length)?;
        v.positive("hull.nose_exponent", h.nose_exponent)?;
        v.positive("hull.tail_exponent", h.tail_exponent)?;
        let sum = h.nose_length + h.mid_length + h.tail_length;
        if (sum - h.length).abs() > 1e-9 * h.length {
            return Err(Error::param(
                "hull.length",
                h.length,
                format!("must equal nose_length + mid_length + tail_length = {sum}"),
            ));
        }
        if h.max_diameter >= h.length {
            return Err(Error::param(
                "hull.max_diameter",
                h.max_diameter,
                "must be less than hull.length",
            ));
        }

        let m = &self.mass;
        v.finite("mass.cg_x", m.cg_x)?;
        v.finite("mass.cg_z", m.cg_z)?;
        v.finite("mass.cb_x", m.cb_x)?;
        v.finite("mass.cb_z", m.cb_z)?;
        v.finite("mass.trim_mass", m.trim_mass)?;
        v.finite("mass.trim_moment", m.trim_moment)?;
        v.within("mass.cg_x", m.cg_x, -h.length / 2.0, h.length / 2.0)?;
        v.within("mass.cg_z", m.cg_z, -h.max_diameter / 2.0, h.max_diameter / 2.0)?;
        v.within("mass.cb_z", m.cb_z, -h.max_diameter / 2.0, h.max_diameter / 2.0)?;

        let d = &self.hydrodynamics;
        for (name, x) in [
            ("hydrodynamics.z_qdot", d.z_qdot),
            ("hydrodynamics.z_q", d.z_q),
            ("hydrodynamics.m_wdot", d.m_wdot),
            ("hydrodynamics.m_w", d.m_w),
        ] {
            v.finite(name, x)?;
        }
        // Added masses and damping must not feed energy in.
        v.non_positive("hydrodynamics.z_wdot", d.z_wdot)?;
        v.non_positive("hydrodynamics.m_qdot", d.m_qdot)?;
        v.non_positive("hydrodynamics.z_w", d.z_w)?;
        v.non_positive("hydrodynamics.m_q", d.m_q)?;
        v.non_negative("hydrodynamics.drag_coefficient", d.drag_coefficient)?;
        v.within("hydrodynamics.surge_speed", d.surge_speed, 0.0, 5.0)?;
        if !(16..=65536).contains(&d.drag_table_intervals) {
            return Err(Error::param(
                "hydrodynamics.drag_table_intervals",
                d.drag_table_intervals,
                "must be between 16 and 65536",
            ));
        }

        let b = &self.vbs;
        v.positive("vbs.tank_capacity", b.tank_capacity)?;
        v.within("vbs.forward_tank_arm", b.forward_tank_arm, 0.0, h.length / 2.0)?;
        v.within("vbs.aft_tank_arm", b.aft_tank_arm, 0.0, h.length / 2.0)?;
        v.positive("vbs.max_flow", b.max_flow)?;
        v.non_negative("vbs.valve_delay", b.valve_delay)?;
        v.positive("vbs.slew_time", b.slew_time)?;
        v.positive("vbs.rated_pressure", b.rated_pressure)?;
        v.within_open_high("vbs.pressure_knee", b.pressure_knee, 0.0, 1.0)?;
        v.non_negative("vbs.idle_power", b.idle_power)?;
        if !(b.efficiency > 0.0 && b.efficiency <= 1.0) {
            return Err(Error::param("vbs.efficiency", b.efficiency, "must be in (0, 1]"));
        }

        let s = &self.sensors;
        for (name, e) in [
            ("sensors.depth", &s.depth),
            ("sensors.heave_velocity", &s.heave_velocity),
            ("sensors.pitch", &s.pitch),
            ("sensors.pitch_rate", &s.pitch_rate),
            ("sensors.ballast", &s.ballast),
            ("sensors.pump_flow", &s.pump_flow),
        ] {
            v.non_negative(&format!("{name}.noise"), e.noise)?;
            v.non_negative(&format!("{name}.bias"), e.bias)?;
            v.non_negative(&format!("{name}.quantum"), e.quantum)?;
        }
        v.within("sensors.ballast.bias", s.ballast.bias, 0.0, 0.5)?;

        let w = &self.water;
        v.within("water.density", w.density, 500.0, 2000.0)?;
        v.within("water.gravity", w.gravity, 0.1, 100.0)?;
        v.finite("water.pycnocline.density_jump", w.pycnocline.density_jump)?;
        v.within(
            "water.pycnocline.density_jump",
            w.pycnocline.density_jump.abs(),
            0.0,
            w.density / 10.0,
        )?;
        v.finite("water.pycnocline.center_depth", w.pycnocline.center_depth)?;
        v.positive("water.pycnocline.thickness", w.pycnocline.thickness)?;
        v.within("water.hull_compressibility", w.hull_compressibility, 0.0, 1e-7)?;
        v.range("water.current.amplitude", w.current.amplitude, 0.0, 1.0)?;
        v.range("water.current.period", w.current.period, 1.0, 1e6)?;
        if w.current.period[0] <= 0.0 {
            return Err(Error::param(
                "water.current.period",
                w.current.period[0],
                "must be positive",
            ));
        }
        v.range("water.payload.mass", w.payload.mass, 0.0, 1e3)?;
        v.range("water.payload.release_time", w.payload.release_time, 0.0, 1e9)?;

        let r = &self.randomization;
        v.range("randomization.drag_scale", r.drag_scale, 0.0, 10.0)?;
        v.range(
            "randomization.cg_z",
            r.cg_z,
            -h.max_diameter / 2.0,
            h.max_diameter / 2.0,
        )?;
        v.range("randomization.trim_mass", r.trim_mass, -1e3, 1e3)?;
        v.range("randomization.water_density", r.water_density, 500.0, 2000.0)?;
        v.range("randomization.noise_scale", r.noise_scale, 0.0, 100.0)?;

        let t = &self.timing;
        v.within("timing.physics_step", t.physics_step, 1e-4, 10.0)?;
        v.within("timing.control_period", t.control_period, 1e-4, 100.0)?;
        let ratio = t.control_period / t.physics_step;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio || ratio.round() < 1.0 {
            return Err(Error::param(
                "timing.physics_step",
                t.physics_step,
                format!(
                    "must divide timing.control_period = {} into a whole number of steps",
                    t.control_period
                ),
            ));
        }
        if ratio.round() > 100_000.0 {
            return Err(Error::param(
                "timing.physics_step",
                t.physics_step,
                "gives over 100000 physics steps per control step",
            ));
        }

        let e = &self.episode;
        v.positive("episode.crush_depth", e.crush_depth)?;
        v.within("episode.target_depth", e.target_depth, 0.0, e.crush_depth)?;
        if let Some(range) = e.target_depth_range {
            v.range("episode.target_depth_range", range, 0.0, e.crush_depth)?;
        }
        if let Some(range) = e.start_depth_range {
            // A start at the crush depth would end the episode before its first step.
            v.range("episode.start_depth_range", range, 0.0, e.crush_depth)?;
            v.within_open_high("episode.start_depth_range[1]", range[1], 0.0, e.crush_depth)?;
        }
        v.positive("episode.max_time", e.max_time)?;
        // Above pi it never binds (a tumbling vehicle's pitch is not wrapped): "no limit".
        v.within("episode.pitch_limit", e.pitch_limit, 1e-3, 1e12)?;
        if e.max_time < t.control_period {
            return Err(Error::param(
                "episode.max_time",
                e.max_time,
                "must be at least timing.control_period",
            ));
        }

        let rw = &self.reward;
        v.positive("reward.arrival_band", rw.arrival_band)?;
        v.positive("reward.time_scale", rw.time_scale)?;
        v.positive("reward.hover_scale", rw.hover_scale)?;
        v.positive("reward.energy_scale", rw.energy_scale)?;
        crate::objectives::check_weights("reward.weights", &rw.weights)?;
        if let Some(c) = rw.termination_cost {
            for (name, cost) in crate::objectives::NAMES.iter().zip(c) {
                v.non_negative(&format!("reward.termination_cost ({name})"), cost)?;
            }
        }

        let o = &self.observation;
        v.positive("observation.depth_error_scale", o.depth_error_scale)?;
        v.positive("observation.depth_scale", o.depth_scale)?;
        v.positive("observation.heave_velocity_scale", o.heave_velocity_scale)?;
        v.positive("observation.pitch_scale", o.pitch_scale)?;
        v.positive("observation.pitch_rate_scale", o.pitch_rate_scale)?;
        v.positive("observation.depth_error_fine_scale", o.depth_error_fine_scale)?;
        v.positive("observation.heave_velocity_fine_scale", o.heave_velocity_fine_scale)?;
        v.positive("observation.integral_band", o.integral_band)?;
        v.positive("observation.integral_limit", o.integral_limit)?;

        let a = &self.action;
        v.non_negative("action.ballast_deadband", a.ballast_deadband)?;
        v.within("action.ballast_gain", a.ballast_gain, 1e-6, 1.0)?;
        v.within("action.command_weight", a.command_weight, 1e-3, 1.0)?;
        if !(1..=MAX_SETPOINT_EXPONENT).contains(&a.setpoint_exponent) {
            return Err(Error::param(
                "action.setpoint_exponent",
                a.setpoint_exponent,
                format!("must be an integer in [1, {MAX_SETPOINT_EXPONENT}]"),
            ));
        }
        if matches!(a.mode, ActionMode::Flow | ActionMode::Residual) && a.setpoint_exponent != 1 {
            return Err(Error::param(
                "action.setpoint_exponent",
                a.setpoint_exponent,
                "shapes set-point actions only; with action.mode \"flow\" or \"residual\" it must \
                 be 1 (use \"ballast\" or \"heave_trim\")",
            ));
        }
        v.within("action.residual_scale", a.residual_scale, 1e-3, 2.0)?;
        let needs_estimator = a.mode == ActionMode::Residual || self.observation.estimate;
        if needs_estimator {
            let what = if a.mode == ActionMode::Residual {
                ("action.mode", "\"residual\"")
            } else {
                ("observation.estimate", "true")
            };
            if self.vehicle == Vehicle::Buoy {
                return Err(Error::param(what.0, what.1, "runs the AUV's LQG; the buoy has none"));
            }
            match &self.estimator {
                None => {
                    return Err(Error::param(
                        what.0,
                        what.1,
                        "needs the tuned LQG's design in `estimator` (the environments' keywords \
                         action_mode=\"residual\" and obs_estimate=True fill it in)",
                    ))
                }
                Some(e) => e.validate()?,
            }
        }
        if a.mode == ActionMode::HeaveTrim && self.vehicle == Vehicle::Buoy {
            return Err(Error::param(
                "action.mode",
                "\"heave_trim\"",
                "needs two tanks; the buoy has one (use \"flow\" or \"ballast\")",
            ));
        }

        let bu = &self.buoy;
        v.positive("buoy.mass", bu.mass)?;
        v.non_negative("buoy.added_mass", bu.added_mass)?;
        v.non_negative("buoy.drag_coefficient", bu.drag_coefficient)?;
        v.positive("buoy.projected_area", bu.projected_area)?;
        Ok(())
    }
}

struct Validator;

impl Validator {
    fn finite(&mut self, field: &str, x: f64) -> Result<()> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(Error::param(field, x, "must be a finite number"))
        }
    }
    fn positive(&mut self, field: &str, x: f64) -> Result<()> {
        self.finite(field, x)?;
        if x > 0.0 {
            Ok(())
        } else {
            Err(Error::param(field, x, "must be positive"))
        }
    }
    fn non_negative(&mut self, field: &str, x: f64) -> Result<()> {
        self.finite(field, x)?;
        if x >= 0.0 {
            Ok(())
        } else {
            Err(Error::param(field, x, "must not be negative"))
        }
    }
    fn non_positive(&mut self, field: &str, x: f64) -> Result<()> {
        self.finite(field, x)?;
        if x <= 0.0 {
            Ok(())
        } else {
            Err(Error::param(
                field,
                x,
                "must not be positive (a positive value feeds energy into the motion)",
            ))
        }
    }
    fn within(&mut self, field: &str, x: f64, lo: f64, hi: f64) -> Result<()> {
        self.finite(field, x)?;
        if (lo..=hi).contains(&x) {
            Ok(())
        } else {
            Err(Error::param(field, x, format!("must be in [{lo}, {hi}]")))
        }
    }
    fn within_open_high(&mut self, field: &str, x: f64, lo: f64, hi: f64) -> Result<()> {
        self.finite(field, x)?;
        if x >= lo && x < hi {
            Ok(())
        } else {
            Err(Error::param(field, x, format!("must be in [{lo}, {hi})")))
        }
    }
    fn range(&mut self, field: &str, r: [f64; 2], lo: f64, hi: f64) -> Result<()> {
        self.within(&format!("{field}[0]"), r[0], lo, hi)?;
        self.within(&format!("{field}[1]"), r[1], lo, hi)?;
        if r[0] > r[1] {
            return Err(Error::param(
                field,
                format!("[{}, {}]", r[0], r[1]),
                "must be a range [low, high] with low <= high",
            ));
        }
        Ok(())
    }
}
