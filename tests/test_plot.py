"""Episode trace plots: vbs_gym.plot.episode / compare / record (issue 7)."""

from __future__ import annotations

import importlib
import sys
import types
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]
PNG = b"\x89PNG\r\n\x1a\n"


def _module(name: str):
    """vbs_gym.<name>; without a built extension, the pure-Python source file."""
    try:
        return importlib.import_module(f"vbs_gym.{name}")
    except ImportError:
        pkg = sys.modules.get("_vbs_gym_src")
        if pkg is None:
            pkg = types.ModuleType("_vbs_gym_src")
            pkg.__path__ = [str(ROOT / "bindings" / "python" / "vbs_gym")]
            sys.modules["_vbs_gym_src"] = pkg
        return importlib.import_module(f"_vbs_gym_src.{name}")


plot = _module("plot")


def trace(T=120, tanks=2, tau=30.0, target=60.0):
    t = np.arange(T, dtype=float)
    depth = target * (1 - np.exp(-t / tau))
    b = np.tanh(t / 20) * np.exp(-t / 80)
    ballast = np.stack([b * (1 - 0.2 * i) for i in range(tanks)], axis=1)
    return dict(
        time=t,
        depth=depth,
        heave_velocity=np.gradient(depth),
        pitch=np.radians(4) * (1 - np.exp(-t / 40)),
        ballast=ballast if tanks > 1 else ballast[:, 0],
        pump_flow=np.gradient(ballast, axis=0) if tanks > 1 else np.gradient(ballast[:, 0]),
        step_energy=np.abs(np.gradient(depth)) * 10,
        target_depth=target,
    )


def assert_png(path: Path):
    data = path.read_bytes()
    assert len(data) > 5000
    assert data[:8] == PNG


def test_episode_writes_png(tmp_path):
    p = tmp_path / "sub" / "episode.png"
    fig = plot.episode(trace(), path=p, title="LQR, 60 m")
    assert_png(p)
    axes = fig.axes
    assert len(axes) == 6
    assert axes[0].yaxis_inverted()  # depth grows downwards, as in the paper
    assert axes[0].get_title() == "Depth"
    # cumulative energy: the last point is the sum of the step energies, in kJ
    tr = trace()
    y = axes[5].get_lines()[0].get_ydata()
    assert np.isclose(y[-1], tr["step_energy"].sum() / 1e3)
    # pitch plotted in degrees
    assert np.isclose(axes[2].get_lines()[0].get_ydata()[-1], np.degrees(tr["pitch"][-1]))


def test_episode_single_tank_and_no_target(tmp_path):
    tr = trace(tanks=1)
    del tr["target_depth"]
    p = tmp_path / "buoy.png"
    plot.episode(tr, path=p)
    assert_png(p)


def test_compare_writes_png(tmp_path):
    p = tmp_path / "compare.png"
    fig = plot.compare({"LQR": trace(tau=25), "PPO": trace(tau=40), "zero": trace(tau=1e9)}, path=str(p), title="cmp")
    assert_png(p)
    assert len(fig.axes[0].get_lines()) == 3 + 1  # three depths and one shared target line
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert {"LQR", "PPO", "zero", "target"} <= set(labels)
    assert len(fig.axes[3].get_lines()) == 3 * 2  # ballast: each policy, each tank


def test_svg_and_pdf_by_suffix(tmp_path):
    plot.episode(trace(T=20), path=tmp_path / "e.svg")
    plot.episode(trace(T=20), path=tmp_path / "e.pdf")
    assert (tmp_path / "e.svg").read_bytes().lstrip().startswith(b"<?xml")
    assert (tmp_path / "e.pdf").read_bytes()[:4] == b"%PDF"


def test_bad_traces_raise():
    tr = trace()
    del tr["pump_flow"]
    with pytest.raises(KeyError, match="pump_flow"):
        plot.episode(tr)
    tr = trace()
    tr["depth"] = tr["depth"][:-1]
    with pytest.raises(ValueError, match="length"):
        plot.episode(tr)
    tr = trace()
    tr["pump_flow"] = tr["pump_flow"][:, :1]
    with pytest.raises(ValueError, match="tank"):
        plot.episode(tr)
    with pytest.raises(ValueError):
        plot.compare({})


class _FakeEnv:
    """The info contract of the vbs_gym envs (issue 3), for record()."""

    control_period = 1.0

    def __init__(self):
        self.z = 0.0

    def reset(self, seed=None):
        self.z = 0.0
        return np.zeros(3, np.float32), {}

    def step(self, action):
        a = float(np.asarray(action).reshape(-1)[0])
        self.z += a
        info = dict(
            depth=self.z,
            heave_velocity=a,
            pitch=0.01,
            pitch_rate=0.0,
            ballast=np.array([a, -a]),
            pump_flow=np.array([0.1, -0.1]),
            step_energy=2.0,
            depth_error=self.z - 5.0,
        )
        return np.zeros(3, np.float32), 0.0, self.z >= 5.0, False, info


def test_record_builds_a_plottable_trace(tmp_path):
    tr = plot.record(_FakeEnv(), lambda obs: np.array([1.0]), steps=100)
    assert len(tr["time"]) == 5  # stops at the end of the episode
    assert tr["ballast"].shape == (5, 2)
    np.testing.assert_allclose(tr["time"], [1, 2, 3, 4, 5])
    np.testing.assert_allclose(tr["target_depth"], 5.0)
    p = tmp_path / "rec.png"
    plot.episode(tr, path=p)
    assert_png(p)


def _gym_with_vbs():
    try:
        import gymnasium as gym

        import vbs_gym  # noqa: F401
    except Exception as e:  # noqa: BLE001
        pytest.skip(f"vbs_gym is not importable ({e!r}); build it with maturin develop")
    return gym


@pytest.mark.parametrize("vector", [False, True])
def test_record_from_the_env(vector, tmp_path):
    gym = _gym_with_vbs()
    if vector:
        env = gym.make_vec("VBSHover-v1", num_envs=2, max_episode_steps=25)
    else:
        env = gym.make("VBSHover-v1", max_episode_steps=25)
    tr = plot.record(env, lambda obs: np.full(obs.shape[:-1] + (2,), 0.5, np.float32), steps=100, seed=3)
    env.close()
    assert len(tr["time"]) == 25  # stops at the truncation
    np.testing.assert_allclose(tr["time"], np.arange(1, 26) * 1.0)
    assert tr["ballast"].shape == (25, 2) and tr["pump_flow"].shape == (25, 2)
    np.testing.assert_allclose(tr["target_depth"], 60.0, atol=1e-9)
    assert tr["depth"][-1] > tr["depth"][0]  # flooding: it sinks
    if not vector:
        p = tmp_path / "rec.png"
        plot.episode(tr, path=p)
        assert_png(p)


def test_eval_trace_plots_show_flows_ballast_energy_and_events(tmp_path):
    import vbs_gym

    r = vbs_gym.evaluate(["lqr", "pid"], ["noise_free"], episodes=1, max_episode_steps=300, plots=tmp_path,
                         keep_traces=True)
    assert (tmp_path / "trace_noise_free.png").stat().st_size > 20_000
    tr = r.traces[("pid", "noise_free")].episode(0)
    assert tr["pump_flow"].shape == (300, 2) and tr["ballast"].shape == (300, 2)
    assert np.all(np.isfinite(tr["heave_velocity"])) and tr["step_energy"].sum() > 0
    assert [lab for _, lab in tr["events"]] == ["arrived"]


def test_events_are_drawn_and_checked(tmp_path):
    from vbs_gym import plot

    t = np.arange(1.0, 11.0)
    tr = {"time": t, "depth": t, "heave_velocity": 0 * t, "pitch": 0 * t, "ballast": np.zeros((10, 2)),
          "pump_flow": np.zeros((10, 2)), "step_energy": 0 * t, "events": [(5.0, "payload released")]}
    fig = plot.episode(tr, path=tmp_path / "e.png")
    texts = [x.get_text() for x in fig.axes[0].texts]
    assert "payload released" in texts
    with pytest.raises(ValueError):
        plot.as_trace({**tr, "events": [5.0]})
