"""vbs_gym.front / `vbs-gym front`: the Pareto arithmetic on synthetic points and a small real sweep."""

from __future__ import annotations

import json

import numpy as np
import pytest

import vbs_gym
from vbs_gym.cli import main
from vbs_gym.evaluation.front import dominators, hypervolume, pareto, sweep_specs, weight_grid
from vbs_gym.evaluation.policies import TUNED, baseline_kwargs


def _p(name, arrival, hover, energy):
    return {"name": name, "arrival_time_s": arrival, "hover_error_m2s": hover, "energy_j": energy}


def test_known_dominance_case():
    pts = [_p("a", 300, 90.0, 50e3), _p("b", 250, 20.0, 30e3), _p("c", 230, 8.0, 13e3), _p("d", 240, 9.0, 10e3),
           _p("e", 260, 11.0, 7e3), _p("never", None, 0.0, 1e3)]
    # a is dominated by b, c and d; b by c and d; the rest trade one objective for another.
    assert [p["name"] for p in pareto(pts)] == ["never", "e", "d", "c"]  # by energy
    policy = _p("ppo", 245, 12.0, 20e3)
    assert sorted(q["name"] for q in dominators(policy, pts)) == ["c", "d"]
    assert dominators(_p("mpc", 200, 5.0, 5e3), pts) == []
    # Lower-or-equal in every objective: an equal point dominates; a tie needs the others lower.
    assert [q["name"] for q in dominators(_p("x", 260, 11.0, 7e3), pts)] == ["e"]
    assert [q["name"] for q in pareto([_p("x", 1, 1.0, 1.0), _p("y", 1, 1.0, 2.0)])] == ["x"]


def test_hypervolume_of_known_boxes():
    ref = [10.0, 10.0, 10.0]
    # One point at half the reference in each objective dominates 1/8 of the box.
    assert hypervolume([[5.0, 5.0, 5.0]], ref) == pytest.approx(0.125)
    # Two boxes overlapping in [0.5, 1]^3 of the normalised space: 1/8 + 1/8 - their common part.
    two = hypervolume([[5.0, 5.0, 5.0], [2.0, 8.0, 8.0]], ref)
    assert two == pytest.approx(0.125 + 0.8 * 0.2 * 0.2 - 0.5 * 0.2 * 0.2)
    # Points beyond the reference (a terminated episode's mean) add nothing.
    assert hypervolume([[5.0, 5.0, 12.0]], ref) == 0.0 and hypervolume(np.empty((0, 3)), ref) == 0.0


def test_sweep_specs_and_names():
    specs = sweep_specs((1, 30), (0.0, 0.05), (0.5,), (2.0,))
    assert [s for s, _, _ in specs] == ["lqr_r1", "lqr_r30", "lqg_r1", "lqg_r30", "pid_db0", "pid_db0.05",
                                        "pid_g0.5", "mpc_e2"]
    kind, kw = baseline_kwargs("lqg_r30")
    assert kind == "lqg" and kw["r"] == pytest.approx([60 * 30, 60 * 30])
    assert baseline_kwargs("pid_db0.05") == ("pid", {"gains": {"ballast_deadband": 0.05}})
    kind, kw = baseline_kwargs("pid_g2")
    assert kind == "pid" and kw["gains"]["depth_kp"] == pytest.approx(1.0) and kw["gains"]["depth_kd"] == pytest.approx(24.0)
    assert baseline_kwargs("lqr") == ("lqr", {}) and baseline_kwargs("nope") is None
    for name, (fam, o) in TUNED.items():
        assert baseline_kwargs(name) == (fam, {"r": [60.0 * o["r_scale"]] * 2})
    with pytest.raises(vbs_gym.OptionError):
        vbs_gym.front(["nominal"], r_scales=(0.0,), episodes=1, max_episode_steps=5)
    assert len(weight_grid(3)) == 10 and all(sum(w) == pytest.approx(3.0) for w in weight_grid(3))


def _energy_aware(obs):
    """A preference-conditioned hand-made policy: a PD law whose gain falls as the energy
    weight (the last observation entry, the weights over their sum) rises."""
    gain = 1.0 - 0.8 * obs[:, 16:17]
    u = -gain * (40.0 * obs[:, 0:1] + 4.0 * obs[:, 2:3])
    return np.clip(u, -1, 1).repeat(2, axis=1)


def test_small_real_sweep(tmp_path):
    r = vbs_gym.front(["nominal"], policies=["lqr"], preference_policies=[_energy_aware], weight_divisions=1,
                      episodes=4, max_episode_steps=600, r_scales=(1.0, 100.0), pid_deadbands=(0.0,),
                      pid_gain_scales=(2.0,), mpc_energy_weights=(), plots=tmp_path)
    d = r.scenarios["nominal"]
    names = [p["name"] for p in d["points"]]
    assert names[:6] == ["lqr_r1", "lqr_r100", "lqg_r1", "lqg_r100", "pid_db0", "pid_g2"]
    # The weight grid's three corners, a family of its own.
    prefs = [p for p in d["points"] if p["family"] == "preference:_energy_aware"]
    assert [p["weights"] for p in prefs] == [[0.0, 0.0, 3.0], [0.0, 3.0, 0.0], [3.0, 0.0, 0.0]]
    assert prefs[0]["energy_j"] < prefs[1]["energy_j"]  # the energy corner pumps less
    # The paper's LQR as a policy is dominated by its equal, the sweep's scale 1; that point stays
    # on the LQR front by its arrival time, the fastest of the family, at several times the
    # energy of the re-weighted LQR.
    (lqr,) = d["policies"]
    assert lqr["dominated_by"] == ["lqr_r1"]
    lqr_points = {p["name"]: p for p in d["points"] if p["family"] == "lqr"}
    assert lqr_points["lqr_r1"]["arrival_time_s"] <= lqr_points["lqr_r100"]["arrival_time_s"]
    assert lqr_points["lqr_r1"]["energy_j"] > 1.5 * lqr_points["lqr_r100"]["energy_j"]
    hv = d["hypervolume"]
    assert 0.0 < hv["lqr"]["value"] <= hv["classical"]["value"] <= 1.0
    assert hv["classical"]["value"] >= max(hv[f]["value"] for f in ("lqr", "lqg", "pid"))
    for v in hv.values():
        assert v["ci95"][0] <= v["ci95"][1]
    assert d["reference_point"] == pytest.approx([600.0, 600.0, 600 * 231.3821138211382])
    assert (tmp_path / "front_nominal.png").stat().st_size > 10_000
    assert "dominated by" in r.table() and "hypervolume" in r.table()
    out = tmp_path / "f.json"
    assert main(["front", "--scenario", "noise_free", "--episodes", "2", "--max-episode-steps", "300",
                 "--r-scales", "1,100", "--pid-deadbands", "0", "--pid-gain-scales", "", "--mpc-energy-weights", "2",
                 "--policy", "lqr_tuned", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["settings"]["r_scales"] == [1.0, 100.0] and doc["settings"]["mpc_energy_weights"] == [2.0]
    assert doc["scenarios"]["noise_free"]["policies"][0]["name"] == "lqr_tuned"
    assert "front" in doc["scenarios"]["noise_free"] and "classical" in doc["scenarios"]["noise_free"]["hypervolume"]
