"""`make demo`'s job (`vbs-gym demo`): the shipped policies against the classical front, in one
screen, with the whole front written beside it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_demo_prints_one_screen_and_writes_the_front(tmp_path):
    pytest.importorskip("moocore")
    pytest.importorskip("stable_baselines3")
    env = dict(os.environ, SDL_VIDEODRIVER="dummy")
    proc = subprocess.run([sys.executable, "-m", "vbs_gym", "demo", "--episodes", "2", "--out", str(tmp_path),
                           "--no-progress"], cwd=ROOT, capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = proc.stdout.rstrip().splitlines()
    # One screen: at most 45 lines, the table's no wider than 140 columns (the paths are the user's).
    assert len(lines) <= 45 and max(len(ln) for ln in lines if str(tmp_path) not in ln) <= 140, proc.stdout
    from vbs_gym.tools.demo import POLICIES, PREFERENCE_POLICIES

    for name in POLICIES:
        assert sum(ln.startswith(name) for ln in lines) == 2, name  # once per scenario
    for name in PREFERENCE_POLICIES:
        assert sum(ln.startswith(name + "@w=1,1,1") for ln in lines) == 2, name
    assert sum("(best classical return)" in ln for ln in lines) == 2
    assert sum(ln.startswith("hypervolume: classical") for ln in lines) == 2
    front = json.loads((tmp_path / "front.json").read_text())
    assert set(front["scenarios"]) == {"nominal", "targets_10_60"}
    assert any(ln.endswith(str(tmp_path / "front.json")) for ln in lines)
    assert (tmp_path / "front_nominal.png").is_file() and any(ln.endswith("front_nominal.png") for ln in lines)
