"""The README's ```python blocks run as written, in order, in one namespace, from the
repository's root (what a newcomer pastes)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _blocks() -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", (ROOT / "README.md").read_text(), flags=re.S | re.M)


def test_readme_has_python_blocks():
    assert len(_blocks()) >= 3


@pytest.mark.slow
def test_readme_python_blocks_run(tmp_path, monkeypatch, capsys):
    pytest.importorskip("stable_baselines3")
    monkeypatch.chdir(ROOT)
    out = ROOT / "runs" / "readme"
    namespace: dict = {"__name__": "__readme__"}
    try:
        for i, code in enumerate(_blocks()):
            exec(compile(code, f"README.md block {i + 1}", "exec"), namespace)  # noqa: S102
    finally:
        for f in out.glob("*"):
            f.unlink()
        if out.is_dir():
            os.rmdir(out)
    printed = capsys.readouterr().out
    # The blocks ran to the end: the evaluation's table, with the shipped policy and the LQG.
    assert "ppo_mlp_estimate.zip" in printed and "lqg_tuned" in printed
    # The policy saved by a plain model.save came back in the environment it was trained on.
    from vbs_gym.sb3 import VBSVecEnv

    venv = namespace["env"]
    while not isinstance(venv, VBSVecEnv):
        venv = venv.venv
    assert venv.venv.config.params["observation"]["estimate"] is True
    assert namespace["mean_return"] > -1000.0  # the shipped policy, evaluated as trained
