//! The LQG beside the step (env-core's estimator, docs/model.md section 12): the residual
//! action mode with a zero action is the LQG baseline bit for bit (pumps, trajectory and
//! observation), with the estimate observation on.

use baselines::design::estimator;
use baselines::policy::{LqgPolicy, LqrMode, Policy};
use baselines::{design_depth, KalmanDesign, LqrDesign, PAPER_Q, PAPER_R};
use env_core::params::ActionMode;
use env_core::{BatchEnv, Params, StepOutput};

fn tuned(p: &Params) -> (LqrDesign, KalmanDesign) {
    let r = PAPER_R.map(|x| x * 300.0);
    let d = LqrDesign::new(p, design_depth(p), PAPER_Q, r, p.timing.control_period).unwrap();
    let kf = KalmanDesign::default_for(&d, p).unwrap();
    (d, kf)
}

fn check(mut p: Params, n: usize, steps: usize) {
    let (d, kf) = tuned(&p);
    let mut lqg = LqgPolicy::new(&p, d.clone(), kf.clone(), LqrMode::Digital, n).unwrap();
    let mut base = BatchEnv::new(p.clone(), n, 21).unwrap();
    p.estimator = Some(estimator(&d, &kf));
    p.action.mode = ActionMode::Residual;
    p.observation.estimate = true;
    let mut res = BatchEnv::new(p, n, 21).unwrap();
    let dim = base.obs_dim();
    let mut obs = vec![0.0; n * dim];
    let mut obs_res = vec![0.0; n * res.obs_dim()];
    base.reset(&vec![true; n], &vec![Some(5); n], &mut obs).unwrap();
    res.reset(&vec![true; n], &vec![Some(5); n], &mut obs_res).unwrap();
    lqg.reset_all();
    let (mut ob, mut or) = (StepOutput::new(&base), StepOutput::new(&res));
    let mut actions = vec![0.0; n * 2];
    let zero = vec![0.0; n * 2];
    for k in 0..steps {
        lqg.act(&obs, &mut actions).unwrap();
        base.step(&actions, ob.buffers()).unwrap();
        res.step(&zero, or.buffers()).unwrap();
        assert_eq!(ob.depth, or.depth, "step {k}");
        assert_eq!(ob.step_energy, or.step_energy, "step {k}");
        for i in 0..n {
            // The same observation but the last command (the residual env's is its action, 0),
            // then the estimate entries.
            let (a, b) = (
                &ob.obs[i * dim..(i + 1) * dim],
                &or.obs[i * (dim + 6)..i * (dim + 6) + dim],
            );
            assert_eq!(a[..11], b[..11], "step {k}");
            assert_eq!(a[13..], b[13..], "step {k}");
            assert_eq!(b[11..13], [0.0, 0.0]);
        }
        obs.copy_from_slice(&ob.obs);
    }
    // The estimate entries are finite and within their clip.
    let last = &or.obs[dim..dim + 6];
    assert!(last.iter().all(|x| x.is_finite() && x.abs() <= 1.0));
}

#[test]
fn a_zero_residual_is_the_lqg_bit_for_bit() {
    check(Params::auv(), 5, 400);
    let mut p = Params::auv();
    p.episode.target_depth_range = Some([10.0, 60.0]);
    p.randomization.enabled = true;
    p.water.payload.enabled = true;
    check(p, 40, 300);
}
