"""`pip install .` is a complete install path: build the wheel with maturin, install it into a
fresh virtual environment (no system site-packages, only the wheel and its declared
dependencies) and run the command line there, from a directory outside the repository.

It reuses target/ (``make develop`` built the same crate), so the build is quick after
``make test``'s setup; the venv's dependencies (numpy, gymnasium) come from uv's cache when
``.venv/bin/uv`` exists, from PyPI otherwise.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import vbs_gym

pytestmark = pytest.mark.slow  # trains, or runs other processes (make test-fast leaves it out)

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _tool(name: str) -> str | None:
    path = BIN / name
    return str(path) if path.exists() else shutil.which(name)


def _run(cmd, timeout, **kw):
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, **kw)
    return out


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    maturin = _tool("maturin")
    if maturin is None:
        if os.environ.get("CI"):
            pytest.fail("maturin is missing (make test installs it)")
        pytest.skip("maturin is not installed")
    out_dir = tmp_path_factory.mktemp("wheel")
    env = dict(os.environ, PYO3_PYTHON=os.environ.get("PYO3_PYTHON", sys.executable))
    env.pop("VIRTUAL_ENV", None)
    build = _run([maturin, "build", "--release", "-o", str(out_dir)], timeout=1500, cwd=ROOT, env=env)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    wheels = sorted(out_dir.glob("vbs_gym-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


def test_wheel_is_abi3_and_ships_what_the_tools_need(wheel):
    # One wheel for CPython 3.10 and later.
    assert f"-{vbs_gym.__version__}-cp310-abi3-" in wheel.name, wheel.name
    names = set(zipfile.ZipFile(wheel).namelist())
    assert any(n.startswith("vbs_gym/_core.") and n.endswith((".so", ".pyd")) for n in names), sorted(names)
    for path in ("vbs_gym/py.typed", "vbs_gym/_core.pyi", "vbs_gym/tools/configs/ppo_mlp_estimate.yaml", "vbs_gym/tools/configs/sac_mlp.yaml"):
        assert path in names, path


def test_wheel_in_a_fresh_venv_runs_the_cli(wheel, tmp_path):
    venv = tmp_path / "venv"
    uv = _tool("uv")
    made = _run([sys.executable, "-m", "venv"] + (["--without-pip"] if uv else []) + [str(venv)], timeout=300)
    assert made.returncode == 0, made.stderr
    py = venv / "bin" / "python"
    if uv:
        install = _run([uv, "pip", "install", "-q", "--python", str(py), str(wheel)], timeout=900)
    else:
        install = _run([str(py), "-m", "pip", "install", "-q", str(wheel)], timeout=900)
    assert install.returncode == 0, install.stdout[-3000:] + install.stderr[-3000:]
    cli = str(venv / "bin" / "vbs-gym")
    work = tmp_path / "elsewhere"  # outside the repository: nothing of it on the path
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}

    version = _run([cli, "--version"], timeout=120, cwd=work, env=env)
    assert version.returncode == 0 and version.stdout.strip() == f"vbs-gym {vbs_gym.__version__}", version

    where = _run([str(py), "-c", "import vbs_gym, sys; print(vbs_gym.__file__)"], timeout=120, cwd=work, env=env)
    assert where.returncode == 0 and str(venv) in where.stdout, where

    run = _run([cli, "eval", "--policy", "lqr", "--episodes", "2"], timeout=600, cwd=work, env=env)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    rows = [line.split() for line in run.stdout.splitlines() if line.startswith("lqr ")]
    scenarios = {r[1] for r in rows}
    assert {"nominal", "noise_free", "pycnocline"} <= scenarios, run.stdout
    assert "Traceback" not in run.stderr

    # The extras are not installed there: one clear line each, before anything runs.
    plots = _run([cli, "eval", "--plots", str(work / "plots"), "--episodes", "1"], timeout=120, cwd=work, env=env)
    assert plots.returncode == 2
    assert plots.stderr == "vbs-gym eval --plots needs matplotlib: pip install 'vbs-gym[plots]'\n", plots.stderr
    assert not (work / "plots").exists()
    train = _run([cli, "train", "--timesteps", "10"], timeout=120, cwd=work, env=env)
    assert train.returncode == 2 and train.stderr == (
        "vbs-gym train needs stable_baselines3: pip install 'vbs-gym[sb3]'\n"
    ), train.stderr
