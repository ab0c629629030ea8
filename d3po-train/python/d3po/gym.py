"""d3po policies in MO-Gymnasium / morl-baselines evaluation loops.

morl-baselines' ``eval_mo(agent, env, w)`` and ``policy_evaluation_mo(agent,
env, w, rep=…)`` need an agent with ``eval(obs, w)`` (the action for an
observation under preference ``w``) and ``gamma``; :class:`PolicyAgent` is
one, so no glue is needed::

    import mo_gymnasium as mo_gym
    from morl_baselines.common.evaluation import policy_evaluation_mo
    agent = d3po.Policy.load("runs/dst/model.d3po").as_agent(gamma=0.99)
    policy_evaluation_mo(agent, mo_gym.make("deep-sea-treasure-v0"), w=np.array([0.5, 0.5]), rep=5)

:func:`episode_returns` is the same loop without morl-baselines.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from d3po.policy import Policy

__all__ = ["PolicyAgent", "episode_returns"]


class PolicyAgent:
    """A :class:`d3po.Policy` with morl-baselines' agent interface.

    ``eval(obs, w)`` returns the deterministic action (an ``int`` for a
    discrete model, a float32 array otherwise) or, with
    ``deterministic=False``, a sample drawn with ``rng``. Observations of any
    numeric dtype are converted to float32 (MO-Gymnasium's deep-sea-treasure
    gives int32 coordinates).
    """

    def __init__(
        self,
        policy: Policy,
        gamma: float = 1.0,
        *,
        deterministic: bool = True,
        rng: np.random.Generator | int | None = None,
    ) -> None:
        self.policy = policy
        self.gamma = float(gamma)
        self.deterministic = deterministic
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)

    def eval(self, obs: ArrayLike, w: ArrayLike) -> Any:
        o = np.asarray(obs, dtype=np.float32).reshape(-1)
        if self.deterministic:
            return self.policy.act(o, w)
        return self.policy.sample(o, w, rng=self.rng)

    def __call__(self, obs: ArrayLike, w: ArrayLike) -> Any:
        return self.eval(obs, w)


def episode_returns(
    agent: PolicyAgent, env: Any, w: ArrayLike, *, seed: int | None = None, max_steps: int | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One episode of ``env`` (an MO-Gymnasium env: vector rewards) under
    preference ``w``: ``(vector return, discounted vector return)`` with
    ``agent.gamma``, the quantities of morl-baselines' ``eval_mo``."""
    obs, _ = env.reset(seed=seed)
    w = np.asarray(w, dtype=np.float64)
    ret = np.zeros_like(w)
    disc = np.zeros_like(w)
    discount, steps, done = 1.0, 0, False
    while not done:
        obs, r, terminated, truncated, _ = env.step(agent.eval(obs, w))
        r = np.asarray(r, dtype=np.float64)
        ret += r
        disc += discount * r
        discount *= agent.gamma
        steps += 1
        done = terminated or truncated or (max_steps is not None and steps >= max_steps)
    return ret, disc
