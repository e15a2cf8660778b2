//! The policies' per-step calls allocate nothing (a counting global allocator).

use baselines::{LqgPolicy, LqrPolicy, PidGains, PidPolicy, Policy};
use env_core::{Params, AUV_OBS_DIM};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn act_and_reset_do_not_allocate() {
    let p = Params::auv();
    let n = 64;
    let mut policies: Vec<Box<dyn Policy>> = vec![
        Box::new(LqrPolicy::paper(&p, n).unwrap()),
        Box::new(LqgPolicy::paper(&p, n).unwrap()),
        Box::new(PidPolicy::new(&p, PidGains::default(), n).unwrap()),
    ];
    let obs: Vec<f32> = (0..n * AUV_OBS_DIM).map(|k| ((k % 17) as f32 - 8.0) / 10.0).collect();
    let mut actions = vec![0.0; 2 * n];
    let mask: Vec<bool> = (0..n).map(|i| i % 3 == 0).collect();
    for pol in policies.iter_mut() {
        pol.act(&obs, &mut actions).unwrap();
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..10 {
            pol.act(&obs, &mut actions).unwrap();
            pol.reset(&mask).unwrap();
        }
        assert_eq!(ALLOCS.load(Ordering::SeqCst), before);
        assert!(actions.iter().all(|a| a.is_finite() && a.abs() <= 1.0));
    }
}
