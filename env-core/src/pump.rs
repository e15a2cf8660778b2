//! The diaphragm pump and its solenoid valve (docs/model.md section 5).
//!
//! Per physics step the pump state advances through up to three phases (slew to zero, valve
//! switch, slew to the command) with the time it has, so the valve delay and the slew limit hold
//! exactly even when they do not align with the step. The water those phases move is their flow
//! profile (piecewise linear) integrated exactly, clipped piece by piece at the expelling limit
//! of the mid-step head; the ballast rate of the step is that water over the step, then limited
//! by the tank.

use crate::params::Vbs;

/// Valve position: which way a running pump moves water.
pub const VALVE_NONE: f64 = 0.0;
pub const VALVE_FLOOD: f64 = 1.0;
pub const VALVE_EXPEL: f64 = -1.0;

/// Below this the remaining switching time counts as elapsed (absorbs the rounding of
/// repeated subtraction of the physics step).
const TIME_EPS: f64 = 1e-9;

/// The state of one pump. `flow` is signed: positive floods (ballast grows), negative expels.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PumpState {
    pub flow: f64,
    /// VALVE_NONE, VALVE_FLOOD or VALVE_EXPEL.
    pub valve: f64,
    /// Time left in a valve switch (s); the pump gives no flow while positive.
    pub switch_left: f64,
    /// Direction the valve is switching to.
    pub switch_to: f64,
}

/// Pump constants, derived once from the parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Pump {
    pub max_flow: f64,
    pub valve_delay: f64,
    /// Slew rate (kg/s per s).
    pub slew_rate: f64,
    pub rated_pressure: f64,
    pub knee: f64,
    pub idle_power: f64,
    pub efficiency: f64,
    pub capacity: f64,
}

impl Pump {
    pub fn new(v: &Vbs) -> Self {
        Pump {
            max_flow: v.max_flow,
            valve_delay: v.valve_delay,
            slew_rate: v.max_flow / v.slew_time,
            rated_pressure: v.rated_pressure,
            knee: v.pressure_knee,
            idle_power: v.idle_power,
            efficiency: v.efficiency,
            capacity: v.tank_capacity,
        }
    }

    /// Fraction of max_flow the pump can expel against gauge pressure p (Pa).
    #[inline(always)]
    pub fn expel_fraction(&self, pressure: f64) -> f64 {
        ((self.rated_pressure - pressure) / (self.rated_pressure * (1.0 - self.knee))).clamp(0.0, 1.0)
    }

    /// Advance the pump by dt under command c in [-1, 1] (already clipped and finite), with
    /// the tank at `ballast` (kg from neutral), the gauge pressure `pressure` (Pa) at mid-step
    /// and `pressure_end` at the end of the step. Returns the mean flow over the step (kg/s),
    /// the exact integral of the piecewise-linear flow profile divided by dt, so the ballast at
    /// the end of each physics step does not depend on the step length. The tank stays in
    /// [-cap, cap].
    #[inline]
    pub fn advance(
        &self,
        st: &mut PumpState,
        command: f64,
        ballast: f64,
        pressure: f64,
        pressure_end: f64,
        dt: f64,
    ) -> f64 {
        let moved = self.phases(st, command, self.expel_limit(pressure), dt);
        let (flow, mean) = self.limit(st.flow, moved, ballast, pressure, pressure_end, dt);
        st.flow = flow;
        mean
    }

    /// The expelling flow the head at gauge pressure `pressure` allows (kg/s, <= 0).
    #[inline(always)]
    pub fn expel_limit(&self, pressure: f64) -> f64 {
        -self.max_flow * self.expel_fraction(pressure)
    }

    /// The valve and slew phases of [`Pump::advance`]: updates the state and returns the water
    /// moved over the step (kg), before the tank limits. The pump's flow profile over the step
    /// is piecewise linear; the water it moves is that profile clipped at `floor` (the expelling
    /// limit of the head at mid-step), piece by piece, so that a pump slewing into the limit
    /// part-way through the step moves what the limit lets through, not the clipped mean.
    #[inline(always)]
    pub fn phases(&self, st: &mut PumpState, command: f64, floor: f64, dt: f64) -> f64 {
        let target = command * self.max_flow;
        let want = valve_for(target);
        let mut time = dt;
        // Integral of the flow over the step (kg).
        let mut moved = 0.0;
        // At most: finish a switch, slew the other way to zero, switch, slew up.
        for _ in 0..4 {
            if time <= 0.0 {
                break;
            }
            if st.switch_left > 0.0 {
                let used = time.min(st.switch_left);
                st.switch_left -= used;
                time -= used;
                if st.switch_left <= TIME_EPS {
                    st.switch_left = 0.0;
                    st.valve = st.switch_to;
                    // A switch that ends within rounding of the step end leaves no time.
                    if time <= TIME_EPS {
                        time = 0.0;
                    }
                    continue;
                }
                break;
            }
            if want != VALVE_NONE && want != st.valve {
                if st.flow == 0.0 {
                    if self.valve_delay <= 0.0 {
                        st.valve = want;
                    } else {
                        st.switch_left = self.valve_delay;
                        st.switch_to = want;
                    }
                    continue;
                }
                let to_zero = st.flow.abs() / self.slew_rate;
                if to_zero <= time {
                    moved += clipped_area(st.flow, 0.0, to_zero, floor);
                    st.flow = 0.0;
                    time -= to_zero;
                    continue;
                }
                let next = st.flow - st.flow.signum() * self.slew_rate * time;
                moved += clipped_area(st.flow, next, time, floor);
                st.flow = next;
                break;
            }
            let (water, flow) = self.slew(st.flow, target, floor, time);
            moved += water;
            st.flow = flow;
            break;
        }
        moved
    }

    /// Whether [`Pump::phases`] under this command is a plain slew toward it: no valve switch
    /// under way and none needed. Then the phases are exactly `0.0 + slew(flow, target, floor,
    /// dt).0` and `slew(..).1`, which a lane loop computes without branches.
    #[inline(always)]
    pub fn only_slews(&self, st: &PumpState, command: f64) -> bool {
        let target = command * self.max_flow;
        let want = valve_for(target);
        // (A NaN switch time, never reached, fails the first test and takes the full phases.)
        (st.switch_left <= 0.0) & !((want != VALVE_NONE) & (want != st.valve))
    }

    /// Slew from `flow` toward `target` for `time`: (water moved with the flow clipped at
    /// `floor`, the flow at the end).
    #[inline(always)]
    pub fn slew(&self, flow: f64, target: f64, floor: f64, time: f64) -> (f64, f64) {
        let ramp = (target - flow).abs() / self.slew_rate;
        let next = flow + (target - flow).signum() * self.slew_rate * time;
        if ramp <= time {
            (
                clipped_area(flow, target, ramp, floor) + target.max(floor) * (time - ramp),
                target,
            )
        } else {
            (clipped_area(flow, next, time, floor), next)
        }
    }

    /// The pressure and tank limits of [`Pump::advance`]: from the pump's flow at the end of the
    /// phases and the water they moved, (the new end flow, the mean flow over the step).
    /// Branch-free, so that a loop over the lanes of a block vectorises.
    ///
    /// The mean is capped by the head at mid-step (`pressure`), the end flow by the head at the
    /// end of the step (`pressure_end`): the flow the pump keeps is the one it delivers at that
    /// depth, which the next step slews from. (Capping it with the mid-step head left it half a
    /// step behind, which shifted every later valve reversal and made the depth error first
    /// order in the physics step; see BENCHMARKS.md.)
    #[inline(always)]
    pub fn limit(&self, flow: f64, moved: f64, ballast: f64, pressure: f64, pressure_end: f64, dt: f64) -> (f64, f64) {
        self.limit_with(
            flow,
            moved,
            ballast,
            self.expel_limit(pressure),
            self.expel_limit(pressure_end),
            dt,
        )
    }

    /// [`Pump::limit`] given the expelling limits at mid-step and at the end of the step
    /// ([`Pump::expel_limit`] of `pressure` and `pressure_end`): the block computes them once
    /// per lane for both pumps (each is a division).
    #[inline(always)]
    pub fn limit_with(
        &self,
        flow: f64,
        moved: f64,
        ballast: f64,
        expel_limit: f64,
        end_limit: f64,
        dt: f64,
    ) -> (f64, f64) {
        let mut mean = moved / dt;
        // A positive-displacement pump stalls against the head: cap the expelling flow.
        let flow = flow.max(end_limit);
        mean = mean.max(expel_limit);
        // Flow stops at full and at empty.
        let hi = ((self.capacity - ballast) / dt).max(0.0);
        let lo = ((-self.capacity - ballast) / dt).min(0.0);
        let flow = if mean >= hi || mean <= lo { 0.0 } else { flow };
        // mean.clamp(lo, hi), spelt out (lo <= 0 <= hi always) so that no assertion is left in
        // the lane loop.
        let mean = if mean < lo { lo } else { mean };
        let mean = if mean > hi { hi } else { mean };
        (flow, mean)
    }

    /// Electrical power (W) of a pump delivering `flow` at gauge pressure `pressure` in water of
    /// density `density`: P = P0 |Q|/Qmax + p_head |Q| / (rho eta), p_head = p when expelling.
    #[inline(always)]
    pub fn power(&self, flow: f64, pressure: f64, density: f64) -> f64 {
        let q = flow.abs();
        let head = if flow < 0.0 { pressure } else { 0.0 };
        self.idle_power * q / self.max_flow + head * q / (density * self.efficiency)
    }
}

/// The valve position a flow `target` needs (VALVE_NONE for zero).
#[inline(always)]
fn valve_for(target: f64) -> f64 {
    if target > 0.0 {
        VALVE_FLOOD
    } else if target < 0.0 {
        VALVE_EXPEL
    } else {
        VALVE_NONE
    }
}

/// The water moved by a flow that goes linearly from `start` to `end` over `time`, clipped
/// below at `floor`: the area under max(flow, floor). Without clipping it is exactly the
/// trapezoid 0.5 (start + end) time.
#[inline(always)]
fn clipped_area(start: f64, end: f64, time: f64, floor: f64) -> f64 {
    let (start_clipped, end_clipped) = (start < floor, end < floor);
    // Where the line crosses the floor, as a fraction of the piece (used only when it does).
    let s = (floor - start) / if start_clipped != end_clipped { end - start } else { 1.0 };
    if !start_clipped && !end_clipped {
        0.5 * (start + end) * time
    } else if start_clipped && end_clipped {
        floor * time
    } else if start_clipped {
        floor * (s * time) + 0.5 * (floor + end) * ((1.0 - s) * time)
    } else {
        0.5 * (start + floor) * (s * time) + floor * ((1.0 - s) * time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn pump() -> Pump {
        Pump::new(&Params::auv().vbs)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2048))]
        /// What the block kernel's lane loop relies on: when `only_slews`, the phases are the
        /// slew, bit for bit; and `only_slews` is false whenever the valve is or must be switching.
        #[test]
        fn only_slews_means_the_phases_are_the_slew(
            flow_kind in 0usize..4, flow_frac in -1.0f64..1.0,
            valve in proptest::sample::select(vec![VALVE_NONE, VALVE_FLOOD, VALVE_EXPEL]),
            switching in proptest::bool::ANY, left_frac in 0.0f64..1.0,
            command_kind in 0usize..4, command_frac in -1.0f64..1.0,
            dt in proptest::sample::select(vec![0.01, 0.1, 0.125, 0.25, 0.5, 1.0]),
            floor_frac in proptest::sample::select(vec![1.0, 0.0, 0.3, 0.77]),
        ) {
            let p = pump();
            let floor = -floor_frac * p.max_flow;
            let flow = match flow_kind { 0 => 0.0, 1 => p.max_flow, 2 => -p.max_flow, _ => flow_frac * p.max_flow };
            let command = match command_kind { 0 => 0.0, 1 => 1.0, 2 => -1.0, _ => command_frac };
            let st = PumpState {
                flow,
                valve,
                switch_left: if switching { left_frac * p.valve_delay + 1e-3 } else { 0.0 },
                switch_to: -valve,
            };
            let want = if command > 0.0 { VALVE_FLOOD } else if command < 0.0 { VALVE_EXPEL } else { VALVE_NONE };
            proptest::prop_assert_eq!(p.only_slews(&st, command), !switching && (want == VALVE_NONE || want == valve));
            if p.only_slews(&st, command) {
                let mut after = st;
                let moved = p.phases(&mut after, command, floor, dt);
                let (water, end) = p.slew(st.flow, command * p.max_flow, floor, dt);
                proptest::prop_assert_eq!(moved.to_bits(), (0.0 + water).to_bits());
                proptest::prop_assert_eq!(after, PumpState { flow: end, ..st });
            }
        }
    }

    #[test]
    fn clipped_area_is_the_trapezoid_above_the_floor_and_the_integral_across_it() {
        // Unclipped: the trapezoid, bit for bit.
        assert_eq!(clipped_area(0.3, -0.2, 0.7, -0.5), 0.5 * (0.3 + -0.2) * 0.7);
        assert_eq!(clipped_area(-0.6, -0.9, 0.5, -0.5), -0.5 * 0.5);
        // Across the floor: against a fine midpoint sum of max(flow, floor).
        for (a, b, floor) in [
            (0.0, -1.0, -0.4),
            (-1.0, 0.2, -0.3),
            (-0.1, -0.8, -0.5),
            (-0.9, 0.0, 0.0),
        ] {
            let n = 200_000;
            let numeric: f64 = (0..n)
                .map(|i| {
                    let x = (i as f64 + 0.5) / n as f64;
                    (a + (b - a) * x).max(floor) * (0.3 / n as f64)
                })
                .sum();
            let exact = clipped_area(a, b, 0.3, floor);
            assert!((exact - numeric).abs() < 1e-9, "{a} {b} {floor}: {exact} vs {numeric}");
        }
    }

    #[test]
    fn a_pump_slewing_into_its_pressure_limit_moves_only_what_the_limit_lets_through() {
        let p = pump();
        // Half the expelling flow at this head.
        let pressure = p.rated_pressure * (1.0 - 0.5 * (1.0 - p.knee));
        assert!((p.expel_fraction(pressure) - 0.5).abs() < 1e-12);
        let mut st = PumpState {
            flow: 0.0,
            valve: VALVE_EXPEL,
            switch_left: 0.0,
            switch_to: 0.0,
        };
        // One 0.5 s step: the flow ramps from 0 toward -Qmax and meets -Qmax/2 at 0.25 s.
        let mean = p.advance(&mut st, -1.0, 0.0, pressure, pressure, 0.5);
        let expect = -(0.0625 + 0.125) * p.max_flow / 0.5;
        assert!((mean - expect).abs() < 1e-15, "{mean} vs {expect}");
        assert!(
            (st.flow + 0.5 * p.max_flow).abs() < 1e-15,
            "the kept flow is the limit: {}",
            st.flow
        );
    }

    #[test]
    fn first_command_waits_for_the_valve_then_slews() {
        let p = pump();
        let mut st = PumpState::default();
        let dt = 0.1;
        let mut flows = vec![];
        for _ in 0..10 {
            flows.push(p.advance(&mut st, 1.0, 0.0, 0.0, 0.0, dt));
        }
        // 0.5 s of valve switching: five steps with no flow.
        assert!(flows[..5].iter().all(|&f| f == 0.0), "{flows:?}");
        // Then Q_max per 0.5 s: the mean flow of each 0.1 s step is 0.1, 0.3, ... Q_max.
        for (k, f) in flows[5..].iter().enumerate() {
            let expect = (0.2 * k as f64 + 0.1).min(1.0) * p.max_flow;
            assert!((f - expect).abs() < 1e-12, "step {k}: {f} vs {expect}");
        }
        assert!((st.flow - p.max_flow).abs() < 1e-12);
    }

    #[test]
    fn reversal_slews_down_switches_and_slews_up() {
        let p = pump();
        let mut st = PumpState {
            flow: p.max_flow,
            valve: VALVE_FLOOD,
            switch_left: 0.0,
            switch_to: 0.0,
        };
        let dt = 0.1;
        let flows: Vec<f64> = (0..15).map(|_| p.advance(&mut st, -1.0, 0.0, 0.0, 0.0, dt)).collect();
        // 0.5 s down to zero (reaching it at the fifth step), 0.5 s valve, then up the other way.
        let expect_down = [0.9, 0.7, 0.5, 0.3, 0.1];
        for k in 0..5 {
            assert!((flows[k] - expect_down[k] * p.max_flow).abs() < 1e-12, "{flows:?}");
        }
        assert!(flows[5..10].iter().all(|&f| f.abs() < 1e-15), "{flows:?}");
        assert!((flows[10] + 0.1 * p.max_flow).abs() < 1e-12, "{flows:?}");
        assert!((flows[14] + 0.9 * p.max_flow).abs() < 1e-12, "{flows:?}");
        assert!((st.flow + p.max_flow).abs() < 1e-12);
    }

    #[test]
    fn expelling_stops_below_rated_depth() {
        let p = pump();
        let rho_g = 1025.0 * 9.81;
        assert_eq!(p.expel_fraction(rho_g * 50.0), 1.0);
        assert_eq!(p.expel_fraction(6.5e5), 0.0);
        assert_eq!(p.expel_fraction(rho_g * 70.0), 0.0);
        let mid = p.expel_fraction(0.95 * 6.5e5);
        assert!((mid - 0.5).abs() < 1e-12);
        let mut st = PumpState {
            flow: -p.max_flow,
            valve: VALVE_EXPEL,
            switch_left: 0.0,
            switch_to: 0.0,
        };
        let f = p.advance(&mut st, -1.0, 0.0, rho_g * 66.0, rho_g * 66.0, 0.1);
        assert_eq!(f, 0.0);
    }

    #[test]
    fn tank_limits_stop_the_flow() {
        let p = pump();
        let mut st = PumpState {
            flow: p.max_flow,
            valve: VALVE_FLOOD,
            switch_left: 0.0,
            switch_to: 0.0,
        };
        let f = p.advance(&mut st, 1.0, p.capacity - 0.001, 0.0, 0.0, 0.1);
        assert!((f - 0.01).abs() < 1e-12);
        assert_eq!(st.flow, 0.0, "a full tank stops the pump");
        let f = p.advance(&mut st, 1.0, p.capacity, 0.0, 0.0, 0.1);
        assert_eq!(f, 0.0);
    }

    #[test]
    fn power_matches_the_formula() {
        let p = pump();
        let q = p.max_flow;
        assert!((p.power(q, 5e5, 1025.0) - 10.0).abs() < 1e-12, "flooding pays no head");
        let expect = 10.0 + 5e5 * q / (1025.0 * 0.5);
        assert!((p.power(-q, 5e5, 1025.0) - expect).abs() < 1e-9);
        assert_eq!(p.power(0.0, 5e5, 1025.0), 0.0);
    }
}
