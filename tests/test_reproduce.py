"""`vbs-gym reproduce` runs and writes docs/reproduction/ (on a shortened horizon here)."""

from __future__ import annotations

from vbs_gym.cli import main

FIGURES = (
    "fig09-11_open_loop.png",
    "fig13_closed_loop_capacity.png",
    "fig14a_pitch_capacity.png",
    "fig14-15_pitch_cg.png",
    "fig05-06_standalone_vbs.png",
)


def test_reproduce_writes_the_figures_and_the_table(tmp_path, capsys):
    out = tmp_path / "reproduction"
    assert main(["reproduce", "--out", str(out), "--horizon", "60"]) == 0
    for name in FIGURES:
        path = out / name
        assert path.exists() and path.stat().st_size > 1000, name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (out / "README.md").read_text()
    for needle in ("| experiment | quantity | paper | ours |", "Table 3", "Fig. 13", "Fig. 6B", "The differences"):
        assert needle in text
    # Every figure is linked from the README.
    for name in FIGURES:
        assert f"({name})" in text
    printed = capsys.readouterr().out
    assert "README.md" in printed
