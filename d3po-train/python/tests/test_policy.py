"""d3po.Policy against a NumPy implementation of the network (from the
model's own parameters), and against the Rust evaluator through
MO-Gymnasium's deep-sea-treasure."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import d3po
from d3po.gym import PolicyAgent, episode_returns


def numpy_forward(params: dict, obs: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """The network output (Gaussian mean, or logits) in float64, from the
    model file's layout: normalised and clipped obs, then ω / Σω."""
    x = (obs - params["obs_mean"]) / np.sqrt(params["obs_var"] + params["obs_epsilon"])
    x = np.clip(x, -params["obs_clip"], params["obs_clip"])
    h = np.concatenate([x, omega / omega.sum(axis=1, keepdims=True)], axis=1)
    act = np.tanh if params["activation"] == "tanh" else (lambda v: np.maximum(v, 0.0))
    layers = params["layers"]
    for k, (w, b) in enumerate(layers):
        h = h @ w.astype(np.float64) + b
        if k < len(layers) - 1:
            h = act(h)
    return h


def numpy_act(params: dict, obs: np.ndarray, omega: np.ndarray) -> np.ndarray:
    mean = numpy_forward(params, obs, omega)
    if "squash" not in params:
        return mean.argmax(axis=1)
    low, high = params["action_low"], params["action_high"]
    return {
        "clip": lambda m: np.clip(m, low, high),
        "tanh": lambda m: low + (np.tanh(m) + 1) / 2 * (high - low),
        "identity": lambda m: m,
    }[params["squash"]](mean)


def test_continuous_actions_equal_numpy(example_model: Path) -> None:
    policy = d3po.Policy.load(example_model)
    assert (policy.obs_dim, policy.pref_dim, policy.action_dim, policy.discrete) == (29, 9, 23, False)
    rng = np.random.default_rng(0)
    obs = rng.normal(0, 2, (256, 29)).astype(np.float32)
    omega = rng.random((256, 9)).astype(np.float32)
    ours = policy.act_batch(obs, omega)
    assert ours.shape == (256, 23) and ours.dtype == np.float32
    ref = numpy_act(policy.parameters(), obs.astype(np.float64), omega.astype(np.float64))
    # float32 arithmetic and the fast tanh (≤ ~1e-6 relative) against float64.
    np.testing.assert_allclose(ours, ref, rtol=2e-4, atol=2e-5)
    # One at a time gives the very same bits as the batch.
    for i in (0, 17, 255):
        np.testing.assert_array_equal(policy.act(obs[i], omega[i]), ours[i])
    # One ω for all rows equals that ω repeated; ω is normalised (×4 is
    # exact in float32, so the normalised ω is the same to the bit).
    np.testing.assert_array_equal(policy.act_batch(obs, omega[3]), policy.act_batch(obs, np.tile(omega[3], (256, 1))))
    np.testing.assert_array_equal(policy.act(obs[0], 4 * omega[0]), policy.act(obs[0], omega[0]))


def test_samples_are_the_models_clipped_gaussian(example_model: Path) -> None:
    """``sample`` draws clip(mean + exp(log_std)·z, low, high), z ~ N(0, 1):
    its empirical CDF at points inside the bounds is the Gaussian's, and
    the mass at each bound is the Gaussian's tail beyond it."""
    policy = d3po.Policy.load(example_model)
    params = policy.parameters()
    assert params["squash"] == "clip"
    n = 40_000
    obs = np.full((n, 29), 0.3, dtype=np.float32)
    omega = np.full(9, 1.0, dtype=np.float32)
    a = policy.sample_batch(obs, omega, rng=42).astype(np.float64)
    mu = policy.act(obs[0], omega).astype(np.float64)  # the mean itself where it is inside the bounds
    sigma = np.exp(params["log_std"].astype(np.float64))
    low, high = params["action_low"].astype(np.float64), params["action_high"].astype(np.float64)
    keep = (low < mu) & (mu < high)
    assert keep.sum() >= 15
    a, mu, sigma, low, high = a[:, keep], mu[keep], sigma[keep], low[keep], high[keep]
    cdf = np.vectorize(lambda t: 0.5 * (1 + math.erf(t / math.sqrt(2))))
    tol = 5 * math.sqrt(0.25 / n)  # 5 binomial standard errors
    for t in (mu - 0.5 * sigma, mu, mu + 0.5 * sigma):
        inside = (low < t) & (t < high)
        empirical = (a <= t).mean(axis=0)
        assert np.all(np.abs(empirical - cdf((t - mu) / sigma))[inside] < tol)
    np.testing.assert_allclose((a == low).mean(axis=0), cdf((low - mu) / sigma), atol=tol)
    np.testing.assert_allclose((a == high).mean(axis=0), 1 - cdf((high - mu) / sigma), atol=tol)
    # Seeded: reproducible, and another seed differs.
    first = policy.sample_batch(obs[:8], omega, rng=42)
    np.testing.assert_array_equal(first[:, keep], a[:8].astype(np.float32))
    assert not np.array_equal(policy.sample_batch(obs[:8], omega, rng=43), first)


def test_bad_inputs_raise_clear_errors(example_model: Path, tmp_path: Path) -> None:
    policy = d3po.Policy.load(example_model)
    with pytest.raises(ValueError, match=r"obs must have shape \(29,\)"):
        policy.act(np.zeros(28), np.ones(9))
    with pytest.raises(ValueError, match="omega"):
        policy.act_batch(np.zeros((2, 29)), np.ones((3, 9)))
    with pytest.raises(ValueError, match="row 1"):
        policy.act_batch(np.zeros((2, 29)), np.array([np.ones(9), -np.ones(9)]))
    with pytest.raises(ValueError, match="row 0"):
        policy.act_batch(np.full((1, 29), np.nan), np.ones(9))
    bad = tmp_path / "bad.d3po"
    bad.write_bytes(example_model.read_bytes()[:-7])
    with pytest.raises(d3po.D3poError, match="bad.d3po"):
        d3po.Policy.load(bad)
    with pytest.raises(FileNotFoundError):
        d3po.Policy.load(tmp_path / "missing.d3po")


def test_a_policy_pickles_and_copies_as_its_file(example_model: Path) -> None:
    import copy
    import pickle

    policy = d3po.Policy.load(example_model)
    obs, omega = np.linspace(-1, 1, 29), np.arange(1.0, 10.0)
    for other in (pickle.loads(pickle.dumps(policy)), copy.deepcopy(policy), copy.copy(policy)):
        assert other is not policy
        assert np.array_equal(other.act(obs, omega), policy.act(obs, omega))
        assert other.parameters().keys() == policy.parameters().keys()


def test_discrete_policy_reproduces_the_rust_evaluation_in_mo_gymnasium(dst_run: dict) -> None:
    """The Rust evaluator (trainer's env, d3po-infer actor) and this package's
    Policy stepping MO-Gymnasium's Python deep-sea-treasure agree on every
    preference's discounted return: same actions, same env."""
    mo_gym = pytest.importorskip("mo_gymnasium", reason="the bridge's packages are in the test requirements")
    model = Path(dst_run["run_dir"]) / "model.d3po"
    policy = d3po.Policy.load(model)
    assert policy.discrete and policy.n_actions == 4
    report = d3po.evaluate(model, protocol="paper", prefs=20, episodes=1)
    agent = PolicyAgent(policy, gamma=report["gamma"])
    env = mo_gym.make("deep-sea-treasure-v0")
    for omega, expected in zip(report["preferences"], report["returns"]):
        _, discounted = episode_returns(agent, env, omega, seed=0)
        np.testing.assert_allclose(discounted, expected, rtol=1e-6)
    # The numpy network picks the same actions as Policy on DST's grid.
    grid = np.array([[r, c] for r in range(11) for c in range(11)], dtype=np.float32)
    omega = np.array(report["preferences"], dtype=np.float32)[np.arange(len(grid)) % len(report["preferences"])]
    np.testing.assert_array_equal(
        policy.act_batch(grid, omega), numpy_act(policy.parameters(), grid.astype(np.float64), omega.astype(np.float64))
    )
