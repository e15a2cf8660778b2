"""The documents state what the code defines: every env id, command, config, scenario, shipped
policy and count they name is checked against the code, and they speak of today's code only."""

from __future__ import annotations

import re
from pathlib import Path

import gymnasium as gym
import pytest

import vbs_gym
from vbs_gym import _core, cli
from vbs_gym.evaluation import SCENARIOS
from vbs_gym.tools import config_files

ROOT = Path(__file__).resolve().parents[1]
USER_DOCS = [ROOT / "README.md", ROOT / "BENCHMARKS.md", ROOT / "agents" / "policies" / "README.md",
             *sorted((ROOT / "docs").glob("*.md"))]


def _text(paths=USER_DOCS) -> str:
    return "\n".join(p.read_text(encoding="utf-8") for p in paths)


@pytest.mark.parametrize("name,limit", [("README.md", 200), ("BENCHMARKS.md", 300), ("docs/agents.md", 300)])
def test_documents_stay_short(name, limit):
    assert len((ROOT / name).read_text(encoding="utf-8").splitlines()) <= limit


def test_every_env_id_named_is_registered():
    ids = set(re.findall(r"\b((?:VBS\w+|mo-vbs-[a-z-]+?)-v\d)\b", _text()))
    assert {"VBSHover-v1", "mo-vbs-hover-v1"} <= ids
    for env_id in ids:
        assert env_id in gym.registry, env_id
    for env_id in ("VBSHover-v1", "VBSBuoy-v1", "VBSBuoySea-v1", "mo-vbs-hover-v1", "mo-vbs-buoy-v1",
                   "mo-vbs-buoy-sea-v1"):
        assert env_id in (ROOT / "README.md").read_text() or env_id in (ROOT / "docs" / "model.md").read_text(), env_id


def test_every_command_named_exists():
    named = set(re.findall(r"(?:`|^\s{4}|^\$ )vbs-gym ([a-z][a-z-]*)", _text(), flags=re.M))
    unknown = named - set(cli.COMMANDS)
    assert not unknown, unknown
    readme = (ROOT / "README.md").read_text()
    for cmd in ("train", "eval", "front", "selftest"):
        assert f"vbs-gym {cmd}" in readme, cmd
    makefile = (ROOT / "Makefile").read_text()
    for target in re.findall(r"`make ([a-z][a-z-]+)`|^\s{4}make ([a-z][a-z-]+)", _text(), flags=re.M):
        target = target[0] or target[1]
        assert re.search(rf"^{re.escape(target)}:", makefile, re.M), target


def test_every_config_named_is_packaged():
    packaged = set(config_files.packaged())
    named = set(re.findall(r"--config (?:agents/configs/)?([a-z0-9_]+)(?:\.yaml)?(?![/\w])", _text()))
    named |= set(re.findall(r"`([a-z0-9_]+)\.yaml`", _text()))
    assert named and not (named - packaged), named - packaged
    agents = (ROOT / "docs" / "agents.md").read_text()
    for c in config_files.listing():
        if c.status == "recommended" and c.backend != "rllib":
            assert f"`{c.name}`" in agents, c.name
    for backend_algo, name in config_files.DEFAULTS.items():
        if backend_algo[0] != "rllib":
            assert name in (ROOT / "README.md").read_text() + agents, name


def test_every_shipped_policy_is_described_and_every_named_one_exists():
    shipped = sorted(p.name for p in (ROOT / "agents" / "policies").iterdir() if p.suffix in (".zip", ".pt"))
    readme = (ROOT / "agents" / "policies" / "README.md").read_text()
    for name in shipped:
        assert f"| `{name}` |" in readme, name
    for path in set(re.findall(r"agents/policies/([\w.]+\.(?:zip|pt|pkl))", _text() + (ROOT / "Makefile").read_text())):
        assert (ROOT / "agents" / "policies" / path).is_file(), path
    named = set(re.findall(r"`((?:ppo|sac|torchrl)_[a-z_]+\.(?:zip|pt))`", _text()))
    assert not (named - set(shipped)), named - set(shipped)
    from vbs_gym.tools.demo import POLICIES, PREFERENCE_POLICIES

    assert set(POLICIES) | set(PREFERENCE_POLICIES) == set(shipped)


def test_every_scenario_is_documented_and_every_named_one_exists():
    baselines = (ROOT / "docs" / "baselines.md").read_text()
    for name in SCENARIOS:
        assert f"`{name}`" in baselines or f"| {name} |" in baselines, name
    for name in re.findall(r"--scenario ([a-z_0-9]+)", _text()):
        assert name in SCENARIOS, name


def test_the_counts_the_docs_state():
    doc = vbs_gym.VBSHoverEnv.__doc__
    assert f"Box(-1, 1, ({len(_core.AUV_OBS_NAMES)},), float32)" in doc
    assert len(vbs_gym.OBJECTIVES) == 3 and "three objectives" in (ROOT / "README.md").read_text()
    n_scen = len(SCENARIOS)
    assert f"{n_scen} scenarios" in (ROOT / "BENCHMARKS.md").read_text()


def test_user_docs_speak_of_todays_code():
    # No history: no "issue N", no rounds, no "before this", no host that ran a row.
    text = _text()
    for pattern in (r"\bissue \d+", r"\b(?:this|previous|fifth|eighth|second|third|fourth) round\b",
                    r"the issue's targets", r"shipped before", r"\bwas shipped\b", r"the faster of the two"):
        found = re.findall(pattern, text, flags=re.I)
        assert not found, (pattern, found[:3])


def test_the_agents_folder_stays_small():
    # The shipped policies, their curves and the tables the docs cite: at most 500 kB.
    total = 0
    for folder, dirs, files in __import__("os").walk(ROOT / "agents"):
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        total += sum((Path(folder) / f).lstat().st_size for f in files)
    assert total <= 500_000, total
