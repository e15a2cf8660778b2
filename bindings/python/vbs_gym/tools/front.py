"""``vbs-gym front``: sweep the LQR, LQG, PID and MPC, print their Pareto fronts and hypervolumes in
the objective space per scenario and place the given policies in it (:func:`vbs_gym.front`)."""

from __future__ import annotations

import argparse

from ..evaluation import SCENARIOS
from ..evaluation.front import MPC_ENERGY_WEIGHTS, PID_DEADBANDS, PID_GAIN_SCALES, R_SCALES, front

HELP = ("the classical front in the objective space (LQR/LQG R sweeps, PID dead band and gains, MPC energy "
        "weight), its hypervolumes, and where policies stand")


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", action="append", dest="scenarios", choices=list(SCENARIOS),
                   help="a scenario of the suite; repeat for several (default: all)")
    p.add_argument("--policy", action="append", dest="policies", default=[], metavar="SPEC",
                   help="a policy to place on the front (as vbs-gym eval: mpc, lqr_tuned, model.zip@stats.pkl, ...); repeat")
    p.add_argument("--preference-policy", action="append", dest="preference_policies", default=[], metavar="SPEC",
                   help="a preference-conditioned policy (trained with preference='simplex'), evaluated at a grid "
                        "of weights; repeat")
    p.add_argument("--weight-divisions", type=int, default=3,
                   help="steps per axis of the simplex lattice of weights (default 3: 10 points)")
    p.add_argument("--episodes", type=int, default=32, help="episodes per point and scenario, the same seeds for all (default 32)")
    p.add_argument("--seed", type=int, default=0, help="episode i uses seed SEED + i (default 0)")
    p.add_argument("--max-episode-steps", type=int, default=None, help="shorter horizon (control steps)")
    p.add_argument("--params", default=None, help="a parameter JSON file every scenario starts from")
    p.add_argument("--vecnormalize", default=None, help="VecNormalize statistics for the SB3 policies")
    p.add_argument("--r-scales", type=_floats, default=list(R_SCALES), metavar="S1,S2,...",
                   help=f"LQR/LQG R scales (default {','.join(f'{x:g}' for x in R_SCALES)})")
    p.add_argument("--pid-deadbands", type=_floats, default=list(PID_DEADBANDS), metavar="D1,D2,...",
                   help=f"PID ballast dead bands, kg (default {','.join(f'{x:g}' for x in PID_DEADBANDS)})")
    p.add_argument("--pid-gain-scales", type=_floats, default=list(PID_GAIN_SCALES), metavar="G1,G2,...",
                   help=f"PID depth-loop gain scales (default {','.join(f'{x:g}' for x in PID_GAIN_SCALES)}; '' for none)")
    p.add_argument("--mpc-energy-weights", type=_floats, default=list(MPC_ENERGY_WEIGHTS), metavar="W1,W2,...",
                   help=f"MPC energy weights (default {','.join(f'{x:g}' for x in MPC_ENERGY_WEIGHTS)}; '' for none)")
    p.add_argument("--json", default=None, metavar="PATH", help="write the fronts as JSON")
    p.add_argument("--plots", default=None, metavar="DIR", help="write front_<scenario>.png to DIR")
    p.add_argument("--progress", dest="progress", action="store_true", default=None, help="show a progress bar")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    result = front(
        args.scenarios,
        args.policies,
        preference_policies=args.preference_policies,
        weight_divisions=args.weight_divisions,
        episodes=args.episodes,
        seed=args.seed,
        max_episode_steps=args.max_episode_steps,
        env_kwargs={"params": args.params} if args.params else None,
        vecnormalize=args.vecnormalize,
        r_scales=args.r_scales,
        pid_deadbands=args.pid_deadbands,
        pid_gain_scales=args.pid_gain_scales,
        mpc_energy_weights=args.mpc_energy_weights,
        progress=args.progress,
        plots=args.plots,
    )
    print(result.table())
    print(f"\n{args.episodes} episodes per point, {result.settings['max_episode_steps']} steps; "
          f"wall time {result.settings['wall_s']:.1f} s")
    if args.json:
        result.to_json(args.json)
    return 0
