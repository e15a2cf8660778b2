"""A training run that can be stopped and resumed: ``vbs-gym train --resume OUT``.

A run of :func:`vbs_gym.tools.train.train` writes, beside its outputs:

- ``OUT/run_args.json`` at its start: what it was asked (algorithm, backend, config, the total
  steps, seed, overrides), so that ``--resume OUT`` needs nothing else;
- ``OUT/checkpoints/latest/`` every ``resume_freq`` environment steps (the config's
  ``checkpoint_freq``, else its ``eval_freq``, else 1 M), and when the run is interrupted
  (Ctrl-C): ``model.zip`` (the policy, the optimiser's state and the step counter),
  ``vecnormalize.pkl`` (the observation and return statistics), ``replay_buffer.pkl`` (SAC and
  the other off-policy learners) and ``state.json`` (the step count, and the evaluation
  callback's best score and next evaluation).

The checkpoint is written to ``latest.tmp/`` and then put in place of ``latest/`` by renames,
so a run killed while writing, or a full disk, leaves the previous checkpoint whole.
``--resume OUT`` builds the run again from ``run_args.json``, loads the checkpoint, cuts the
curve (``eval.jsonl``) back to its step count and trains the remaining steps. The environments
start fresh episodes at the resume (their random streams continue from the run's seed and the
step count), so a resumed run is not bit-identical to one that was never stopped.
"""

from __future__ import annotations

import json
import os
import shutil
from typing import Any

from .._core import OptionError

ARGS_FILE = "run_args.json"
#: The latest checkpoint's folder, under OUT.
LATEST = os.path.join("checkpoints", "latest")
#: Steps between checkpoints when the config names neither checkpoint_freq nor eval_freq.
DEFAULT_RESUME_FREQ = 1_000_000


def save_model(model: Any, path: str) -> None:
    """``model.save`` keeping ``vbs_env_kwargs`` (the environment keywords the policy depends
    on) and ``vbs_vecnormalize`` (whether it acts on normalised observations) in the zip's data."""
    extra = [k for k in ("vbs_env_kwargs", "vbs_vecnormalize") if hasattr(model, k)]
    model.save(path, include=extra or None)


def write_args(out: str, args: dict[str, Any]) -> None:
    with open(os.path.join(out, ARGS_FILE), "w", encoding="utf-8") as f:
        json.dump(args, f, indent=2)
        f.write("\n")


def read_args(out: str) -> dict[str, Any]:
    """The arguments of the run in ``out``; OptionError when it is not a resumable run."""
    path = os.path.join(out, ARGS_FILE)
    if not os.path.isfile(path):
        raise OptionError(f"--resume {out}: no {ARGS_FILE} there (not the output folder of a vbs-gym train run)")
    with open(path, encoding="utf-8") as f:
        args = json.load(f)
    if not os.path.isfile(os.path.join(out, LATEST, "model.zip")):
        raise OptionError(f"--resume {out}: the run left no checkpoint ({LATEST}/ is missing); start it again")
    return args


def save(out: str, model: Any, env: Any, state: dict[str, Any]) -> None:
    """Write the checkpoint of ``model`` (and of the VecNormalize ``env``, if it is one)."""
    final = os.path.join(out, LATEST)
    tmp, old = final + ".tmp", final + ".old"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    save_model(model, os.path.join(tmp, "model.zip"))
    if hasattr(env, "obs_rms"):
        env.save(os.path.join(tmp, "vecnormalize.pkl"))
    if getattr(model, "replay_buffer", None) is not None:
        model.save_replay_buffer(os.path.join(tmp, "replay_buffer.pkl"))
    with open(os.path.join(tmp, "state.json"), "w", encoding="utf-8") as f:
        json.dump({**state, "timesteps": int(model.num_timesteps)}, f)
    # latest -> latest.old, latest.tmp -> latest: a crash between the renames leaves latest.old,
    # which load() takes.
    shutil.rmtree(old, ignore_errors=True)
    if os.path.isdir(final):
        os.rename(final, old)
    os.rename(tmp, final)
    shutil.rmtree(old, ignore_errors=True)


def folder(out: str) -> str:
    """The latest whole checkpoint's folder (``latest/``, or ``latest.old/`` after a crash
    between the two renames of :func:`save`)."""
    final = os.path.join(out, LATEST)
    return final if os.path.isfile(os.path.join(final, "state.json")) else final + ".old"


def state(out: str) -> dict[str, Any]:
    with open(os.path.join(folder(out), "state.json"), encoding="utf-8") as f:
        return json.load(f)


def trim_curve(out: str, timesteps: int) -> list[dict[str, Any]]:
    """Drop the curve's lines after ``timesteps`` (the evaluations the resumed run does again);
    the kept lines."""
    path = os.path.join(out, "eval.jsonl")
    if not os.path.isfile(path):
        return []
    with open(path, encoding="utf-8") as f:
        lines = [json.loads(s) for s in f if s.strip()]
    kept = [line for line in lines if int(line["timesteps"]) <= timesteps]
    with open(path, "w", encoding="utf-8") as f:
        f.writelines(json.dumps(line) + "\n" for line in kept)
    return kept


def make_callback(out: str, freq: int, env: Any, eval_callback: Any = None):
    """The SB3 callback that writes the checkpoint every ``freq`` environment steps."""
    from stable_baselines3.common.callbacks import BaseCallback

    class ResumeCheckpoint(BaseCallback):
        def __init__(self):
            super().__init__(0)
            self.next_at = None

        def _on_training_start(self) -> None:
            self.next_at = (self.num_timesteps // freq + 1) * freq

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_at:
                self.next_at += freq
                self.write()
            return True

        def write(self) -> None:
            extra = {}
            if eval_callback is not None:
                extra = {"best_score": eval_callback.best, "next_eval_at": eval_callback.next_at}
            save(out, self.model, env, extra)

    return ResumeCheckpoint()
