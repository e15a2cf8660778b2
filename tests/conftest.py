"""Shared test setup: headless rendering, small helpers for comparing trajectories."""

from __future__ import annotations

import os

# No display in CI: pygame (human rendering) must use its dummy video and audio drivers.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
