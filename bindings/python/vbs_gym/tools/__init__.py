"""The command-line tools that stand beside the environment library (``vbs-gym COMMAND``).

Each tool is a module with ``HELP`` (its one-line description), ``add_arguments(parser)`` and
``run(args) -> exit code``; :mod:`vbs_gym.cli` imports each one and dispatches to it. The
scripts in ``agents/`` call :func:`vbs_gym.cli.main` (the RLlib trainer, which runs in a venv
of its own, has its own ``main``).

- :mod:`.eval`: ``vbs-gym eval``, policies on the scenario suite (:func:`vbs_gym.evaluate`);
- :mod:`.selection`: ``vbs-gym select``, the fixed rule that picks the policy to ship among seeds;
- :mod:`.reproduce`: ``vbs-gym reproduce``, the paper's experiments into ``docs/reproduction/``;
- :mod:`.bench`: ``vbs-gym bench``, env-steps/s of every stepper, against the plant written in
  NumPy (the repository's ``benchmarks/numpy_plant.py``, outside the wheel);
- :mod:`.soak`: ``vbs-gym soak``, a long randomised run that must stay clean;
- :mod:`.train`: ``vbs-gym train``, Stable-Baselines3 PPO / SAC with the hyperparameter files
  of ``configs/`` (package data), and the torchrl backend;
- :mod:`.train_torchrl`: PPO with torchrl (``vbs-gym train --backend torchrl``);
- :mod:`.train_rllib`: PPO with Ray RLlib (``python -m vbs_gym.tools.train_rllib``, in a venv
  of its own: Ray pins another Gymnasium);
- :mod:`.trainer_common`: what the trainers share (count checks, a policy's recorded
  keywords, the staggered start);
- :mod:`.checkpoints`: what ``vbs-gym train --resume`` continues from;
- :mod:`.bench_train`: ``vbs-gym bench-train``, training throughput per backend;
- :mod:`.config_files`: the training configs (find one by name, list them, read one);
- :mod:`.selftest`: ``vbs-gym selftest``, an installation's check in seconds.

The library (everything in :mod:`vbs_gym` outside this package and the ``cli`` dispatcher)
imports no tool. Tools import the heavy dependencies (torch, Stable-Baselines3, matplotlib)
where they run, so that ``vbs-gym --help`` stays fast.
"""
