"""The picture of an environment: a side view of the water column (:class:`Renderer`).

``Renderer.draw(frame)`` returns an ``H x W x 3`` ``uint8`` image drawn directly
into a NumPy array (no display, no pygame needed).  ``Renderer.show(image)``
puts an image in a pygame window at ``render_fps`` (the way Gymnasium's classic
control envs do it) and ``Renderer.close()`` closes that window.

The picture has three panels:

* **water column** (left): the whole depth range from the surface to the
  seabed or tank floor (``crush_depth``), with a depth scale, the target depth
  (dashed red), the pycnocline when there is one (a tinted band where the
  density changes, centre dashed), and the vehicle at its depth and pitch on
  the depth scale.  At full-ocean scale a 3 m AUV is a few pixels, so there the
  hull is drawn no shorter than 12 px and no thinner than 3 px (the buoy no
  smaller than 6 px across), and two markers
  point at its depth; the bracket on the right shows the close-up's window.
* **close-up** (middle): a window centred on the vehicle, exactly to scale
  (the same metres per pixel on both axes): the Myring hull of the env's
  parameters (3 m x 0.35 m by default) or the buoy (two hemispheres of the
  radius its projected area gives, 0.155 m by default, and the 65 mm middle
  body), pitched, with each ballast tank's water level and each pump's flow as
  an arrow at its port (blue up into the hull: flooding; orange down out of it:
  expelling; length proportional to the flow).
* **readout** (right): time, depth, target, depth error, pitch, pump energy
  used; one gauge per tank (fill from ``-cap`` to ``+cap``, neutral marked)
  and one flow bar per pump (``-max_flow`` .. ``+max_flow``).

The ``frame`` dict (all SI, depth positive down, pitch positive nose-up)::

    time, depth, pitch, target_depth, crush_depth       floats
    ballast, pump_flow                                  one value per tank
    tank_capacity, max_flow, energy, depth_error        floats
    pycnocline        None or {density_jump, center_depth, thickness}
    floor_label       optional str; default "seabed", or "tank floor" for the
                      buoy when crush_depth <= 10 m
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import palette as pal
from .raster import fill_convex, frame_rect, harrow, hline, rect, text
from .vehicle import Geometry, Sprites, draw_body

__all__ = ["Renderer", "RENDER_MODES"]

#: The render modes of the environments (``metadata["render_modes"]``).
RENDER_MODES = ("rgb_array", "human")


def _nice_step(span: float, target_ticks: int) -> float:
    raw = span / max(target_ticks, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        if m * mag >= raw:
            return m * mag
    return 10.0 * mag


def _fmt_depth(v: float, step: float) -> str:
    if step >= 1:
        return f"{v:.0f}"
    if step >= 0.1:
        return f"{v:.1f}"
    return f"{v:.2f}"


def _fmt_energy(e: float) -> str:
    if abs(e) < 1e4:
        return f"{e:.0f} J"
    if abs(e) < 1e7:
        return f"{e / 1e3:.1f} kJ"
    return f"{e / 1e6:.2f} MJ"


def _num(frame, key) -> float:
    v = float(np.asarray(frame[key], np.float64).reshape(()))
    return v if math.isfinite(v) else 0.0


def _vec(frame, key, n) -> np.ndarray:
    v = np.nan_to_num(np.asarray(frame[key], np.float64).reshape(-1))
    if v.size != n:
        raise ValueError(f"frame[{key!r}] must have {n} value(s), one per tank; got {v.size}")
    return v


class Renderer:
    """Draws vbs_gym frames into RGB arrays; optionally shows them in a window.

    Args:
        vehicle: ``"auv"`` (two tanks) or ``"buoy"`` (the stand-alone VBS, one tank).
        render_mode: ``"rgb_array"`` or ``"human"``.
        width, height: image size in pixels, at least 600 x 400.
        render_fps: frame rate of the human-mode window.
        params: the parameter tree (partial or whole) of the environment drawn: the vehicle's
            outline comes from it (see :mod:`vbs_gym.render.vehicle`); docs/model.md section 1's by default.
    """

    def __init__(
        self,
        vehicle: str = "auv",
        render_mode: str = "rgb_array",
        width: int = 600,
        height: int = 400,
        render_fps: int = 30,
        params: Mapping[str, Any] | None = None,
    ):
        if vehicle not in ("auv", "buoy"):
            raise ValueError(f"vehicle must be 'auv' or 'buoy', got {vehicle!r}")
        if render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES}, got {render_mode!r}")
        width, height = int(width), int(height)
        if width < 600 or height < 400:
            raise ValueError(f"the image must be at least 600 x 400 pixels, got {width} x {height}")
        if not render_fps or render_fps <= 0:
            raise ValueError(f"render_fps must be positive, got {render_fps!r}")
        self.vehicle = vehicle
        self.render_mode = render_mode
        self.width, self.height = width, height
        self.render_fps = render_fps
        self.n_tanks = 2 if vehicle == "auv" else 1
        self._bg_key: Any = None
        self._bg: np.ndarray | None = None
        self._strip: np.ndarray | None = None
        self.geometry = Geometry.from_params(params)
        self._sprites = Sprites(vehicle, self.geometry, width)
        self._fast_paste = True  # False: always the masked path (the tests compare the two)
        self._screen = None
        self._no_window = False  # human mode without pygame: warned once, shows nothing
        self._clock = None
        self._pygame = None
        self._layout()

    # -- layout -----------------------------------------------------------
    def _layout(self) -> None:
        W, H = self.width, self.height
        sx = W / 600.0
        self.header_h = 18
        # water column panel
        self.col_x0, self.col_x1 = 0, int(230 * sx)
        self.col_wx0 = 40  # water starts right of the depth labels
        self.col_wx1 = self.col_x1 - 8
        self.y_surf = self.header_h + 22
        self.y_floor = H - 26
        # close-up panel
        self.cu_x0, self.cu_x1 = self.col_x1 + 2, int(420 * sx)
        self.cu_y0, self.cu_y1 = self.header_h, H
        cu_w = self.cu_x1 - self.cu_x0
        if self.vehicle == "auv":
            self.cu_k = 0.8 * cu_w / self.geometry.length  # px per metre
        else:
            self.cu_k = 0.55 * cu_w / (2 * self.geometry.buoy_radius)
        self.cu_span = (self.cu_y1 - self.cu_y0) / self.cu_k  # metres shown
        # readout panel
        self.info_x0, self.info_x1 = self.cu_x1 + 2, W
        #: (x0, y0, x1, y1) of the water in the water-column panel
        self.column_box = (self.col_wx0, self.y_surf - 20, self.col_wx1, H)
        #: (x0, y0, x1, y1) of the close-up panel
        self.closeup_box = (self.cu_x0, self.cu_y0, self.cu_x1, self.cu_y1)

    # -- colours of the water ----------------------------------------------
    @staticmethod
    def _water_rows(z: np.ndarray, pyc) -> np.ndarray:
        """Water colour (float32 RGB) for each depth in ``z``."""
        t = np.exp(-np.clip(z, 0, None) / pal.WATER_LIGHT_DEPTH)[:, None].astype(np.float32)
        c = pal.WATER_DEEP + (pal.WATER_TOP - pal.WATER_DEEP) * t
        if pyc is not None:
            zc, hc = pyc
            g = (1.0 / np.cosh(np.clip((z - zc) / hc, -30, 30)) ** 2)[:, None].astype(np.float32)
            c = c + (pal.PYC_TINT - c) * (0.45 * g)
        return c

    @staticmethod
    def _pyc(frame):
        p = frame.get("pycnocline")
        if not p:
            return None, None
        zc = float(p.get("center_depth", 0.0))
        hc = max(float(p.get("thickness", 1.0)), 1e-6)
        return (zc, hc), float(p.get("density_jump", 0.0))

    def _floor_label(self, frame, crush):
        lab = frame.get("floor_label")
        if lab:
            return str(lab)
        return "tank floor" if (self.vehicle == "buoy" and crush <= 10.0) else "seabed"

    # -- static background ------------------------------------------------------
    def _background(self, crush, pyc, djump, floor_label, cap) -> np.ndarray:
        key = (crush, pyc, djump, floor_label, cap)
        if self._bg is not None and self._bg_key == key:
            return self._bg
        W, H = self.width, self.height
        img = np.empty((H, W, 3), np.uint8)
        img[:] = pal.PANEL
        # header
        rect(img, 0, 0, W, self.header_h, pal.HEADER)
        title = "vbs-gym · AUV with two VBS" if self.vehicle == "auv" else "vbs-gym · stand-alone VBS"
        text(img, 6, 2, title, pal.TEXT, "small")
        text(img, self.cu_x0 + 4, 2, "close-up, to scale", pal.DIM, "small")
        # water column
        ys, yf = self.y_surf, self.y_floor
        k = (yf - ys) / crush
        x0, x1 = self.col_wx0, self.col_wx1
        rect(img, x0, self.header_h, x1, ys, pal.SKY)
        z = (np.arange(ys, yf, dtype=np.float64) + 0.5 - ys) / k
        img[ys:yf, x0:x1] = self._water_rows(z, pyc).astype(np.uint8)[:, None, :]
        floor_col = pal.TANK_FLOOR if floor_label == "tank floor" else pal.SEABED
        rect(img, x0, yf, x1, H, floor_col)
        hline(img, yf, x0, x1, (60, 50, 35))
        hline(img, ys, x0, x1, pal.SURFACE, width=2)
        text(img, x1 - 3, yf + 3, f"{floor_label} {crush:g} m", (30, 25, 20), "small", "r")
        text(img, x1 - 3, ys - 15, "surface", (40, 60, 80), "small", "r")
        step = _nice_step(crush, 8)
        v = 0.0
        while v <= crush + 1e-9:
            y = ys + v * k
            hline(img, y, x0 - 4, x0, pal.DIM)
            if 0 < v < crush:
                hline(img, y, x0, x1, pal.GRID, alpha=0.12)
            text(img, x0 - 6, y, _fmt_depth(v, step), pal.TEXT, "small", "r", "m")
            v += step
        text(img, x0 - 6, self.header_h + 3, "m", pal.DIM, "small", "r")
        if pyc is not None:
            zc, hc = pyc
            if 0 <= zc <= crush:
                hline(img, ys + zc * k, x0, x1, (190, 255, 230), dash=(3, 3))
                text(img, x1 - 3, ys + zc * k - 1, f"pycnocline Δρ {djump:+g}", (200, 255, 235), "small", "r", "b")
        # panel separators
        rect(img, self.cu_x0 - 2, self.header_h, self.cu_x0, H, pal.HEADER)
        rect(img, self.info_x0 - 2, self.header_h, self.info_x0, H, pal.HEADER)
        # readout labels and the static parts of the gauges
        xi = self.info_x0 + 8
        for i, lab in enumerate(("t", "depth", "target", "error", "pitch", "energy")):
            text(img, xi, self.header_h + 6 + 17 * i, lab, pal.DIM, "bold", bg=pal.PANEL)
        self._gauges_static(img, cap)
        self._bg, self._bg_key = img, key
        self._strip = None  # the close-up strip depends on the same things
        return img

    def _gauge_geometry(self):
        n = self.n_tanks
        x0, x1 = self.info_x0, self.width
        ytop = self.header_h + 6 + 17 * 6 + 8
        gh = int(110 + max(self.height - 400, 0) * 0.5)
        slot = (x1 - x0) / n
        centres = [x0 + slot * (i + 0.5) for i in range(n)]
        return ytop, ytop + 32, gh, 22, slot, centres

    def _gauges_static(self, img, cap):
        ytop, yg0, gh, gw, slot, centres = self._gauge_geometry()
        names = ("tank 1 fwd", "tank 2 aft") if self.n_tanks == 2 else ("VBS tank",)
        text(img, self.info_x0 + 8, ytop, "ballast kg  ·  pump", pal.DIM, "small", bg=pal.PANEL)
        for name, cxs in zip(names, centres):
            text(img, cxs, ytop + 15, name, pal.TEXT, "small", "c", bg=pal.PANEL)
            gx0, gx1 = cxs - gw / 2, cxs + gw / 2
            frame_rect(img, gx0 - 1, yg0 - 1, gx1 + 1, yg0 + gh + 1, pal.DIM)
            text(img, gx1 + 4, yg0 - 4, f"+{cap:g}", pal.DIM, "small", bg=pal.PANEL)
            text(img, gx1 + 4, yg0 + gh - 9, f"-{cap:g}", pal.DIM, "small", bg=pal.PANEL)
            text(img, gx1 + 7, yg0 + gh / 2, "0", pal.DIM, "small", "l", "m", bg=pal.PANEL)
            yb = yg0 + gh + 32
            half = slot / 2 - 10
            rect(img, cxs - half, yb - 1, cxs + half, yb + 1, (70, 78, 90))
            rect(img, cxs, yb - 6, cxs + 1, yb + 7, pal.DIM)
            text(img, cxs - half, yb - 18, "-", pal.EXPEL, "small", bg=pal.PANEL)
            text(img, cxs + half, yb - 18, "+", pal.FLOOD, "small", "r", bg=pal.PANEL)
            text(img, cxs, yb + 22, "kg/min", pal.DIM, "small", "c", bg=pal.PANEL)


    # -- frame ------------------------------------------------------------
    def draw(self, frame: dict) -> np.ndarray:
        """Return a fresh ``(height, width, 3)`` uint8 image of ``frame``."""
        n = self.n_tanks
        t = _num(frame, "time")
        z = _num(frame, "depth")
        theta = _num(frame, "pitch") if self.vehicle == "auv" else 0.0
        target = _num(frame, "target_depth")
        crush = _num(frame, "crush_depth")
        if crush <= 0:
            raise ValueError(f"frame['crush_depth'] must be positive, got {crush}")
        ballast = _vec(frame, "ballast", n)
        flow = _vec(frame, "pump_flow", n)
        cap = max(_num(frame, "tank_capacity"), 1e-9)
        qmax = max(_num(frame, "max_flow"), 0.0)
        energy = _num(frame, "energy")
        err = _num(frame, "depth_error")
        pyc, djump = self._pyc(frame)
        floor_label = self._floor_label(frame, crush)
        fill = np.clip((ballast + cap) / (2 * cap), 0.0, 1.0)

        img = self._background(crush, pyc, djump, floor_label, cap).copy()
        H, W = self.height, self.width

        # ---- water column ----
        ys, yf = self.y_surf, self.y_floor
        k = (yf - ys) / crush
        x0, x1 = self.col_wx0, self.col_wx1
        if 0 <= target <= crush:
            yt = ys + target * k
            hline(img, yt, x0, x1, pal.TARGET, dash=(7, 4))
            text(img, x0 + 13, yt - 2, f"target {target:g} m", pal.TARGET, "small", "l", "b")
        # the close-up's window, as a bracket on the right
        ztop, zbot = self._closeup_window(z, crush)
        ya, yb = max(ys + ztop * k, self.header_h), min(ys + zbot * k, H - 1)
        hline(img, ya, x1 - 8, x1, pal.TEXT)
        hline(img, yb, x1 - 8, x1, pal.TEXT)
        rect(img, x1 - 1, ya, x1, yb, pal.TEXT)
        cx = (x0 + x1) / 2
        cy = ys + min(max(z, -0.5), crush * 1.05) * k
        colbox = (x0, self.header_h, x1, H)
        if self.vehicle == "auv":
            sp = self._sprites.get(k, theta, min_r=1.5, min_half=6.0, detail=False)
        else:
            sp = self._sprites.get(k, 0.0, min_r=3.0, detail=k * self.geometry.buoy_radius > 12)
        draw_body(img, cx, cy, sp, colbox, fill, flow, qmax, self._fast_paste)
        fill_convex(img, [(x0 + 1, cy - 4), (x0 + 1, cy + 4), (x0 + 9, cy)], pal.VEHICLE_COLOR)
        fill_convex(img, [(x1 - 3, cy - 4), (x1 - 3, cy + 4), (x1 - 11, cy)], pal.VEHICLE_COLOR)

        # ---- close-up ----
        self._draw_closeup(img, z, ztop, theta, target, crush, pyc, floor_label, fill, flow, qmax)

        # ---- readout ----
        xr = W - 8
        y = self.header_h + 6
        vals = (
            f"{t:.1f} s",
            f"{z:.2f} m",
            f"{target:.2f} m",
            f"{err:+.2f} m",
            f"{math.degrees(theta):+.1f}°",
            _fmt_energy(energy),
        )
        for i, v in enumerate(vals):
            col = pal.TEXT if i != 3 else (pal.TARGET if abs(err) > 1.0 else (140, 230, 140))
            text(img, xr, y + 17 * i, v, col, "bold", "r", bg=pal.PANEL)
        self._gauges_dynamic(img, ballast, fill, flow, qmax)
        return img

    def _closeup_window(self, z, crush):
        """Depth range of the close-up: centred on the vehicle, on whole pixel rows."""
        span, k = self.cu_span, self.cu_k
        top = max(min(max(z - span / 2, -0.25 * span), crush - 0.75 * span), -0.25 * span)
        top = self._strip_z0(crush) + round((top - self._strip_z0(crush)) * k) / k
        return top, top + span

    def _strip_z0(self, crush):
        return -0.25 * self.cu_span

    def _closeup_rows(self, ztop, nrows, crush, pyc, floor_label) -> np.ndarray:
        """Background of the close-up (water, surface, floor, depth ticks) for
        ``nrows`` pixel rows starting at depth ``ztop``."""
        x0, x1 = self.cu_x0, self.cu_x1
        w = x1 - x0
        k = self.cu_k
        rows = ztop + (np.arange(nrows, dtype=np.float64) + 0.5) / k
        col = self._water_rows(rows, pyc)
        col[rows < 0] = pal.SKY
        col[rows > crush] = pal.TANK_FLOOR if floor_label == "tank floor" else pal.SEABED
        out = np.repeat(col.astype(np.uint8)[:, None, :], w, axis=1)
        ydepth = lambda d: (d - ztop) * k  # noqa: E731
        if rows[0] <= 0 <= rows[-1]:
            hline(out, ydepth(0.0), 0, w, pal.SURFACE, width=2)
        if rows[0] <= crush <= rows[-1]:
            hline(out, ydepth(crush), 0, w, (60, 50, 35))
            text(out, w - 4, ydepth(crush) + 3, floor_label, (30, 25, 20), "small", "r")
        if pyc is not None and rows[0] <= pyc[0] <= rows[-1]:
            hline(out, ydepth(pyc[0]), 0, w, (190, 255, 230), dash=(3, 3))
        step = _nice_step(self.cu_span, 7)
        v = math.ceil(max(rows[0], 0.0) / step - 1e-9) * step
        while v <= min(rows[-1], crush) + 1e-9:
            y = ydepth(v)
            hline(out, y, 0, 6, pal.TEXT)
            hline(out, y, 6, w, pal.GRID, alpha=0.15)
            text(out, 8, y - 1, _fmt_depth(v, step) + " m", pal.TEXT, "small", "l", "b")
            v += step
        return out

    def _draw_closeup(self, img, z, ztop, theta, target, crush, pyc, floor_label, fill, flow, qmax):
        x0, x1, y0, y1 = self.cu_x0, self.cu_x1, self.cu_y0, self.cu_y1
        k = self.cu_k
        nrows = y1 - y0
        z0 = self._strip_z0(crush)
        total = int(math.ceil((crush + 0.25 * self.cu_span - z0) * k)) + 1
        if total * (x1 - x0) <= 4_000_000:  # pre-draw the whole depth range once (<= 12 MB)
            if self._strip is None:
                self._strip = self._closeup_rows(z0, max(total, nrows), crush, pyc, floor_label)
            r0 = min(max(int(round((ztop - z0) * k)), 0), self._strip.shape[0] - nrows)
            img[y0:y1, x0:x1] = self._strip[r0 : r0 + nrows]
        else:
            img[y0:y1, x0:x1] = self._closeup_rows(ztop, nrows, crush, pyc, floor_label)
        ydepth = lambda d: y0 + (d - ztop) * k  # noqa: E731
        if ztop <= target <= ztop + self.cu_span:
            hline(img, ydepth(target), x0, x1, pal.TARGET, dash=(7, 4))
        cx = (x0 + x1) / 2
        cy = ydepth(z)
        box = (x0, y0, x1, y1)
        draw_body(img, cx, cy, self._sprites.get(k, theta), box, fill, flow, qmax, self._fast_paste)

    def _gauges_dynamic(self, img, ballast, fill, flow, qmax):
        ytop, yg0, gh, gw, slot, centres = self._gauge_geometry()
        for i, cxs in enumerate(centres):
            gx0, gx1 = cxs - gw / 2, cxs + gw / 2
            hw = gh * float(fill[i])
            rect(img, gx0, yg0, gx1, yg0 + gh - hw, pal.TANK_AIR)
            rect(img, gx0, yg0 + gh - hw, gx1, yg0 + gh, pal.TANK_WATER)
            hline(img, yg0 + gh / 2, gx0 - 4, gx1 + 4, pal.TEXT)  # neutral
            text(img, cxs, yg0 + gh + 4, f"{ballast[i]:+.2f}", pal.TEXT, "bold", "c", bg=pal.PANEL)
            yb = yg0 + gh + 32
            half = slot / 2 - 10
            q = float(flow[i])
            frac = min(abs(q) / qmax, 1.0) if qmax > 0 else 0.0
            if frac > 0.005:
                sign = 1.0 if q > 0 else -1.0
                harrow(img, yb, cxs, cxs + sign * max(half * frac, 4), pal.FLOOD if q > 0 else pal.EXPEL)
                state, col = ("flood", pal.FLOOD) if q > 0 else ("expel", pal.EXPEL)
            else:
                state, col = "off", pal.DIM
            text(img, cxs, yb + 9, f"{state} {q * 60:+.2f}", col, "small", "c", bg=pal.PANEL)

    # -- human mode -------------------------------------------------------
    def show(self, image: np.ndarray) -> None:
        """Show ``image`` in a pygame window, at most ``render_fps`` frames a second."""
        if self._screen is None:
            if self._no_window:
                return
            try:
                import os

                os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
                import pygame
            except ImportError:
                # Without the render extra the human mode shows nothing, and says so once: the
                # env still runs (and Gymnasium's check_env, which renders in every mode of the
                # metadata, passes whichever extras are installed).
                self._no_window = True
                warnings.warn(
                    "render_mode='human' needs pygame to open its window: pip install 'vbs-gym[render]' "
                    "(nothing is shown; render_mode='rgb_array' returns the frames without it)",
                    UserWarning,
                    stacklevel=3,
                )
                return
            self._pygame = pygame
            pygame.display.init()  # the display only: no audio device is opened
            pygame.display.set_caption("vbs-gym")
            self._screen = pygame.display.set_mode((self.width, self.height))
            self._clock = pygame.time.Clock()
        pygame = self._pygame
        pygame.surfarray.blit_array(self._screen, np.ascontiguousarray(image.swapaxes(0, 1)))
        pygame.event.pump()
        self._clock.tick(self.render_fps)
        pygame.display.flip()

    def render(self, frame: dict) -> np.ndarray | None:
        """Gymnasium's ``render()`` in one call: the image in rgb_array mode; in
        human mode the image goes to the window and ``None`` is returned."""
        image = self.draw(frame)
        if self.render_mode == "human":
            self.show(image)
            return None
        return image

    def close(self) -> None:
        """Close the window if one is open; safe to call any number of times."""
        if self._screen is not None and self._pygame is not None:
            self._pygame.display.quit()
            self._pygame.quit()
        self._screen = None
        self._clock = None
        self._pygame = None
