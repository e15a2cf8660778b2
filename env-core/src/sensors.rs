//! Sensor models (docs/model.md section 6): white noise, a per-episode bias, quantisation.
//! The draw pattern is fixed (eight normals per reading, eight per episode) whatever the
//! settings, so switching one sensor's noise off leaves the others' numbers unchanged.

use crate::model::{Lanes, LANES};
use crate::params::{SensorError, Sensors};
use crate::rng::{box_muller, normal_pair, uniform, Stream};

/// Per-episode sensor errors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Biases {
    pub depth: f64,
    pub heave_velocity: f64,
    pub pitch: f64,
    pub pitch_rate: f64,
    /// Relative scale error of each tank's integrated flow sensor.
    pub ballast_scale: [f64; 2],
    pub pump_flow: [f64; 2],
}

/// What the vehicle measures at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Readings {
    pub depth: f64,
    pub heave_velocity: f64,
    pub pitch: f64,
    pub pitch_rate: f64,
    pub ballast: [f64; 2],
    pub pump_flow: [f64; 2],
}

/// The true values the sensors see.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Truth {
    pub depth: f64,
    pub heave_velocity: f64,
    pub pitch: f64,
    pub pitch_rate: f64,
    pub ballast: [f64; 2],
    pub pump_flow: [f64; 2],
}

fn normals8(rng: &mut Stream) -> [f64; 8] {
    let mut out = [0.0; 8];
    for k in 0..4 {
        let (a, b) = normal_pair(rng);
        out[2 * k] = a;
        out[2 * k + 1] = b;
    }
    out
}

/// The eight normals of one reading: drawn from `rng` when the sensors are on, zeros (and no
/// draws) when they are off.
#[inline]
pub fn reading_normals(rng: &mut Stream, s: &Sensors) -> [f64; 8] {
    if s.enabled {
        normals8(rng)
    } else {
        [0.0; 8]
    }
}

/// [`reading_normals`] for the lanes of a block where `run` is set (`rngs[l]` is lane l's
/// stream), the same numbers lane by lane: each lane's uniforms are drawn from its own stream in
/// the scalar order, then the Box-Muller transforms run as lane loops, which vectorise.
#[inline(always)]
pub fn reading_normals_block(rngs: &mut [Stream], run: &[bool; LANES], s: &Sensors, out: &mut [Lanes; 8]) {
    if !s.enabled {
        *out = [[0.0; LANES]; 8];
        return;
    }
    // Lanes that do not run transform u = 1 (ln 1 = 0) and are never read.
    let mut u = [[1.0; LANES]; 8];
    for (l, rng) in rngs.iter_mut().enumerate().take(LANES) {
        if run[l] {
            for row in u.iter_mut() {
                row[l] = uniform(rng);
            }
        }
    }
    // Only the block's environments (a batch smaller than a block has fewer).
    let lanes = rngs.len().min(LANES);
    for k in 0..4 {
        for l in 0..lanes {
            (out[2 * k][l], out[2 * k + 1][l]) = box_muller(u[2 * k][l], u[2 * k + 1][l]);
        }
    }
}

/// Draw the per-episode biases (zero when the sensors are off). `scale` multiplies every sigma.
pub fn draw_biases(rng: &mut Stream, s: &Sensors, scale: f64) -> Biases {
    if !s.enabled {
        return Biases::default();
    }
    let n = normals8(rng);
    Biases {
        depth: scale * s.depth.bias * n[0],
        heave_velocity: scale * s.heave_velocity.bias * n[1],
        pitch: scale * s.pitch.bias * n[2],
        pitch_rate: scale * s.pitch_rate.bias * n[3],
        ballast_scale: [scale * s.ballast.bias * n[4], scale * s.ballast.bias * n[5]],
        pump_flow: [scale * s.pump_flow.bias * n[6], scale * s.pump_flow.bias * n[7]],
    }
}

#[inline(always)]
fn quantise(x: f64, e: &SensorError) -> f64 {
    if e.quantum > 0.0 {
        libm::round(x / e.quantum) * e.quantum
    } else {
        x
    }
}

/// Sample every sensor once.
#[inline]
pub fn read(rng: &mut Stream, s: &Sensors, scale: f64, b: &Biases, t: &Truth) -> Readings {
    read_with(&reading_normals(rng, s), s, scale, b, t)
}

/// [`read`] with the reading's normals already drawn ([`reading_normals`]).
#[inline(always)]
pub fn read_with(n: &[f64; 8], s: &Sensors, scale: f64, b: &Biases, t: &Truth) -> Readings {
    if !s.enabled {
        return Readings {
            depth: t.depth,
            heave_velocity: t.heave_velocity,
            pitch: t.pitch,
            pitch_rate: t.pitch_rate,
            ballast: t.ballast,
            pump_flow: t.pump_flow,
        };
    }
    let noisy = |x: f64, bias: f64, e: &SensorError, k: usize| quantise(x + bias + scale * e.noise * n[k], e);
    Readings {
        depth: noisy(t.depth, b.depth, &s.depth, 0),
        heave_velocity: noisy(t.heave_velocity, b.heave_velocity, &s.heave_velocity, 1),
        pitch: noisy(t.pitch, b.pitch, &s.pitch, 2),
        pitch_rate: noisy(t.pitch_rate, b.pitch_rate, &s.pitch_rate, 3),
        ballast: [
            noisy(t.ballast[0] * (1.0 + b.ballast_scale[0]), 0.0, &s.ballast, 4),
            noisy(t.ballast[1] * (1.0 + b.ballast_scale[1]), 0.0, &s.ballast, 5),
        ],
        pump_flow: [
            noisy(t.pump_flow[0], b.pump_flow[0], &s.pump_flow, 6),
            noisy(t.pump_flow[1], b.pump_flow[1], &s.pump_flow, 7),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::rng::stream;

    fn truth() -> Truth {
        Truth {
            depth: 12.345,
            heave_velocity: 0.1,
            pitch: 0.02,
            pitch_rate: 0.001,
            ballast: [1.0, -0.5],
            pump_flow: [0.05, 0.0],
        }
    }

    #[test]
    fn disabled_sensors_read_the_truth() {
        let mut p = Params::auv().sensors;
        p.enabled = false;
        let mut r = stream(1);
        let b = draw_biases(&mut r, &p, 1.0);
        let got = read(&mut r, &p, 1.0, &b, &truth());
        let t = truth();
        assert_eq!(
            (got.depth, got.ballast, got.pump_flow),
            (t.depth, t.ballast, t.pump_flow)
        );
    }

    #[test]
    fn depth_is_quantised() {
        let p = Params::auv().sensors;
        let mut r = stream(3);
        let b = draw_biases(&mut r, &p, 1.0);
        for _ in 0..100 {
            let got = read(&mut r, &p, 1.0, &b, &truth());
            let steps = got.depth / 0.01;
            assert!((steps - steps.round()).abs() < 1e-6, "{}", got.depth);
        }
    }

    #[test]
    fn noise_statistics_match_the_sigmas() {
        let mut p = Params::auv().sensors;
        for e in [
            &mut p.depth,
            &mut p.heave_velocity,
            &mut p.pitch,
            &mut p.pitch_rate,
            &mut p.ballast,
            &mut p.pump_flow,
        ] {
            e.bias = 0.0;
            e.quantum = 0.0;
        }
        let mut r = stream(5);
        let b = draw_biases(&mut r, &p, 1.0);
        let n = 40_000;
        let mut var = [0.0; 3];
        for _ in 0..n {
            let got = read(&mut r, &p, 1.0, &b, &truth());
            var[0] += (got.depth - truth().depth).powi(2);
            var[1] += (got.pitch - truth().pitch).powi(2);
            var[2] += (got.pump_flow[0] - truth().pump_flow[0]).powi(2);
        }
        let sig = [p.depth.noise, p.pitch.noise, p.pump_flow.noise];
        for k in 0..3 {
            let s = (var[k] / n as f64).sqrt();
            assert!((s / sig[k] - 1.0).abs() < 0.03, "sensor {k}: {s} vs {}", sig[k]);
        }
    }

    #[test]
    fn bias_is_constant_within_an_episode_and_ballast_scale_is_relative() {
        let mut p = Params::auv().sensors;
        p.ballast.noise = 0.0;
        let mut r = stream(9);
        let b = draw_biases(&mut r, &p, 1.0);
        let a = read(&mut r, &p, 1.0, &b, &truth());
        let c = read(&mut r, &p, 1.0, &b, &truth());
        assert_eq!(a.ballast, c.ballast);
        assert!((a.ballast[0] - 1.0 * (1.0 + b.ballast_scale[0])).abs() < 1e-15);
    }
}
