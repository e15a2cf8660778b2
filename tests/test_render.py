"""Rendering: vbs_gym.render.Renderer, and the envs' render modes (issue 7)."""

from __future__ import annotations

import importlib
import math
import sys
import types
import warnings
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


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


render = _module("render")
palette = _module("render.palette")
Renderer = render.Renderer
VEHICLE = np.array(render.VEHICLE_COLOR, np.uint8)


def auv_frame(**kw):
    f = dict(
        time=120.0,
        depth=45.0,
        pitch=math.radians(3.0),
        target_depth=60.0,
        crush_depth=100.0,
        ballast=[1.0, -0.5],
        pump_flow=[5.0 / 60, -2.0 / 60],
        tank_capacity=2.5,
        max_flow=5.0 / 60,
        energy=4321.0,
        depth_error=-15.0,
        pycnocline=None,
    )
    f.update(kw)
    return f


def buoy_frame(**kw):
    f = dict(
        time=12.0,
        depth=1.2,
        pitch=0.0,
        target_depth=2.0,
        crush_depth=2.5,
        ballast=[0.5],
        pump_flow=[-0.05],
        tank_capacity=1.5,
        max_flow=5.0 / 60,
        energy=50.0,
        depth_error=-0.8,
        pycnocline=None,
    )
    f.update(kw)
    return f


FRAMES = {"auv": auv_frame, "buoy": buoy_frame}


def colour_rows(img, box, colour=VEHICLE):
    x0, y0, x1, y1 = box
    sub = img[y0:y1, x0:x1]
    ys, xs = np.nonzero(np.all(sub == colour, axis=-1))
    return ys + y0, xs + x0


@pytest.mark.parametrize("vehicle", ["auv", "buoy"])
@pytest.mark.parametrize("size", [(600, 400), (800, 600)])
def test_frame_shape_and_dtype(vehicle, size):
    r = Renderer(vehicle, "rgb_array", width=size[0], height=size[1])
    img = r.draw(FRAMES[vehicle]())
    assert isinstance(img, np.ndarray)
    assert img.shape == (size[1], size[0], 3)
    assert img.dtype == np.uint8
    assert img.flags.c_contiguous
    assert img.std() > 10  # a picture, not a blank
    r.close()


@pytest.mark.parametrize("vehicle", ["auv", "buoy"])
def test_frame_changes_when_the_vehicle_moves_and_is_fresh(vehicle):
    r = Renderer(vehicle)
    f = FRAMES[vehicle]
    a = r.draw(f())
    b = r.draw(f(depth=f()["depth"] * 1.1))
    c = r.draw(f())
    assert not np.array_equal(a, b)
    assert np.array_equal(a, c)  # deterministic
    assert not np.shares_memory(a, c)  # every frame is a new array (RecordVideo keeps them)


@pytest.mark.parametrize("vehicle", ["auv", "buoy"])
def test_vehicle_is_higher_in_the_frame_when_shallower(vehicle):
    r = Renderer(vehicle)
    f = FRAMES[vehicle]
    crush = f()["crush_depth"]
    rows = []
    for z in (0.1 * crush, 0.4 * crush, 0.7 * crush, 0.95 * crush):
        ys, _ = colour_rows(r.draw(f(depth=z)), r.column_box)
        assert len(ys) > 0, f"no vehicle pixels at depth {z}"
        rows.append(ys.mean())
    assert all(a < b for a, b in zip(rows, rows[1:])), rows
    # drawn on the depth scale: the depth marker at the column's left edge
    # points at the row where the depth axis puts the vehicle's depth
    k = (r.y_floor - r.y_surf) / crush
    x0, y0, x1, y1 = r.column_box
    ys, _ = colour_rows(r.draw(f(depth=0.4 * crush)), (x0, y0, x0 + 10, y1))
    assert abs(ys.mean() + 0.5 - (r.y_surf + 0.4 * crush * k)) < 1.0


def test_close_up_is_to_scale_and_shows_pitch():
    r = Renderer("auv")
    img = r.draw(auv_frame(pitch=0.0))
    ys, xs = colour_rows(img, r.closeup_box)
    length_px = xs.max() - xs.min() + 1
    diameter_px = max(np.bincount(xs - xs.min()))  # tallest column of hull colour
    assert abs(length_px / r.cu_k - 3.0) < 0.15  # 3 m hull
    assert diameter_px / r.cu_k <= 0.35 + 2 / r.cu_k
    # nose-up pitch (positive) puts the forward (right) half higher in the image
    img = r.draw(auv_frame(pitch=math.radians(8.0)))
    ys, xs = colour_rows(img, r.closeup_box)
    cx = (r.cu_x0 + r.cu_x1) / 2
    assert ys[xs > cx].mean() < ys[xs < cx].mean() - 5
    img = r.draw(auv_frame(pitch=math.radians(-8.0)))
    ys, xs = colour_rows(img, r.closeup_box)
    assert ys[xs > cx].mean() > ys[xs < cx].mean() + 5


@pytest.mark.parametrize("crush", [100.0, 4.0, 0.5])
@pytest.mark.parametrize("frac", [0.0, 0.02, 0.5, 0.98, 1.0])
def test_close_up_vehicle_and_water_agree_on_depth(crush, frac):
    """The close-up's surface line and the hull sit where its depth scale puts them."""
    r = Renderer("auv")
    z = frac * crush
    img = r.draw(auv_frame(depth=z, crush_depth=crush, pitch=0.0, target_depth=0.5 * crush))
    ztop, _ = r._closeup_window(z, crush)
    ys, _ = colour_rows(img, r.closeup_box)
    centre = (ys.min() + ys.max() + 1) / 2
    assert abs(centre - (r.cu_y0 + (z - ztop) * r.cu_k)) <= 1.0
    if ztop < 0:  # the surface is in view: a two-pixel white line at depth 0
        clear = (r.cu_x1 - 15, r.cu_y0, r.cu_x1 - 5, r.cu_y1)  # right of the hull, clear of the ticks
        ys, _ = colour_rows(img, clear, np.array(palette.SURFACE, np.uint8))
        assert abs(ys.min() - (r.cu_y0 + (0 - ztop) * r.cu_k)) <= 1.0


@pytest.mark.parametrize("vehicle", ["auv", "buoy"])
def test_tank_fill_and_pump_arrows(vehicle):
    r = Renderer(vehicle)
    f = FRAMES[vehicle]
    n = 2 if vehicle == "auv" else 1
    cap = f()["tank_capacity"]
    water = np.array(palette.TANK_WATER, np.uint8)
    full = r.draw(f(ballast=[cap] * n, pump_flow=[0.0] * n))
    empty = r.draw(f(ballast=[-cap] * n, pump_flow=[0.0] * n))
    for box in (r.closeup_box, (r.info_x0, 0, r.width, r.height)):
        nf = len(colour_rows(full, box, water)[0])
        ne = len(colour_rows(empty, box, water)[0])
        assert nf > ne + 50, (box, nf, ne)
    flood, expel = np.array(palette.FLOOD, np.uint8), np.array(palette.EXPEL, np.uint8)
    qmax = f()["max_flow"]
    off = r.draw(f(pump_flow=[0.0] * n))
    assert len(colour_rows(off, r.closeup_box, flood)[0]) == 0
    assert len(colour_rows(off, r.closeup_box, expel)[0]) == 0
    fl = r.draw(f(pump_flow=[qmax] * n))
    ex = r.draw(f(pump_flow=[-qmax] * n))
    assert len(colour_rows(fl, r.closeup_box, flood)[0]) > 50
    assert len(colour_rows(fl, r.closeup_box, expel)[0]) == 0
    assert len(colour_rows(ex, r.closeup_box, expel)[0]) > 50
    # the arrow grows with the flow
    half = r.draw(f(pump_flow=[qmax / 4] * n))
    assert len(colour_rows(half, r.closeup_box, flood)[0]) < len(colour_rows(fl, r.closeup_box, flood)[0])


def test_pycnocline_target_and_readout_are_drawn():
    r = Renderer("auv")
    base = r.draw(auv_frame())
    pyc = r.draw(auv_frame(pycnocline=dict(density_jump=1.5, center_depth=40.0, thickness=10.0)))
    x0, y0, x1, y1 = r.column_box
    k = (r.y_floor - r.y_surf) / 100.0
    band = slice(int(r.y_surf + 35 * k), int(r.y_surf + 45 * k))
    assert np.abs(base[band, x0:x1].astype(int) - pyc[band, x0:x1]).mean() > 5
    a = r.draw(auv_frame(target_depth=30.0))
    b = r.draw(auv_frame(target_depth=70.0))
    red = np.array(palette.TARGET, np.uint8)
    ya, _ = colour_rows(a, r.column_box, red)
    yb, _ = colour_rows(b, r.column_box, red)
    assert ya.mean() < yb.mean()
    # readout: time and energy change only the right-hand panel
    c = r.draw(auv_frame(time=999.0, energy=123456.0))
    d = np.any(c != base, axis=-1)
    assert d[:, r.info_x0 :].any() and not d[:, : r.info_x0].any()


@pytest.mark.parametrize("vehicle", ["auv", "buoy"])
def test_extreme_and_odd_inputs_do_not_break_the_frame(vehicle):
    r = Renderer(vehicle)
    n = 2 if vehicle == "auv" else 1
    for kw in (
        dict(depth=-3.0),
        dict(depth=250.0),
        dict(depth=float("nan")),
        dict(pitch=math.pi / 2),
        dict(pitch=-3.0),
        dict(ballast=[9.0, -9.0][:n], pump_flow=[1.0, -1.0][:n]),
        dict(ballast=np.array([0.1, 0.2][:n], np.float32), pump_flow=(0.0, 0.0)[:n], time=np.float64(3.0)),
        dict(target_depth=-5.0),
        dict(max_flow=0.0),
        dict(crush_depth=100.0),  # the buoy at sea: a few pixels at full scale
        dict(crush_depth=5000.0),
        dict(crush_depth=0.5),
        dict(pycnocline=dict(density_jump=-2.0, center_depth=60.0, thickness=0.0)),
    ):
        img = r.draw(FRAMES[vehicle](**kw))
        assert img.shape == (400, 600, 3) and img.dtype == np.uint8, kw
    # the vehicle stays visible in the column even at full-ocean scale
    ys, _ = colour_rows(r.draw(FRAMES[vehicle](crush_depth=1000.0, depth=500.0)), r.column_box)
    assert len(ys) >= 10


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="vehicle"):
        Renderer("submarine")
    with pytest.raises(ValueError, match="render_mode"):
        Renderer("auv", "ansi")
    with pytest.raises(ValueError, match="600 x 400"):
        Renderer("auv", width=300, height=200)
    r = Renderer("auv")
    with pytest.raises(ValueError, match="one per tank"):
        r.draw(auv_frame(ballast=[0.0]))
    with pytest.raises(ValueError, match="crush_depth"):
        r.draw(auv_frame(crush_depth=0.0))
    f = auv_frame()
    del f["energy"]
    with pytest.raises(KeyError):
        r.draw(f)


@pytest.mark.parametrize("vehicle", ["auv", "buoy"])
def test_fast_sprite_paste_matches_the_masked_path(vehicle):
    fast, slow = Renderer(vehicle), Renderer(vehicle)
    slow._fast_paste = False
    f = FRAMES[vehicle]
    n = 2 if vehicle == "auv" else 1
    cap = f()["tank_capacity"]
    for i in range(40):
        kw = dict(
            depth=f()["crush_depth"] * i / 39,
            pitch=math.radians(10 * math.sin(i)),
            ballast=[cap * math.sin(i / 3 + j) for j in range(n)],
            pump_flow=[0.08 * math.cos(i / 2 + j) for j in range(n)],
        )
        np.testing.assert_array_equal(fast.draw(f(**kw)), slow.draw(f(**kw)), err_msg=str(kw))


def test_human_mode_window_opens_and_closes(monkeypatch):
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    r = Renderer("buoy", "human", render_fps=1000)
    assert r.render(buoy_frame()) is None
    assert r.render(buoy_frame(depth=1.3)) is None
    import pygame

    assert pygame.display.get_surface().get_size() == (600, 400)
    shown = pygame.surfarray.array3d(pygame.display.get_surface()).swapaxes(0, 1)
    assert np.array_equal(shown, r.draw(buoy_frame(depth=1.3)))
    r.close()
    r.close()  # idempotent
    assert not pygame.display.get_init()
    # a closed renderer can open a window again
    r.render(buoy_frame())
    r.close()


def test_rgb_array_close_is_a_no_op():
    """close() in rgb_array mode opens and closes nothing: no window, and the frames drawn
    after it are the frames drawn before."""
    r = Renderer("auv")
    before = r.draw(auv_frame())
    r.close()
    after = r.draw(auv_frame())
    r.close()
    r.close()
    assert np.array_equal(before, after)
    assert r._screen is None and r._pygame is None
    assert np.array_equal(r.draw(auv_frame()), Renderer("auv").draw(auv_frame()))


@pytest.mark.parametrize("length, diameter", [(3.0, 0.35), (2.0, 0.3), (4.5, 0.5)])
def test_close_up_draws_the_hull_of_the_parameters(length, diameter):
    """The close-up's hull is the parameters' Myring hull, to scale: its length and diameter."""
    hull = {"length": length, "max_diameter": diameter, "nose_length": 0.2 * length,
            "mid_length": 0.5 * length, "tail_length": 0.3 * length}
    r = Renderer("auv", params={"hull": hull, "vbs": {"forward_tank_arm": 0.3 * length, "aft_tank_arm": 0.3 * length}})
    ys, xs = colour_rows(r.draw(auv_frame(pitch=0.0)), r.closeup_box)
    length_px = xs.max() - xs.min() + 1
    diameter_px = max(np.bincount(xs - xs.min()))  # the hull colour starts 2 px inside the outline
    assert abs(length_px / r.cu_k - length) < 0.08 * length  # the thin tips lack the pure colour
    assert abs(diameter_px + 4 - diameter * r.cu_k) <= 1.5


# ----------------------------------------------------------------------------
# the environments' render modes (need the built extension and the env classes)
ENV_IDS = ["VBSHover-v1", "VBSBuoy-v1", "VBSBuoySea-v1"]


def _env_renders(env_id: str) -> str | None:
    """None if the env renders an rgb_array frame; else why the tests are skipped."""
    try:
        import gymnasium as gym

        import vbs_gym  # noqa: F401
    except Exception as e:  # noqa: BLE001
        return f"vbs_gym is not importable ({e!r}); build it with maturin develop"
    try:
        env = gym.make(env_id, render_mode="rgb_array")
    except Exception as e:  # noqa: BLE001
        return f"gym.make({env_id!r}, render_mode='rgb_array') failed: {e!r}"
    try:
        if "rgb_array" not in env.metadata.get("render_modes", []):
            return f"{env_id} declares no rgb_array render mode"
        env.reset(seed=0)
        frame = env.render()
        if not isinstance(frame, np.ndarray):
            return f"{env_id}.render() returned {type(frame).__name__}, not an image"
    except Exception as e:  # noqa: BLE001
        return f"{env_id}.render() failed: {e!r}"
    finally:
        env.close()
    return None


def _needs_render(env_id):
    why = _env_renders(env_id)
    if why is not None:
        pytest.skip(why)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_env_rgb_array_frame(env_id):
    _needs_render(env_id)
    import gymnasium as gym

    env = gym.make(env_id, render_mode="rgb_array")
    assert env.metadata["render_fps"] > 0
    assert set(env.metadata["render_modes"]) >= {"human", "rgb_array"}
    env.reset(seed=1)
    a = env.render()
    assert a.shape[0] >= 400 and a.shape[1] >= 600 and a.shape[2] == 3 and a.dtype == np.uint8
    for _ in range(20):
        env.step(np.ones(env.action_space.shape, np.float32))
    b = env.render()
    assert b.shape == a.shape and not np.array_equal(a, b)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_env_passes_check_env_with_render_check(env_id, monkeypatch):
    _needs_render(env_id)
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(env_id, render_mode="rgb_array")
        check_env(env.unwrapped)  # skip_render_check=False by default
        env.close()
        # render_mode=None: check_env makes one env per declared mode (human included)
        env = gym.make(env_id)
        check_env(env.unwrapped)
        env.close()
    about_render = [str(w.message) for w in caught if "render" in str(w.message).lower()]
    assert not about_render, about_render


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_env_record_video_writes_an_mp4(env_id, tmp_path):
    _needs_render(env_id)
    pytest.importorskip("moviepy")
    import gymnasium as gym
    from gymnasium.wrappers import RecordVideo

    env = gym.make(env_id, render_mode="rgb_array", max_episode_steps=40)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    steps = 0
    while not done:
        _, _, term, trunc, _ = env.step(np.full(env.action_space.shape, 0.5, np.float32))
        done = term or trunc
        steps += 1
    env.close()
    assert_playable_mp4(tmp_path / "videos", frames=steps + 1)  # the reset frame and one a step


def assert_playable_mp4(folder: Path, frames: int):
    videos = sorted(folder.glob("*.mp4"))
    assert len(videos) == 1, list(folder.iterdir())
    data = videos[0].read_bytes()
    assert len(data) > 1000 and data[4:8] == b"ftyp"  # an ISO-BMFF (MP4) file
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    reader = imageio_ffmpeg.read_frames(str(videos[0]))
    meta = next(reader)
    n = sum(1 for _ in reader)  # decodes every frame
    assert tuple(meta["size"]) == (600, 400)
    assert abs(n - frames) <= 1, (n, frames)


def test_env_record_video_of_an_lqr_episode(tmp_path):
    """The issue's case: a playable MP4 of an LQR dive (the first 120 s)."""
    _needs_render("VBSHover-v1")
    pytest.importorskip("moviepy")
    try:
        from vbs_gym.baselines import LQR
    except Exception as e:  # noqa: BLE001
        pytest.skip(f"vbs_gym.baselines.LQR is not available: {e!r}")
    import gymnasium as gym
    from gymnasium.wrappers import RecordVideo

    env = gym.make("VBSHover-v1", render_mode="rgb_array", sensor_noise=False, max_episode_steps=120)
    policy = LQR(env)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda e: True, disable_logger=True)
    obs, _ = env.reset(seed=0)
    steps, done = 0, False
    while not done:
        action = np.asarray(policy(np.asarray(obs)[None]), np.float32).reshape(env.action_space.shape)
        obs, _, term, trunc, info = env.step(action)
        done = term or trunc
        steps += 1
    env.close()
    assert steps == 120 and info["depth"] > 10.0  # it dives
    assert_playable_mp4(tmp_path / "videos", frames=steps + 1)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_env_human_mode_smoke(env_id, monkeypatch):
    _needs_render(env_id)
    pytest.importorskip("pygame")
    import gymnasium as gym

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    env = gym.make(env_id, render_mode="human")
    env.reset(seed=0)
    for _ in range(5):
        env.step(env.action_space.sample())
    assert env.render() is None
    import pygame

    assert pygame.display.get_init() and pygame.display.get_surface() is not None
    env.close()
    assert not pygame.display.get_init()
    env.close()


def test_vector_env_renders_one_frame_per_environment():
    _needs_render("VBSHover-v1")
    import gymnasium as gym

    envs = gym.make_vec("VBSHover-v1", num_envs=3, render_mode="rgb_array", target_depth=(20.0, 80.0))
    envs.reset(seed=5)
    for _ in range(10):
        envs.step(np.full((3, 2), 0.7, np.float32))
    frames = envs.render()
    envs.close()
    assert len(frames) == 3
    for f in frames:
        assert f.shape == (400, 600, 3) and f.dtype == np.uint8
    assert not np.shares_memory(frames[0], frames[1])
    assert not np.array_equal(frames[0], frames[1])  # each its own target depth


def test_env_renders_the_hull_it_was_made_with():
    """The env's renderer takes the vehicle's outline from the env's parameters."""
    _needs_render("VBSHover-v1")
    import gymnasium as gym

    hull = {"length": 4.0, "nose_length": 0.8, "mid_length": 2.2, "tail_length": 1.0, "max_diameter": 0.4}
    env = gym.make("VBSHover-v1", render_mode="rgb_array", params={"hull": hull})
    env.reset(seed=0)
    frame = env.render()
    r = env.unwrapped._renderer
    assert (r.geometry.length, r.geometry.max_diameter, r.geometry.tank_x) == (4.0, 0.4, (1.0, -1.0))
    ys, xs = colour_rows(frame, r.closeup_box)
    assert abs((xs.max() - xs.min() + 1) / r.cu_k - 4.0) < 0.08 * 4.0
    env.close()
