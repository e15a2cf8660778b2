"""Rendering of the vbs_gym environments: a side view of the water column.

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
  (the same metres per pixel on both axes): the Myring hull (3 m x 0.35 m) or
  the buoy (two 0.155 m hemispheres and the 65 mm middle body), pitched, with
  each ballast tank's water level and each pump's flow as an arrow at its port
  (blue up into the hull: flooding; orange down out of it: expelling; length
  proportional to the flow).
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

import base64
import math
import zlib
from typing import Any

import numpy as np

from . import _font

__all__ = ["Renderer", "RENDER_MODES", "VEHICLE_COLOR"]

RENDER_MODES = ("human", "rgb_array")

# ----------------------------------------------------------------------------
# colours (RGB)
VEHICLE_COLOR = (250, 196, 30)  # hull / buoy domes; the tests look for it
_EDGE = (60, 45, 10)
_EDGE_F = np.array(_EDGE, np.float32)
_HULL_F = np.array(VEHICLE_COLOR, np.float32)
_BAND = (150, 150, 160)  # buoy middle body
_TANK_AIR = (225, 232, 238)
_TANK_WATER = (30, 110, 230)
_WATER_U8 = np.array(_TANK_WATER, np.uint8)
_FLOOD = (70, 180, 255)
_EXPEL = (255, 140, 40)
_TARGET = (255, 70, 70)
_SKY = (196, 222, 240)
_SURFACE = (245, 250, 255)
_WATER_TOP = np.array([64, 150, 200], np.float32)
_WATER_DEEP = np.array([8, 32, 78], np.float32)
_PYC_TINT = np.array([40, 200, 160], np.float32)
_SEABED = (150, 125, 85)
_TANK_FLOOR = (130, 130, 135)
_PANEL = (24, 28, 36)
_HEADER = (14, 16, 22)
_TEXT = (225, 230, 235)
_DIM = (140, 150, 160)
_GRID = (255, 255, 255)

_WATER_LIGHT_DEPTH = 40.0  # m, e-folding depth of the water colour

# ----------------------------------------------------------------------------
# vehicle geometry (MODEL.md sections 1, 5 and 8)
_AUV_L, _AUV_D, _AUV_LN, _AUV_LM, _AUV_LT = 3.0, 0.35, 0.6, 1.6, 0.8
_AUV_TANK_X = (1.0, -1.0)  # tank 1 forward, tank 2 aft (body x from CB)
_AUV_TANK_HALF_LEN = 0.22
_AUV_TANK_HALF_H = 0.7 * _AUV_D / 2
_BUOY_R = 0.155  # 150 mm hemisphere plus 5 mm wall
_BUOY_BAND = 0.065  # middle body height
_BUOY_WALL = 0.012


def _myring_table(n: int = 721) -> tuple[np.ndarray, np.ndarray]:
    """Radius r against body x (forward from the centre of buoyancy), x ascending."""
    s = np.linspace(0.0, _AUV_L, n)
    r = np.full(n, _AUV_D / 2)
    nose = s < _AUV_LN
    r[nose] = _AUV_D / 2 * (1 - ((_AUV_LN - s[nose]) / _AUV_LN) ** 2) ** 0.5
    tail = s > _AUV_LN + _AUV_LM
    r[tail] = _AUV_D / 2 * (1 - ((s[tail] - _AUV_LN - _AUV_LM) / _AUV_LT) ** 2)
    r = np.clip(r, 0.0, None)
    s_cb = float(np.sum(s * r * r) / np.sum(r * r))
    x = s_cb - s
    return x[::-1].copy(), r[::-1].copy()


_HULL_X, _HULL_R = _myring_table()
_HULL_XMAX = float(max(-_HULL_X[0], _HULL_X[-1]))


# ----------------------------------------------------------------------------
# text: pre-rendered monospace glyph atlases (see scripts/make_font.py)
class _Font:
    def __init__(self, name: str):
        n, h, w, chunks = _font.ATLASES[name]
        raw = zlib.decompress(base64.b64decode("".join(chunks)))
        self.atlas = np.frombuffer(raw, np.uint8).reshape(n, h, w).astype(np.float32) / 255.0
        self.h, self.w = h, w
        self.index = {c: i for i, c in enumerate(_font.CHARS)}
        self.unknown = self.index["?"]
        self.cache: dict[str, np.ndarray] = {}

    def mask(self, s: str) -> np.ndarray:
        m = self.cache.get(s)
        if m is None:
            if len(self.cache) > 4096:
                self.cache.clear()
            codes = np.fromiter((self.index.get(c, self.unknown) for c in s), np.intp, len(s))
            g = self.atlas[codes]  # (n, h, w)
            m = np.ascontiguousarray(g.transpose(1, 0, 2).reshape(self.h, len(s) * self.w))
            self.cache[s] = m
        return m


_FONTS: dict[str, _Font] = {}


def _get_font(name: str) -> _Font:
    f = _FONTS.get(name)
    if f is None:
        f = _FONTS[name] = _Font(name)
    return f


_PATCHES: dict[tuple, np.ndarray] = {}


def _patch(f: _Font, s: str, color, bg) -> np.ndarray:
    key = (id(f), s, color, bg)
    p = _PATCHES.get(key)
    if p is None:
        if len(_PATCHES) > 4096:
            _PATCHES.clear()
        a = f.mask(s)[:, :, None]
        bgc = np.asarray(bg, np.float32)
        p = _PATCHES[key] = (bgc + (np.asarray(color, np.float32) - bgc) * a + 0.5).astype(np.uint8)
    return p


def _text(img, x, y, s, color, font="small", anchor="l", valign="t", bg=None):
    """Draw string ``s`` into ``img``; anchor l/c/r horizontally, valign t/m/b.

    With ``bg`` (the solid colour under the text) a cached RGB patch is pasted;
    without it the glyph coverage is blended over whatever is there.
    """
    if not s:
        return
    f = _get_font(font)
    m = f.mask(s)
    h, w = m.shape
    x = int(round(x - (w if anchor == "r" else w / 2 if anchor == "c" else 0)))
    y = int(round(y - (h if valign == "b" else h / 2 if valign == "m" else 0)))
    H, W = img.shape[:2]
    x0, y0, x1, y1 = max(x, 0), max(y, 0), min(x + w, W), min(y + h, H)
    if x0 >= x1 or y0 >= y1:
        return
    if bg is not None:
        img[y0:y1, x0:x1] = _patch(f, s, color, bg)[y0 - y : y1 - y, x0 - x : x1 - x]
        return
    a = m[y0 - y : y1 - y, x0 - x : x1 - x, None]
    reg = img[y0:y1, x0:x1].astype(np.float32)
    reg += (np.asarray(color, np.float32) - reg) * a
    img[y0:y1, x0:x1] = reg.astype(np.uint8)


# ----------------------------------------------------------------------------
# primitive drawing
def _rect(img, x0, y0, x1, y1, color, alpha=1.0):
    H, W = img.shape[:2]
    x0, x1 = max(int(round(x0)), 0), min(int(round(x1)), W)
    y0, y1 = max(int(round(y0)), 0), min(int(round(y1)), H)
    if x0 >= x1 or y0 >= y1:
        return
    if alpha >= 1.0:
        img[y0:y1, x0:x1] = color
    else:
        reg = img[y0:y1, x0:x1].astype(np.float32)
        reg += (np.asarray(color, np.float32) - reg) * alpha
        img[y0:y1, x0:x1] = reg.astype(np.uint8)


def _frame_rect(img, x0, y0, x1, y1, color):
    _rect(img, x0, y0, x1, y0 + 1, color)
    _rect(img, x0, y1 - 1, x1, y1, color)
    _rect(img, x0, y0, x0 + 1, y1, color)
    _rect(img, x1 - 1, y0, x1, y1, color)


def _hline(img, y, x0, x1, color, dash=None, alpha=1.0, width=1):
    """Horizontal line in the pixel rows from the one containing ``y`` down."""
    H, W = img.shape[:2]
    y = math.floor(y)
    x0, x1 = max(int(round(x0)), 0), min(int(round(x1)), W)
    if y < 0 or y + width > H or x0 >= x1:
        return
    if dash is None:
        _rect(img, x0, y, x1, y + width, color, alpha)
        return
    on, off = dash
    cols = np.arange(x0, x1)
    cols = cols[((cols - x0) % (on + off)) < on]
    img[y : y + width, cols] = color


_POLYS: dict[bytes, np.ndarray] = {}


def _fill_convex(img, pts, color):
    """Fill a convex polygon given as a sequence of (x, y) pixel coordinates.

    The coverage mask is cached per shape (vertices relative to the integer
    corner, to 1/4 px), so repeated arrows and markers cost one masked store.
    """
    pts = np.asarray(pts, np.float64)
    ox, oy = math.floor(pts[:, 0].min()), math.floor(pts[:, 1].min())
    rel = np.round((pts - (ox, oy)) * 4.0) / 4.0
    key = rel.tobytes()
    m = _POLYS.get(key)
    if m is None:
        if len(_POLYS) > 4096:
            _POLYS.clear()
        w = int(math.ceil(rel[:, 0].max())) + 1
        h = int(math.ceil(rel[:, 1].max())) + 1
        X = np.arange(w, dtype=np.float64)[None, :] + 0.5
        Y = np.arange(h, dtype=np.float64)[:, None] + 0.5
        pos = np.ones((h, w), bool)
        neg = np.ones_like(pos)
        for i in range(len(rel)):
            ax, ay = rel[i]
            bx, by = rel[(i + 1) % len(rel)]
            c = (bx - ax) * (Y - ay) - (by - ay) * (X - ax)
            pos &= c >= 0
            neg &= c <= 0
        m = _POLYS[key] = pos | neg
    h, w = m.shape
    H, W = img.shape[:2]
    x0, y0, x1, y1 = max(ox, 0), max(oy, 0), min(ox + w, W), min(oy + h, H)
    if x0 >= x1 or y0 >= y1:
        return
    img[y0:y1, x0:x1][m[y0 - oy : y1 - oy, x0 - ox : x1 - ox]] = color


def _varrow(img, x, y_from, y_to, color, shaft=4, head_w=11, head_l=7):
    """Vertical arrow from y_from to y_to (tip), centred on column x."""
    d = 1.0 if y_to > y_from else -1.0
    length = abs(y_to - y_from)
    hl = min(head_l, length)
    y_base = y_to - d * hl
    if length > hl:
        ya, yb = sorted((y_from, y_base))
        _rect(img, x - shaft / 2, ya, x + shaft / 2, yb, color)
    _fill_convex(img, [(x - head_w / 2, y_base), (x + head_w / 2, y_base), (x, y_to)], color)


def _harrow(img, y, x_from, x_to, color, shaft=6, head_w=12, head_l=7):
    d = 1.0 if x_to > x_from else -1.0
    length = abs(x_to - x_from)
    hl = min(head_l, length)
    x_base = x_to - d * hl
    if length > hl:
        xa, xb = sorted((x_from, x_base))
        _rect(img, xa, y - shaft / 2, xb, y + shaft / 2, color)
    _fill_convex(img, [(x_base, y - head_w / 2), (x_base, y + head_w / 2), (x_to, y)], color)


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


def _num(frame, key, default=None) -> float:
    v = frame.get(key, default) if default is not None else frame[key]
    v = float(np.asarray(v, np.float64).reshape(()))
    return v if math.isfinite(v) else 0.0


def _vec(frame, key, n) -> np.ndarray:
    v = np.nan_to_num(np.asarray(frame[key], np.float64).reshape(-1))
    if v.size != n:
        raise ValueError(f"frame[{key!r}] must have {n} value(s), one per tank; got {v.size}")
    return v


# ----------------------------------------------------------------------------
class Renderer:
    """Draws vbs_gym frames into RGB arrays; optionally shows them in a window.

    Args:
        vehicle: ``"auv"`` (two tanks) or ``"buoy"`` (the stand-alone VBS, one tank).
        render_mode: ``"rgb_array"`` or ``"human"``.
        width, height: image size in pixels, at least 600 x 400.
        render_fps: frame rate of the human-mode window.
    """

    def __init__(
        self,
        vehicle: str = "auv",
        render_mode: str = "rgb_array",
        width: int = 600,
        height: int = 400,
        render_fps: int = 30,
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
        self._sprites: dict = {}
        self._fast_paste = True  # False: always the masked path (the tests compare the two)
        self._screen = None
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
            self.cu_k = 0.8 * cu_w / _AUV_L  # px per metre
        else:
            self.cu_k = 0.55 * cu_w / (2 * _BUOY_R)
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
        t = np.exp(-np.clip(z, 0, None) / _WATER_LIGHT_DEPTH)[:, None].astype(np.float32)
        c = _WATER_DEEP + (_WATER_TOP - _WATER_DEEP) * t
        if pyc is not None:
            zc, hc = pyc
            g = (1.0 / np.cosh(np.clip((z - zc) / hc, -30, 30)) ** 2)[:, None].astype(np.float32)
            c = c + (_PYC_TINT - c) * (0.45 * g)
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
        img[:] = _PANEL
        # header
        _rect(img, 0, 0, W, self.header_h, _HEADER)
        title = "vbs-gym · AUV with two VBS" if self.vehicle == "auv" else "vbs-gym · stand-alone VBS"
        _text(img, 6, 2, title, _TEXT, "small")
        _text(img, self.cu_x0 + 4, 2, "close-up, to scale", _DIM, "small")
        # water column
        ys, yf = self.y_surf, self.y_floor
        k = (yf - ys) / crush
        x0, x1 = self.col_wx0, self.col_wx1
        _rect(img, x0, self.header_h, x1, ys, _SKY)
        z = (np.arange(ys, yf, dtype=np.float64) + 0.5 - ys) / k
        img[ys:yf, x0:x1] = self._water_rows(z, pyc).astype(np.uint8)[:, None, :]
        floor_col = _TANK_FLOOR if floor_label == "tank floor" else _SEABED
        _rect(img, x0, yf, x1, H, floor_col)
        _hline(img, yf, x0, x1, (60, 50, 35))
        _hline(img, ys, x0, x1, _SURFACE, width=2)
        _text(img, x1 - 3, yf + 3, f"{floor_label} {crush:g} m", (30, 25, 20), "small", "r")
        _text(img, x1 - 3, ys - 15, "surface", (40, 60, 80), "small", "r")
        step = _nice_step(crush, 8)
        v = 0.0
        while v <= crush + 1e-9:
            y = ys + v * k
            _hline(img, y, x0 - 4, x0, _DIM)
            if 0 < v < crush:
                _hline(img, y, x0, x1, _GRID, alpha=0.12)
            _text(img, x0 - 6, y, _fmt_depth(v, step), _TEXT, "small", "r", "m")
            v += step
        _text(img, x0 - 6, self.header_h + 3, "m", _DIM, "small", "r")
        if pyc is not None:
            zc, hc = pyc
            if 0 <= zc <= crush:
                _hline(img, ys + zc * k, x0, x1, (190, 255, 230), dash=(3, 3))
                _text(img, x1 - 3, ys + zc * k - 1, f"pycnocline Δρ {djump:+g}", (200, 255, 235), "small", "r", "b")
        # panel separators
        _rect(img, self.cu_x0 - 2, self.header_h, self.cu_x0, H, _HEADER)
        _rect(img, self.info_x0 - 2, self.header_h, self.info_x0, H, _HEADER)
        # readout labels and the static parts of the gauges
        xi = self.info_x0 + 8
        for i, lab in enumerate(("t", "depth", "target", "error", "pitch", "energy")):
            _text(img, xi, self.header_h + 6 + 17 * i, lab, _DIM, "bold", bg=_PANEL)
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
        _text(img, self.info_x0 + 8, ytop, "ballast kg  ·  pump", _DIM, "small", bg=_PANEL)
        for name, cxs in zip(names, centres):
            _text(img, cxs, ytop + 15, name, _TEXT, "small", "c", bg=_PANEL)
            gx0, gx1 = cxs - gw / 2, cxs + gw / 2
            _frame_rect(img, gx0 - 1, yg0 - 1, gx1 + 1, yg0 + gh + 1, _DIM)
            _text(img, gx1 + 4, yg0 - 4, f"+{cap:g}", _DIM, "small", bg=_PANEL)
            _text(img, gx1 + 4, yg0 + gh - 9, f"-{cap:g}", _DIM, "small", bg=_PANEL)
            _text(img, gx1 + 7, yg0 + gh / 2, "0", _DIM, "small", "l", "m", bg=_PANEL)
            yb = yg0 + gh + 32
            half = slot / 2 - 10
            _rect(img, cxs - half, yb - 1, cxs + half, yb + 1, (70, 78, 90))
            _rect(img, cxs, yb - 6, cxs + 1, yb + 7, _DIM)
            _text(img, cxs - half, yb - 18, "-", _EXPEL, "small", bg=_PANEL)
            _text(img, cxs + half, yb - 18, "+", _FLOOD, "small", "r", bg=_PANEL)
            _text(img, cxs, yb + 22, "kg/min", _DIM, "small", "c", bg=_PANEL)

    # -- vehicle rasterisers ----------------------------------------------
    # A vehicle is rasterised once per (scale, pitch to 0.1 deg) into a sprite:
    # masks of its opaque pixels with their colours, an antialiased rim, and per
    # tank the interior pixels with their body-down coordinate, so that a frame
    # only pastes the sprite, fills the tanks to their level and adds the pump
    # arrows.  The sprite is centred on a whole pixel.
    def _sprite(self, k, theta, min_r=0.0, min_half=0.0, detail=True) -> dict:
        key = (k, round(math.degrees(theta) * 10.0), min_r, min_half, detail)
        sp = self._sprites.get(key)
        if sp is not None:
            return sp
        if len(self._sprites) > 512:
            self._sprites.clear()
        theta = key[1] / 10.0 * math.pi / 180.0
        sp = (
            self._auv_sprite(k, theta, min_r, min_half, detail)
            if self.vehicle == "auv"
            else self._buoy_sprite(max(k, min_r / _BUOY_R), detail)
        )
        self._sprites[key] = sp
        return sp

    @staticmethod
    def _grid(ex, ey):
        ix, iy = int(math.ceil(ex)), int(math.ceil(ey))
        dx = (np.arange(-ix, ix + 1, dtype=np.float32) + 0.5)[None, :]
        dy = (np.arange(-iy, iy + 1, dtype=np.float32) + 0.5)[:, None]
        return -ix, -iy, dx, dy

    def _finish(self, ox, oy, d, rgb, inside, detail, tanks, ports):
        rim = ((d > -0.5) & ~inside) if detail else np.zeros_like(inside)
        alpha = np.clip(d + 0.5, 0.0, 1.0)[:, :, None].astype(np.float32)
        # flat pixel indices (row * image width + column, from the sprite's
        # corner) for the fast path: a sprite wholly inside its panel is pasted
        # with three integer-indexed stores instead of masked copies
        W = self.width
        lin = np.arange(inside.shape[0])[:, None] * W + np.arange(inside.shape[1])[None, :]
        fast_tanks = []
        for interior, rows, lo, hi in tanks:
            m = interior[:, :, 0]
            fast_tanks.append((lin[m], np.nonzero(m)[0], rows, lo, hi))  # row-major: rows ascending
        return {
            "ox": ox, "oy": oy, "opaque": inside, "opaque3": inside[:, :, None], "rgb": rgb, "rim": rim,
            "has_rim": bool(rim.any()), "alpha": alpha, "tanks": tanks, "ports": ports,
            "op_idx": lin[inside], "op_rgb": rgb[inside], "rim_idx": lin[rim], "rim_a": alpha[rim],
            "fast_tanks": fast_tanks,
        }

    def _auv_sprite(self, k, theta, min_r, min_half, detail):
        c, s = math.cos(theta), math.sin(theta)
        half = max(_HULL_XMAX * k, min_half)
        rmax = max(_AUV_D / 2 * k, min_r)
        ox, oy, dx, dy = self._grid(half * abs(c) + rmax * abs(s) + 2, half * abs(s) + rmax * abs(c) + 2)
        along = dx * c - dy * s  # px, forward
        norm = dx * s + dy * c  # px, body-down
        kl = half / _HULL_XMAX  # px per metre along the hull (> k only when enlarged)
        rpx = np.interp(along / kl, _HULL_X, _HULL_R, left=0.0, right=0.0).astype(np.float32) * (rmax / (_AUV_D / 2))
        d = rpx - np.abs(norm)  # px inside the hull surface
        inside = d > 0.5
        if detail:  # a smooth dark outline one pixel wide
            t = np.clip(d - 1.0, 0.0, 1.0)[:, :, None]
            rgb = (_EDGE_F + (_HULL_F - _EDGE_F) * t + 0.5).astype(np.uint8)
        else:
            rgb = np.empty(inside.shape + (3,), np.uint8)
            rgb[:] = VEHICLE_COLOR
            if rmax > 2:
                rgb[inside & (d < 1.0)] = _EDGE
        tanks, ports = [], []
        if detail:
            th = _AUV_TANK_HALF_H * k
            tl = _AUV_TANK_HALF_LEN * k
            for xt in _AUV_TANK_X:
                ta = np.abs(along - xt * k)
                tank = (ta <= tl) & (np.abs(norm) <= th)
                border = tank & ((ta > tl - 1) | (np.abs(norm) > th - 1))
                interior = tank & ~border
                rgb[border] = _EDGE
                rgb[interior] = _TANK_AIR
                # the water surface stays level: measure it on the image's vertical
                yc = -xt * k * s
                ext = th * abs(c) + tl * abs(s)
                tanks.append((interior[:, :, None], (dy - yc).ravel(), -ext, ext))
                ports.append((xt * k * c + _AUV_D / 2 * k * s, -xt * k * s + _AUV_D / 2 * k * c))
        inside &= rpx > 0
        d = np.where(rpx > 0, d, -1.0)
        return self._finish(ox, oy, d, rgb, inside, detail, tanks, ports)

    def _buoy_sprite(self, k, detail):
        R = _BUOY_R * k
        hb = _BUOY_BAND / 2 * k
        ox, oy, dx, dy = self._grid(R + 2, R + hb + 2)
        # signed distance to a vertical capsule: exact for two hemispheres + band
        d = R - np.sqrt(dx * dx + np.maximum(np.abs(dy) - hb, 0) ** 2)
        inside = d > 0.5
        band = np.broadcast_to(np.abs(dy) <= hb, inside.shape)
        base = np.where(band[:, :, None], np.array(_BAND, np.float32), _HULL_F)
        t = np.clip(d - 1.0, 0.0, 1.0)[:, :, None] if detail else 1.0
        rgb = (_EDGE_F + (base - _EDGE_F) * t + 0.5).astype(np.uint8)
        tanks, ports = [], []
        if detail:
            wall = max(_BUOY_WALL * k, 2.0)
            tank = (d > wall) & (dy > hb)
            rgb[tank] = _TANK_AIR
            tanks.append((tank[:, :, None], dy.ravel(), hb, hb + R - wall))
            ports.append((0.0, hb + R))
        return self._finish(ox, oy, d, rgb, inside, detail, tanks, ports)

    def _draw_body(self, img, cx, cy, sp, box, fill, flow, max_flow):
        bx0, by0, bx1, by1 = box
        icx, icy = int(round(cx)), int(round(cy))
        h, w = sp["opaque"].shape
        x0, y0 = icx + sp["ox"], icy + sp["oy"]
        cx0, cy0, cx1, cy1 = max(x0, bx0), max(y0, by0), min(x0 + w, bx1), min(y0 + h, by1)
        if cx0 >= cx1 or cy0 >= cy1:
            return
        inside_box = (cx0, cy0, cx1, cy1) == (x0, y0, x0 + w, y0 + h)
        if self._fast_paste and inside_box and img.flags.c_contiguous and img.shape[1] == self.width:
            flat = img.reshape(-1, 3)
            base = y0 * self.width + x0
            if sp["has_rim"]:
                idx = sp["rim_idx"] + base
                px = flat[idx].astype(np.float32)
                flat[idx] = (px + (_EDGE_F - px) * sp["rim_a"]).astype(np.uint8)
            flat[sp["op_idx"] + base] = sp["op_rgb"]
            for (t_idx, t_rows, rows, lo, hi), f in zip(sp["fast_tanks"], fill):
                level = hi - (hi - lo) * float(f)
                first = int(np.searchsorted(t_rows, int(np.searchsorted(rows, level))))
                flat[t_idx[first:] + base] = _WATER_U8
            for (px_, py_), q in zip(sp["ports"], flow):
                self._pump_arrow(img, icx + px_, icy + py_, float(q), max_flow, box)
            return
        sl = (slice(cy0 - y0, cy1 - y0), slice(cx0 - x0, cx1 - x0))
        reg = img[cy0:cy1, cx0:cx1]
        rim = sp["rim"][sl]
        if sp["has_rim"]:
            a = sp["alpha"][sl][rim]
            reg[rim] = (reg[rim] * (1 - a) + _EDGE_F * a).astype(np.uint8)
        np.copyto(reg, sp["rgb"][sl], where=sp["opaque3"][sl])
        r0 = sl[0].start
        for (interior, rows, lo, hi), f in zip(sp["tanks"], fill):
            # the tank's water: its interior pixels in the rows below the level
            level = hi - (hi - lo) * float(f)
            first = max(int(np.searchsorted(rows, level)) - r0, 0)
            np.copyto(reg[first:], _WATER_U8, where=interior[sl][first:])
        for (px, py), q in zip(sp["ports"], flow):
            self._pump_arrow(img, icx + px, icy + py, float(q), max_flow, box)

    def _pump_arrow(self, img, px, py, q, max_flow, box):
        if max_flow <= 0 or abs(q) < 1e-9:
            return
        frac = min(abs(q) / max_flow, 1.0)
        length = 10 + 34 * frac
        bx0, by0, bx1, by1 = box
        sub = img[by0:by1, bx0:bx1]
        px, py = px - bx0, py - by0
        if q > 0:  # flooding: water flows up into the tank
            _varrow(sub, px, py + 3 + length, py + 3, _FLOOD)
        else:
            _varrow(sub, px, py + 3, py + 3 + length, _EXPEL)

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
            _hline(img, yt, x0, x1, _TARGET, dash=(7, 4))
            _text(img, x0 + 13, yt - 2, f"target {target:g} m", _TARGET, "small", "l", "b")
        # the close-up's window, as a bracket on the right
        ztop, zbot = self._closeup_window(z, crush)
        ya, yb = max(ys + ztop * k, self.header_h), min(ys + zbot * k, H - 1)
        _hline(img, ya, x1 - 8, x1, _TEXT)
        _hline(img, yb, x1 - 8, x1, _TEXT)
        _rect(img, x1 - 1, ya, x1, yb, _TEXT)
        cx = (x0 + x1) / 2
        cy = ys + min(max(z, -0.5), crush * 1.05) * k
        colbox = (x0, self.header_h, x1, H)
        if self.vehicle == "auv":
            sp = self._sprite(k, theta, min_r=1.5, min_half=6.0, detail=False)
        else:
            sp = self._sprite(k, 0.0, min_r=3.0, detail=k * _BUOY_R > 12)
        self._draw_body(img, cx, cy, sp, colbox, fill, flow, qmax)
        _fill_convex(img, [(x0 + 1, cy - 4), (x0 + 1, cy + 4), (x0 + 9, cy)], VEHICLE_COLOR)
        _fill_convex(img, [(x1 - 3, cy - 4), (x1 - 3, cy + 4), (x1 - 11, cy)], VEHICLE_COLOR)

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
            col = _TEXT if i != 3 else (_TARGET if abs(err) > 1.0 else (140, 230, 140))
            _text(img, xr, y + 17 * i, v, col, "bold", "r", bg=_PANEL)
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
        col[rows < 0] = _SKY
        col[rows > crush] = _TANK_FLOOR if floor_label == "tank floor" else _SEABED
        out = np.repeat(col.astype(np.uint8)[:, None, :], w, axis=1)
        ydepth = lambda d: (d - ztop) * k  # noqa: E731
        if rows[0] <= 0 <= rows[-1]:
            _hline(out, ydepth(0.0), 0, w, _SURFACE, width=2)
        if rows[0] <= crush <= rows[-1]:
            _hline(out, ydepth(crush), 0, w, (60, 50, 35))
            _text(out, w - 4, ydepth(crush) + 3, floor_label, (30, 25, 20), "small", "r")
        if pyc is not None and rows[0] <= pyc[0] <= rows[-1]:
            _hline(out, ydepth(pyc[0]), 0, w, (190, 255, 230), dash=(3, 3))
        step = _nice_step(self.cu_span, 7)
        v = math.ceil(max(rows[0], 0.0) / step - 1e-9) * step
        while v <= min(rows[-1], crush) + 1e-9:
            y = ydepth(v)
            _hline(out, y, 0, 6, _TEXT)
            _hline(out, y, 6, w, _GRID, alpha=0.15)
            _text(out, 8, y - 1, _fmt_depth(v, step) + " m", _TEXT, "small", "l", "b")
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
            _hline(img, ydepth(target), x0, x1, _TARGET, dash=(7, 4))
        cx = (x0 + x1) / 2
        cy = ydepth(z)
        box = (x0, y0, x1, y1)
        self._draw_body(img, cx, cy, self._sprite(k, theta), box, fill, flow, qmax)

    def _gauges_dynamic(self, img, ballast, fill, flow, qmax):
        ytop, yg0, gh, gw, slot, centres = self._gauge_geometry()
        for i, cxs in enumerate(centres):
            gx0, gx1 = cxs - gw / 2, cxs + gw / 2
            hw = gh * float(fill[i])
            _rect(img, gx0, yg0, gx1, yg0 + gh - hw, _TANK_AIR)
            _rect(img, gx0, yg0 + gh - hw, gx1, yg0 + gh, _TANK_WATER)
            _hline(img, yg0 + gh / 2, gx0 - 4, gx1 + 4, _TEXT)  # neutral
            _text(img, cxs, yg0 + gh + 4, f"{ballast[i]:+.2f}", _TEXT, "bold", "c", bg=_PANEL)
            yb = yg0 + gh + 32
            half = slot / 2 - 10
            q = float(flow[i])
            frac = min(abs(q) / qmax, 1.0) if qmax > 0 else 0.0
            if frac > 0.005:
                sign = 1.0 if q > 0 else -1.0
                _harrow(img, yb, cxs, cxs + sign * max(half * frac, 4), _FLOOD if q > 0 else _EXPEL)
                state, col = ("flood", _FLOOD) if q > 0 else ("expel", _EXPEL)
            else:
                state, col = "off", _DIM
            _text(img, cxs, yb + 9, f"{state} {q * 60:+.2f}", col, "small", "c", bg=_PANEL)

    # -- human mode -------------------------------------------------------
    def show(self, image: np.ndarray) -> None:
        """Show ``image`` in a pygame window, at most ``render_fps`` frames a second."""
        if self._screen is None:
            try:
                import os

                os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
                import pygame
            except ImportError as e:  # pragma: no cover - pygame is a declared extra
                raise ImportError('human rendering needs pygame: pip install "pygame>=2.1"') from e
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
