"""The selection rule of ``vbs-gym select`` (vbs_gym.tools.selection): its gate, its suite score
and its pick, on hand-made metric rows, and the command end to end on two short runs."""

import math

import pytest

from vbs_gym.tools import selection


def row(rmse, wh, success):
    return {"depth_rmse_m": rmse, "energy_wh": wh, "success_rate": success}


LQR = {
    "nominal": row(0.30, 14.0, 1.0),
    "targets_10_60": row(0.21, 10.0, 1.0),
    "payload_release": row(0.88, 14.4, 0.41),
    "randomized": row(3.0, 12.5, 0.91),
}


def policy(**over):
    rows = {
        "nominal": row(0.15, 3.5, 1.0),
        "targets_10_60": row(0.105, 2.5, 1.0),
        "payload_release": row(0.44, 9.0, 0.94),
        "randomized": row(0.3, 13.0, 0.97),
    }
    rows.update(over)
    return rows


def test_the_gate_is_the_worst_of_the_four_target_ratios():
    worst, ok, ratios = selection.gate(policy(), LQR)
    assert ratios == pytest.approx({"nominal/rmse": 0.5, "nominal/energy": 0.5,
                                    "targets_10_60/rmse": 0.5, "targets_10_60/energy": 0.5})
    assert ok and worst == pytest.approx(0.5)
    # 10-60 m energy at 6 Wh is 1.2 x half the LQR's: the gate fails on it.
    worst, ok, _ = selection.gate(policy(targets_10_60=row(0.105, 6.0, 1.0)), LQR)
    assert not ok and worst == pytest.approx(1.2)
    # Every ratio met, but 2 episodes of 32 lost at 10-60 m: success 0.9375 < 0.95.
    worst, ok, _ = selection.gate(policy(targets_10_60=row(0.105, 2.5, 0.9375)), LQR)
    assert not ok and worst == pytest.approx(0.5)


def test_the_suite_score_fails_a_scenario_held_less_often_than_by_the_lqr():
    score, ratios = selection.suite(policy(), LQR)
    assert ratios["payload_release"] == pytest.approx(0.5) and score == pytest.approx(0.5)
    # Below the LQR's own 0.41 after a payload release: failed, whatever the RMSE of the rest.
    score, ratios = selection.suite(policy(payload_release=row(0.2, 9.0, 0.22)), LQR)
    assert math.isinf(ratios["payload_release"]) and math.isinf(score)
    # Where the LQR holds every episode the bar is 0.95, not 1.
    score, _ = selection.suite(policy(nominal=row(0.15, 3.5, 0.96)), LQR)
    assert score == pytest.approx(0.5)
    # No episode arrived: no RMSE, and the scenario fails.
    score, _ = selection.suite(policy(randomized=row(None, 13.0, 0.0)), LQR)
    assert math.isinf(score)


def test_the_pick_is_the_best_suite_score_among_those_through_the_gate():
    scores = {"a": (0.9, True, 0.8), "b": (0.6, True, 1.4), "c": (0.5, False, 0.3), "d": (0.95, True, 0.8)}
    assert selection.choose(scores) == "a"  # c is better but fails the gate; a beats d on the gate
    assert selection.choose({"c": (1.2, False, 0.3)}) is None


def test_select_runs_the_rule_on_the_suite(capsys, tmp_path):
    import json

    from vbs_gym.cli import main

    path = tmp_path / "select.json"
    assert main(["select", "--policy", "pid", "--episodes", "1", "--seed", "3", "--no-progress", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    assert "pick:" in out and "pid" in out
    for s in ("nominal", "targets_10_60", "payload_release"):
        assert s in out
    doc = json.loads(path.read_text())
    pid = doc["scores"]["pid"]
    # The table's figures are the JSON's: the gate against the rows of the same run.
    rows = {(r["policy"], r["scenario"]): r for r in doc["rows"]}
    want = max(rows[("pid", s)]["depth_rmse_m"] / rows[("lqr", s)]["depth_rmse_m"] for s in ("nominal", "targets_10_60"))
    assert pid["gate"] >= want - 1e-12
    assert doc["pick"] == ("pid" if pid["passes"] else None)
    assert set(pid["suite_ratios"]) == {r["scenario"] for r in doc["rows"]}
