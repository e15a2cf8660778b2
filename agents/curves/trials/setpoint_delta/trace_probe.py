"""Probe one run's deterministic policy: per-episode termination cause, depth/pitch/set-point traces."""
import json, os, sys
import numpy as np
sys.path.insert(0, os.path.dirname(__file__))
import torch
torch.set_num_threads(1)
from stable_baselines3 import PPO
from setpoint_delta import delta_policy_class, normalizer, load_stats
from vbs_gym.evaluation import evaluate
d = sys.argv[1]
run = json.load(open(os.path.join(d, "run.json")))
model = PPO.load(os.path.join(d, "model.zip"), device="cpu")
cls = delta_policy_class(model, normalizer(load_stats(os.path.join(d, "vecnormalize.pkl"))), run["dead_zone"], run["rate"])
for sc in ["nominal", "targets_10_60"]:
    res = evaluate([cls], [sc], episodes=16, seed=0, progress=False, env_kwargs={"action_mode": "heave_trim"}, keep_traces=True)
    tr = list(res.traces.values())[0]
    print(sc, "terminated", tr.terminated.sum(), "of 16")
    for i in range(4):
        live = tr.live[:, i]; L = int(live.sum())
        dep = tr.depth[live, i]; pit = np.degrees(tr.pitch[live, i]); sp = tr.action[live, i]
        idx = np.unique(np.r_[np.linspace(0, L - 1, 12).astype(int), L - 1])
        print(f" ep{i} target {tr.target[i]:.1f} steps {L} term {tr.terminated[i]} maxdepth {dep.max():.1f} max|pitch| {np.abs(pit).max():.1f}")
        for k in idx:
            print(f"   t{k:4d} z {dep[k]:6.2f} pitch {pit[k]:6.1f} h {sp[k,0]:+.3f} r {sp[k,1]:+.3f} ballast {tr.ballast[live, i][k,0]:+.2f} {tr.ballast[live, i][k,1]:+.2f}")
