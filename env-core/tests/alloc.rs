//! The step (and the autoreset step) allocates nothing (a counting global allocator watches it).

use env_core::{BatchEnv, Params, StepOutput};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_allocates_nothing() {
    for p in [Params::auv(), Params::buoy()] {
        let mut p = p;
        p.randomization.enabled = true;
        p.water.current.enabled = true;
        p.water.pycnocline.enabled = true;
        let n = 100;
        let mut env = BatchEnv::new(p, n, 3).unwrap();
        let mut out = StepOutput::new(&env);
        let actions: Vec<f64> = (0..n * env.tanks()).map(|k| (k % 5) as f64 / 2.0 - 1.0).collect();
        env.step(&actions, out.buffers()).unwrap();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for _ in 0..50 {
            env.step(&actions, out.buffers()).unwrap();
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(after - before, 0, "{} allocations in 50 steps", after - before);
        // The next-step autoreset's fused step, resets included.
        let reset: Vec<bool> = (0..n).map(|i| i % 7 == 0).collect();
        env.step_autoreset(&actions, &reset, out.buffers()).unwrap();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for _ in 0..50 {
            env.step_autoreset(&actions, &reset, out.buffers()).unwrap();
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "{} allocations in 50 autoreset steps",
            after - before
        );
    }
}
