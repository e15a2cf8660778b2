//! What one RK4 stage of the block kernel costs per lane, part by part (no Python): the AUV's
//! block derivatives with the drag's flow-reversal point on the hull in one lane and off it in
//! every lane, the drag integrals alone, and the pitch's sincos. Each is timed over one 32-lane
//! block, compiled for the widest vector extension the CPU has, as the stepper's dispatch does
//! (BENCHMARKS.md, eighth round). `cargo bench -p env-core --bench stage_cost`; criterion's
//! figures are per block: divide by 32 for a lane.

// Lane loops index several arrays in step, as in the kernel.
#![allow(clippy::needless_range_loop)]

use criterion::{criterion_group, criterion_main, Criterion};
use env_core::auv::Auv;
use env_core::batch::{simd, Simd};
use env_core::model::{BlockConditions, Dynamics, Lanes, LANES, Q, THETA, W, Z};
use env_core::Params;
use std::hint::black_box;

/// The stage's parts, inlined into each caller as in the kernel.
#[inline(always)]
fn derivatives(auv: &Auv, c: &BlockConditions, s: &[Lanes; 6], out: &mut [Lanes; 6]) {
    auv.derivatives_block(c, s, &[[0.0; LANES]; 2], &[0.0; LANES], out, LANES);
}

#[inline(always)]
fn drag(auv: &Auv, s: &[Lanes; 6], out: &mut [Lanes; 6]) {
    let (force, moment) = out.split_at_mut(1);
    auv.drag
        .integrals_block(&s[W], &s[Q], &mut force[0], &mut moment[0], LANES);
}

#[inline(always)]
fn sincos(_: &Auv, s: &[Lanes; 6], out: &mut [Lanes; 6]) {
    let (sin, cos) = out.split_at_mut(1);
    for l in 0..LANES {
        (sin[0][l], cos[0][l]) = env_core::trig::sincos(s[THETA][l]);
    }
}

/// `$name_<width>`: `$body` compiled with the vector extension enabled.
macro_rules! widths {
    ($name:ident, $avx2:ident, $avx512:ident, ($($arg:ident: $ty:ty),*), $body:expr) => {
        fn $name($($arg: $ty),*) {
            match simd() {
                // SAFETY: the CPU has the feature (run-time detection in `simd`).
                #[cfg(target_arch = "x86_64")]
                Simd::Avx512 => unsafe { $avx512($($arg),*) },
                // SAFETY: as above.
                #[cfg(target_arch = "x86_64")]
                Simd::Avx2 => unsafe { $avx2($($arg),*) },
                _ => $body,
            }
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        unsafe fn $avx2($($arg: $ty),*) {
            $body
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f")]
        unsafe fn $avx512($($arg: $ty),*) {
            $body
        }
    };
}

widths!(derivatives_wide, derivatives_avx2, derivatives_avx512,
    (auv: &Auv, c: &BlockConditions, s: &[Lanes; 6], out: &mut [Lanes; 6]), derivatives(auv, c, s, out));
widths!(drag_wide, drag_avx2, drag_avx512, (auv: &Auv, s: &[Lanes; 6], out: &mut [Lanes; 6]), drag(auv, s, out));
widths!(sincos_wide, sincos_avx2, sincos_avx512, (auv: &Auv, s: &[Lanes; 6], out: &mut [Lanes; 6]), sincos(auv, s, out));

/// A hovering block: 60 m, a few degrees of pitch, pitch rate 0.01 rad/s and heave velocities
/// that put the flow-reversal point w / q 100 m off the hull, but in lane 0 with `one_on_hull`
/// (w = 0: the reversal at the centre of buoyancy, so the block evaluates the moments).
fn hover_block(one_on_hull: bool) -> [Lanes; 6] {
    let mut s = [[0.0; LANES]; 6];
    for l in 0..LANES {
        s[W][l] = if one_on_hull && l == 0 {
            0.0
        } else {
            1.0 + 0.01 * l as f64
        };
        s[Q][l] = 0.01;
        s[THETA][l] = 0.05 + 0.001 * l as f64;
        s[Z][l] = 60.0;
    }
    s
}

fn stage_cost(crit: &mut Criterion) {
    let p = Params::auv();
    let auv = Auv::new(&p);
    let mut c = BlockConditions::default();
    for l in 0..LANES {
        c.drag_coefficient[l] = p.hydrodynamics.drag_coefficient;
        c.water_density[l] = p.water.density;
    }
    let mut out = [[0.0; LANES]; 6];
    let mut group = crit.benchmark_group("stage_cost");
    for (name, on_hull) in [
        ("derivatives, one lane on the hull", true),
        ("derivatives, all off the hull", false),
    ] {
        let s = hover_block(on_hull);
        group.bench_function(name, |b| b.iter(|| derivatives_wide(&auv, &c, black_box(&s), &mut out)));
    }
    for (name, on_hull) in [("drag, one lane on the hull", true), ("drag, all off the hull", false)] {
        let s = hover_block(on_hull);
        group.bench_function(name, |b| b.iter(|| drag_wide(&auv, black_box(&s), &mut out)));
    }
    let s = hover_block(false);
    group.bench_function("sincos", |b| b.iter(|| sincos_wide(&auv, black_box(&s), &mut out)));
    group.finish();
}

criterion_group!(benches, stage_cost);
criterion_main!(benches);
