"""The torchrl trainer's pieces: staggered starts, the observation normaliser the saved policy
carries, the learning-rate schedule (the training run itself is in test_agents.py)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torchrl")

import gymnasium as gym  # noqa: E402
import torch  # noqa: E402

import vbs_gym  # noqa: E402,F401
from vbs_gym.tools import train_torchrl as trl  # noqa: E402


def _vec(n, horizon):
    return gym.make_vec("VBSHover-v1", num_envs=n, autoreset_mode="SameStep", max_episode_steps=horizon)


def test_staggered_start_puts_each_env_its_own_number_of_steps_into_an_episode():
    """Env i truncates after horizon - k_i further steps, k_i drawn from the wrapper's seeded
    generator: the episodes of one batch no longer run in lockstep."""
    n, horizon, seed = 12, 30, 5
    env = trl.StaggeredStart(_vec(n, horizon), horizon, seed=seed)
    k = np.random.default_rng(seed).integers(0, horizon, size=n)
    assert len(set(k.tolist())) > 1
    obs, _ = env.reset(seed=1)
    assert obs.shape == (n, env.single_observation_space.shape[0])
    first_end = np.full(n, -1)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for step in range(1, horizon + 1):
        _, _, terminated, truncated, _ = env.step(zero)
        assert not terminated.any()
        ended = truncated & (first_end < 0)
        first_end[ended] = step
    np.testing.assert_array_equal(first_end, horizon - k)
    env.close()


def test_staggered_start_passes_partial_resets_through():
    n, horizon = 6, 20
    env = trl.StaggeredStart(_vec(n, horizon), horizon, seed=0)
    env.reset(seed=0)
    mask = np.zeros(n, dtype=bool)
    mask[2] = True
    obs, _ = env.reset(options={"reset_mask": mask})
    assert obs.shape[0] == n
    # A partial reset is one reset, not a new warm-up: one step later only env 2 is 1 step in.
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    k = np.random.default_rng(0).integers(0, horizon, size=n)
    ends = {}
    for step in range(1, horizon + 1):
        _, _, _, truncated, _ = env.step(zero)
        for i in np.flatnonzero(truncated):
            ends.setdefault(int(i), step)
    assert ends[2] == horizon
    for i in range(n):
        if i != 2:
            assert ends[i] == horizon - k[i]
    env.close()


def test_normalised_actor_takes_the_raw_observation():
    """The saved module computes actor(clip((x - loc) / scale, +-10)) from raw x."""
    torch.manual_seed(0)
    env = trl.make_env(8, {"max_episode_steps": 40}, 0.01, seed=0, normalize_obs=True, stagger=True)
    env.rollout(30, break_when_any_done=False)
    loc, scale = trl.observation_norm(env)
    assert torch.all(scale > 0) and loc.shape == scale.shape == (14,)
    actor_net, _, _ = trl.make_modules(env, [16, 16])
    raw = torch.randn(64, 14) * 5
    want = actor_net(((raw - loc) / scale).clamp(-trl.OBS_CLIP, trl.OBS_CLIP))
    got = trl.normalised_actor(actor_net, loc, scale)(raw)
    for w, g in zip(want, got):
        torch.testing.assert_close(g, w, rtol=1e-5, atol=1e-5)
    # Training goes on without the saved copy following it.
    frozen = trl.normalised_actor(actor_net, loc, scale)
    with torch.no_grad():
        next(actor_net.parameters()).add_(1.0)
    torch.testing.assert_close(frozen(raw)[0], got[0])
    env.close()


def _normalise(norm, x):
    from tensordict import TensorDict

    td = TensorDict({"observation": x}, batch_size=[x.shape[0]])
    return norm._step(td.clone(), td.clone())["observation"]


def test_the_normaliser_is_torchrls_where_the_variance_is_positive():
    """StableVecNorm changes nothing, to the bit, on data whose variance stays positive."""
    from torchrl.envs import VecNormV2

    g = torch.Generator().manual_seed(0)
    plain = VecNormV2(in_keys=["observation"], reduce_batch_dims=True)
    stable = trl.StableVecNorm(in_keys=["observation"], reduce_batch_dims=True)
    for _ in range(50):
        x = torch.randn(64, 14, generator=g) * torch.linspace(0.01, 10.0, 14) + 3.0
        assert torch.equal(_normalise(stable, x), _normalise(plain, x))
    assert torch.equal(stable.to_observation_norm().scale, plain.to_observation_norm().scale)


def test_the_normaliser_survives_a_cancelled_variance():
    """An entry at -1 in every environment: E[x^2] - E[x]^2 cancels, and one ulp below zero
    (what float32 rounding left in a real run, seed 5) must give a finite scale of at least
    eps, not NaN."""
    stable = trl.StableVecNorm(in_keys=["observation"], reduce_batch_dims=True)
    x = torch.full((64, 2), -1.0)
    x[:, 1] = torch.linspace(-1.0, 1.0, 64)
    _normalise(stable, x)
    loc = torch.tensor(-0.99999, dtype=torch.float32)
    stable._loc["observation"][0] = loc
    stable._var["observation"][0] = torch.nextafter(loc * loc, torch.tensor(0.0))  # E[x^2] < E[x]^2
    y = _normalise(stable, torch.full((64, 2), -1.0))
    assert torch.isfinite(y).all()
    assert torch.all(stable._var["observation"] >= stable._loc["observation"].pow(2))
    scale = stable.to_observation_norm().scale
    assert torch.isfinite(scale).all() and scale[0] >= stable.eps


def test_decay_one_averages_every_frame_seen():
    """``normalize_obs_decay`` 1.0 gives the mean and variance over every frame seen (SB3's
    VecNormalize), where torchrl's default 0.9999 per frame follows the last ~10 k frames."""
    g = torch.Generator().manual_seed(1)
    # 400 batches of 64 frames (25.6 k frames) whose mean drifts from 0 to 40.
    batches = [torch.randn(64, 14, generator=g) * 2.0 + 0.1 * k for k in range(400)]
    whole = trl.StableVecNorm(in_keys=["observation"], decay=1.0, reduce_batch_dims=True)
    moving = trl.StableVecNorm(in_keys=["observation"], reduce_batch_dims=True)
    for x in batches:
        _normalise(whole, x)
        _normalise(moving, x)
    seen = torch.cat(batches).double()
    norm = whole.to_observation_norm()
    torch.testing.assert_close(norm.loc.double(), seen.mean(0), rtol=1e-4, atol=1e-4)
    torch.testing.assert_close(norm.scale.double(), seen.std(0, correction=0), rtol=1e-3, atol=1e-3)
    # The moving average follows the last ~10 k frames, well above the whole run's mean of 20.
    assert torch.all(moving.to_observation_norm().loc.double() - seen.mean(0) > 5.0)


@pytest.mark.parametrize("decay", [0.0, -0.5, 1.5, float("nan")])
def test_normaliser_decay_out_of_range_is_refused(decay):
    with pytest.raises(ValueError, match="normalize_obs_decay"):
        trl.make_env(2, {"max_episode_steps": 40}, 1.0, seed=0, normalize_obs=True, normalize_obs_decay=decay)


def test_no_normaliser_means_the_actor_itself():
    env = trl.make_env(4, {"max_episode_steps": 40}, 1.0, seed=0)
    assert trl.observation_norm(env) is None
    actor_net, _, _ = trl.make_modules(env, [8])
    assert trl.raw_observation_actor(actor_net, env) is actor_net
    env.close()


@pytest.mark.parametrize("value,want", [(3e-4, (3e-4, False)), ("1e-3", (1e-3, False)),
                                        ("lin_3e-4", (3e-4, True))])
def test_learning_rate_spec(value, want):
    assert trl._learning_rate(value) == want


def test_sb3_style_actor_starts_near_zero_with_the_given_scale():
    """log_std_init: one scale per action entry, exp(log_std_init), whatever the observation;
    ortho_init: the untrained mean is near 0 (SB3's 0.01 output gain) and biases are zero."""
    torch.manual_seed(0)
    env = trl.make_env(4, {"max_episode_steps": 40}, 1.0, seed=0)
    actor_net, _, critic = trl.make_modules(env, [32, 32], log_std_init=-1.0, ortho_init=True)
    obs = torch.randn(256, 14)
    loc, scale = actor_net(obs)
    torch.testing.assert_close(scale, torch.full_like(scale, float(np.exp(-1.0))))
    assert loc.abs().max() < 0.1
    default_net, _, _ = trl.make_modules(env, [32, 32])
    d_loc, d_scale = default_net(obs)
    assert d_loc.abs().max() > 0.1  # PyTorch's default init: the mean moves with the observation
    assert d_scale.std() > 0  # and the scale is state-dependent
    linears = [m for m in critic.modules() if isinstance(m, torch.nn.Linear)]
    assert all(float(m.bias.abs().max()) == 0.0 for m in linears)
    w = linears[0].weight.detach()
    torch.testing.assert_close(w.T @ w, 2.0 * torch.eye(w.shape[1]), atol=1e-4, rtol=1e-4)  # orthogonal, gain sqrt 2
    env.close()


def test_final_observation_info_passes_only_what_training_reads(monkeypatch):
    """The trainer's envs hand torchrl only ``final_obs`` and its mask (torchrl's info reader
    converts every entry at every step); what torchrl builds from them is unchanged: the same
    observations, true final observations at the episodes' ends, rewards and flags."""
    n, horizon = 6, 7
    env = trl.FinalObservationInfo(_vec(n, horizon))
    _, info = env.reset(seed=3)
    assert set(info) <= set(trl.FinalObservationInfo.KEYS)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(horizon):
        *_, info = env.step(zero)
    assert set(info) == set(trl.FinalObservationInfo.KEYS)  # the step where every episode ended
    env.close()

    def rollout():
        torch.manual_seed(0)
        e = trl.make_env(n, {"max_episode_steps": horizon}, 0.01, seed=2, normalize_obs=True)
        td = e.rollout(3 * horizon, break_when_any_done=False)
        e.close()
        return td

    filtered = rollout()
    monkeypatch.setattr(trl, "FinalObservationInfo", lambda e: e)  # the full info, as before
    full = rollout()
    assert ("next", "depth") in full.keys(True) and ("next", "depth") not in filtered.keys(True)
    for key in [("observation",), ("next", "observation"), ("next", "reward"), ("next", "done"),
                ("next", "truncated"), ("action",)]:
        torch.testing.assert_close(filtered[key], full[key], rtol=0, atol=0)
    assert bool(filtered["next", "truncated"].any())  # episodes did end inside the rollout


def test_sb3_gaussian_samples_unclipped_and_the_env_clips_them():
    """action_distribution "normal" (SB3's PPO): the rollout keeps the raw Gaussian sample and
    its log-probability, the environment acts on the sample clipped to [-1, 1] (the command in
    effect, observation entries 11-12, never leaves it), and the TanhNormal never leaves [-1, 1]."""
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    torch.manual_seed(0)
    env = trl.make_env(4, {"action_mode": "heave_trim", "max_episode_steps": 40}, 1.0, seed=0)
    for name, escapes in (("normal", True), ("tanh_normal", False)):
        _, actor, _ = trl.make_modules(env, [16, 16], log_std_init=1.0, ortho_init=True, action_distribution=name)
        with set_exploration_type(ExplorationType.RANDOM):
            td = env.rollout(30, actor, break_when_any_done=False)
        action = td["action"]
        assert bool((action.abs() > 1.0).any()) == escapes, name
        if name == "normal":  # (the TanhNormal's, recomputed from a saturated sample, is not exact)
            torch.testing.assert_close(actor.get_dist(td).log_prob(action), td["action_log_prob"])
        command = td["next", "observation"][..., 11:13]
        torch.testing.assert_close(command, action.clamp(-1.0, 1.0))
    env.close()


def test_deterministic_action_is_the_distributions_own():
    """tanh(loc) for the TanhNormal, clip(loc, -1, 1) for SB3's Gaussian."""
    from tensordict import TensorDict

    loc = torch.tensor([[-3.0, -0.5], [0.2, 2.5]])

    class LocScale(torch.nn.Module):
        def forward(self, x):
            return x, torch.ones_like(x)

    td = lambda: TensorDict({"observation": loc.clone()}, batch_size=[2])  # noqa: E731
    torch.testing.assert_close(trl.deterministic_policy(LocScale(), "normal")(td())["action"], loc.clamp(-1, 1))
    torch.testing.assert_close(trl.deterministic_policy(LocScale(), "tanh_normal")(td())["action"], loc.tanh())
    torch.testing.assert_close(trl.deterministic_policy(LocScale())(td())["action"], loc.tanh())


def test_unknown_action_distribution_is_refused():
    env = trl.make_env(2, {"max_episode_steps": 40}, 1.0, seed=0)
    with pytest.raises(ValueError, match="action_distribution"):
        trl.make_modules(env, [8], action_distribution="beta")
    env.close()


def test_minibatch_advantage_normalization_standardises_each_minibatch():
    """advantage_normalization "minibatch" (SB3's PPO): GAE leaves the advantages as they are and
    the loss standardises those of the minibatch it is given, so an affine change of them leaves
    the loss unchanged; "batch" (the default) standardises in GAE, over the whole collection, and
    the loss takes the advantages as given."""
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    torch.manual_seed(0)
    env = trl.make_env(4, {"action_mode": "heave_trim", "max_episode_steps": 40}, 0.01, seed=0)
    _, actor, critic = trl.make_modules(env, [16, 16], log_std_init=-1.0, ortho_init=True, action_distribution="normal")
    with set_exploration_type(ExplorationType.RANDOM), torch.no_grad():  # as the collector does
        data = env.rollout(30, actor, break_when_any_done=False)
    env.close()
    hp = {"gamma": 0.99, "gae_lambda": 0.95, "critic_loss": "l2"}
    objective = {}
    for name in ("batch", "minibatch"):
        gae, loss = trl.make_loss(actor, critic, {**hp, "advantage_normalization": name})
        td = data.clone()
        with torch.no_grad():
            gae(td)
        adv = td["advantage"]
        if name == "batch":
            assert abs(float(adv.mean())) < 1e-5 and abs(float(adv.std()) - 1.0) < 1e-3
        else:
            assert abs(float(adv.std()) - 1.0) > 1e-2  # not standardised by GAE
        batch = td.reshape(-1)[:64]
        scaled = batch.clone()
        scaled["advantage"] = 7.0 * batch["advantage"] + 3.0
        with torch.no_grad():
            objective[name] = (float(loss(batch)["loss_objective"]), float(loss(scaled)["loss_objective"]))
    plain, affine = objective["minibatch"]
    assert plain == pytest.approx(affine, rel=1e-5, abs=1e-7)
    plain, affine = objective["batch"]
    assert abs(plain - affine) > 1e-3


@pytest.mark.parametrize("key,value,match", [
    ("advantage_normalization", "episode", "advantage_normalization"),
    ("adam_eps", 0.0, "adam_eps"),
    ("adam_eps", -1e-5, "adam_eps"),
])
def test_bad_trainer_keys_are_refused_before_anything_is_written(tmp_path, key, value, match):
    import yaml

    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump({"VBSHover-v1": {"n_envs": 2, "gamma": 0.99, "gae_lambda": 0.95, key: value}}))
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=match):
        trl.train(str(cfg), timesteps=64, out=str(out))
    assert not out.exists()
