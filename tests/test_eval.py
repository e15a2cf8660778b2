"""vbs_gym.evaluate and the `vbs-gym eval` command (short horizons, few episodes)."""

from __future__ import annotations

import csv
import json
import textwrap

import numpy as np
import pytest

import vbs_gym
from vbs_gym.cli import main
from vbs_gym.evaluation import METRICS, SCENARIOS, evaluate

ISSUE_METRICS = {
    "depth_rmse_m",
    "overshoot_m",
    "settling_time_s",
    "energy_wh",
    "mean_abs_pitch_deg",
    "success_rate",
    "mean_return",
}


def test_suite_has_the_issues_scenarios_and_metrics():
    assert set(METRICS) == ISSUE_METRICS
    assert set(SCENARIOS) == {
        "nominal",
        "noise_free",
        "pycnocline",
        "internal_wave",
        "payload_release",
        "randomized",
        "targets_10_60",
    }


def test_evaluate_baselines_short(tmp_path):
    r = vbs_gym.evaluate(["lqr", "lqg", "pid"], ["noise_free", "targets_10_60"], episodes=2, max_episode_steps=400)
    assert len(r.rows) == 6
    for row in r.rows:
        assert ISSUE_METRICS <= set(row)
        assert row["episodes"] == 2
        assert 0.0 <= row["success_rate"] <= 1.0
    nf = {row["policy"]: row for row in r.rows if row["scenario"] == "noise_free"}
    # Noise-free the LQG's filter reproduces the LQR (the sensors are exact).
    assert nf["lqr"]["overshoot_m"] == pytest.approx(nf["lqg"]["overshoot_m"], abs=1e-3)
    assert nf["lqr"]["overshoot_m"] < 3.0
    r.to_json(tmp_path / "e.json")
    r.to_csv(tmp_path / "e.csv")
    doc = json.loads((tmp_path / "e.json").read_text())
    assert ISSUE_METRICS <= set(doc["results"][0])
    rows = list(csv.DictReader(open(tmp_path / "e.csv")))
    assert len(rows) == 6 and ISSUE_METRICS <= set(rows[0])
    assert "lqr" in r.table()


def test_callables_and_module_functions(tmp_path, monkeypatch):
    (tmp_path / "my_policy.py").write_text(
        textwrap.dedent(
            """
            import numpy as np
            def flood(obs):
                return np.ones((len(obs), 2))
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    r = evaluate(["my_policy:flood", lambda obs: np.zeros((len(obs), 2))], ["noise_free"], episodes=1, max_episode_steps=50)
    flood, idle = r.rows
    assert flood["energy_wh"] > 0 and idle["energy_wh"] == 0
    with pytest.raises(vbs_gym.OptionError):
        evaluate(["no_such_module_xyz:f"], ["noise_free"], episodes=1, max_episode_steps=5)
    with pytest.raises(vbs_gym.OptionError):
        evaluate(["lqr"], ["no_such_scenario"], episodes=1)


def test_sb3_zip_with_vecnormalize_and_torch_module(tmp_path):
    torch = pytest.importorskip("torch")
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import VecNormalize

    from vbs_gym.sb3 import VBSVecEnv

    venv = VecNormalize(VBSVecEnv(2))
    model = sb3.PPO("MlpPolicy", venv, n_steps=8, batch_size=8, seed=0, device="cpu")
    model.save(tmp_path / "m.zip")
    venv.save(str(tmp_path / "vn.pkl"))
    net = torch.nn.Sequential(torch.nn.Linear(vbs_gym._core.AUV_OBS_DIM, 2), torch.nn.Tanh())
    torch.save(net, tmp_path / "net.pt")
    r = evaluate(
        [f"{tmp_path / 'm.zip'}@{tmp_path / 'vn.pkl'}", str(tmp_path / "net.pt")],
        ["noise_free"],
        episodes=2,
        max_episode_steps=20,
    )
    assert [row["policy"] for row in r.rows] == ["m.zip", "net.pt"]


def test_cli_eval_writes_json_and_csv(tmp_path, capsys):
    j, c = tmp_path / "out.json", tmp_path / "out.csv"
    code = main(
        [
            "eval",
            "--policy", "lqr",
            "--policy", "pid",
            "--scenario", "noise_free",
            "--episodes", "2",
            "--max-episode-steps", "60",
            "--json", str(j),
            "--csv", str(c),
            "--plots", str(tmp_path / "plots"),
            "--no-progress",
        ]
    )  # fmt: skip
    assert code == 0
    out = capsys.readouterr().out
    assert "noise_free" in out and "lqr" in out
    doc = json.loads(j.read_text())
    assert {r["policy"] for r in doc["results"]} == {"lqr", "pid"}
    assert (tmp_path / "plots" / "trace_noise_free.png").exists()
    assert main(["eval", "--policy", "nope", "--episodes", "1", "--no-progress"]) == 2


def test_full_suite_of_the_baselines_is_complete(tmp_path, capsys):
    # `vbs-gym eval --policy lqr --policy lqg --policy pid` runs the whole suite, and its JSON
    # has every metric. (Its wall time is the bench's to measure, not a test's to assert.)
    path = tmp_path / "suite.json"
    assert main(["eval", "--policy", "lqr", "--policy", "lqg", "--policy", "pid", "--json", str(path), "--no-progress"]) == 0
    doc = json.loads(path.read_text())
    assert len(doc["results"]) == 3 * len(SCENARIOS)
    for row in doc["results"]:
        assert ISSUE_METRICS <= set(row)
    # (LQG against LQR on depth RMSE with noise is reported in docs/baselines.md, not asserted.)
    assert "wall time" in capsys.readouterr().out


# --- issue 13: the robustness metrics and their arithmetic on fixed samples -----------------

from vbs_gym.evaluation import CI_METRICS, ROBUST_METRICS, aggregate, bootstrap_ci, cvar  # noqa: E402
from vbs_gym.evaluation.metrics import count_reversals  # noqa: E402


def test_cvar_is_the_mean_of_the_worst_half():
    assert cvar([1.0, 2.0, 3.0, 4.0]) == pytest.approx(3.5)
    assert cvar([1.0, 2.0, 3.0, 4.0, 5.0]) == pytest.approx(4.0)  # ceil(5/2) = 3 worst: 3, 4, 5
    assert cvar([0.2, np.nan, 0.1]) == pytest.approx(0.2)  # NaNs (never arrived) skipped
    assert cvar([2.0]) == 2.0 and np.isnan(cvar([]))
    assert cvar([1.0, 2.0, 3.0, 4.0], alpha=0.25) == 4.0


def test_bootstrap_ci_fixed_seed():
    x = np.array([0.1, 0.2, 0.15, 0.3, 0.25, 0.12, 0.18, 0.22])
    lo, hi = bootstrap_ci(x)
    assert (lo, hi) == bootstrap_ci(x)  # fixed seed: reproducible
    assert lo < x.mean() < hi
    # Against the same percentile bootstrap written out.
    rng = np.random.default_rng(0)
    means = x[rng.integers(0, x.size, size=(2000, x.size))].mean(axis=1)
    assert (lo, hi) == pytest.approx(tuple(np.quantile(means, [0.025, 0.975])))
    # The half-width is about 1.96 standard errors for a sample like this.
    se = x.std(ddof=1) / np.sqrt(x.size)
    assert (hi - lo) / 2 == pytest.approx(1.96 * se, rel=0.25)
    assert bootstrap_ci([5.0]) == (5.0, 5.0)
    assert all(np.isnan(bootstrap_ci([np.nan])))


def test_reversal_counting():
    q = 0.1
    assert count_reversals([0.0, 0.05, 0.05, -0.05, 0.0, -0.05, 0.05], 0.001) == 2
    # Flows under the threshold (slewing through zero, sensor noise) are not reversals.
    assert count_reversals([0.05, 0.0005, -0.0005, 0.05], 0.01 * q) == 0
    assert count_reversals([np.nan, 0.05, np.nan, -0.05], 0.001) == 1
    assert count_reversals([], 0.001) == 0


def test_aggregate_on_a_fixed_sample():
    per = {
        "depth_rmse_m": np.array([0.1, 0.2, 0.3, np.nan]),
        "overshoot_m": np.zeros(4),
        "settling_time_s": np.full(4, 100.0),
        "energy_wh": np.array([1.0, 2.0, 3.0, 4.0]),
        "mean_abs_pitch_deg": np.zeros(4),
        "success_rate": np.array([1.0, 1.0, 1.0, 0.0]),
        "mean_return": np.array([-1.0, -2.0, -3.0, -4.0]),
        "failure": np.array([0.0, 0.0, 0.0, 1.0]),
        "pump_reversals": np.array([2.0, 4.0, 6.0, 8.0]),
        "time_at_limit_s": np.array([0.0, 0.0, 10.0, 30.0]),
        "arrival_time_s": np.array([200.0, 250.0, 300.0, 1200.0]),
        "hover_error_m2s": np.array([10.0, 20.0, 30.0, 0.0]),
        "energy_j": np.array([3600.0, 7200.0, 10800.0, 14400.0]),
    }
    row = aggregate(per)
    assert row["arrival_time_s"] == 487.5 and row["hover_error_m2s"] == 15.0 and row["energy_j"] == 9000.0
    assert row["depth_rmse_m"] == pytest.approx(0.2)
    assert row["depth_rmse_std_m"] == pytest.approx(0.1)
    assert row["depth_rmse_cvar50_m"] == pytest.approx(0.25)
    assert row["failure_rate"] == 0.25 and row["pump_reversals"] == 5.0 and row["time_at_limit_s"] == 10.0
    for m in CI_METRICS:
        lo, hi = row[f"{m}_ci95"]
        assert lo <= row[m] <= hi


def test_every_row_has_the_robust_metrics_and_intervals(tmp_path):
    r = evaluate(["lqr", "pid"], ["nominal"], episodes=4, max_episode_steps=300)
    for row in r.rows:
        assert set(ROBUST_METRICS) <= set(row)
        assert row["failure_rate"] == pytest.approx(1.0 - row["success_rate"])
        assert row["pump_reversals"] > 0 and row["time_at_limit_s"] >= 0
        for m in CI_METRICS:
            lo, hi = row[f"{m}_ci95"]
            assert lo <= row[m] <= hi
    r.to_json(tmp_path / "e.json")
    doc = json.loads((tmp_path / "e.json").read_text())
    assert "depth_rmse_m_ci95" in doc["metrics"] and len(doc["results"][0]["energy_wh_ci95"]) == 2
    r.to_csv(tmp_path / "e.csv")
    rows = list(csv.DictReader(open(tmp_path / "e.csv")))
    assert {"failure_rate", "energy_wh_ci95_low", "energy_wh_ci95_high"} <= set(rows[0])
    assert "rmse_ci95" in r.table()


def test_trace_events_mark_the_payload_release():
    """The step info's payload_released drives an event on the trace: the first step whose
    info reports the released mass, at a time inside the scenario's 200-1000 s window."""
    res = vbs_gym.evaluate(["lqr"], ["payload_release", "nominal"], episodes=2, keep_traces=True)
    for ep in range(2):
        tr = res.traces[("lqr", "payload_release")].episode(ep)
        released = [(t, lab) for t, lab in tr["events"] if lab.startswith("payload released")]
        assert len(released) == 1, tr["events"]
        t, lab = released[0]
        assert 200.0 <= t <= 1001.0, t
        kg = float(lab.split("(")[1].split()[0])
        assert 0.5 <= kg <= 2.0, lab
    nominal = res.traces[("lqr", "nominal")].episode(0)
    assert not [e for e in nominal["events"] if e[1].startswith("payload")]
