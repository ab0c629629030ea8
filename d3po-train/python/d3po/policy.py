"""Trained policies: a ``.d3po`` model file evaluated by d3po-infer."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from d3po import _native

__all__ = ["Policy"]

#: Largest model file d3po-infer reads (its ``MAX_FILE_LEN``): checked
#: before reading, so a wrong path to a huge file fails at once.
MAX_MODEL_BYTES = _native.MAX_MODEL_BYTES


class Policy:
    """A preference-conditioned policy π(a | s, ω) from a model file
    (``model.d3po`` of a run, or any file ``d3po-train export`` wrote).

    ω is any non-negative vector with a positive sum; it is normalised to sum
    to one, as in the C library. Actions are computed in float32 by the same
    code as ``d3po_policy_act``: bit-identical to a controller's.
    """

    def __init__(self, native: _native.Policy, data: bytes | None = None) -> None:
        self._p = native
        # The model file's bytes, so that a policy pickles (multiprocessing,
        # Ray) and deep-copies as the file it came from.
        self._data = data

    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        if self._data is None:
            raise TypeError(
                "this Policy was built from a native policy without its file: "
                "load it with Policy.load or Policy.from_bytes to pickle it"
            )
        return (Policy.from_bytes, (self._data,))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Policy:
        """Reads and checks a model file."""
        path = Path(path)
        size = path.stat().st_size
        if size > MAX_MODEL_BYTES:
            raise _native.D3poError(f"{path}: {size} bytes is larger than any d3po model ({MAX_MODEL_BYTES} bytes at most)")
        data = path.read_bytes()
        try:
            return cls(_native.Policy.from_bytes(data), data)
        except _native.D3poError as e:
            raise _native.D3poError(f"{path}: {e}") from None

    @classmethod
    def from_bytes(cls, data: bytes) -> Policy:
        """Checks a model file's bytes (any alignment)."""
        data = bytes(data)
        return cls(_native.Policy.from_bytes(data), data)

    @property
    def obs_dim(self) -> int:
        """Observation dimension."""
        return self._p.obs_dim

    @property
    def pref_dim(self) -> int:
        """Number of objectives (the length of ω)."""
        return self._p.pref_dim

    @property
    def discrete(self) -> bool:
        """Whether actions are indices (else float vectors)."""
        return self._p.n_actions is not None

    @property
    def n_actions(self) -> int | None:
        """Number of actions of a discrete model, else None."""
        return self._p.n_actions

    @property
    def action_dim(self) -> int:
        """Components of a continuous action (1 for a discrete model)."""
        return self._p.action_len

    def __repr__(self) -> str:
        kind = f"{self.n_actions} discrete actions" if self.discrete else f"{self.action_dim}-d actions"
        return f"<d3po.Policy obs {self.obs_dim}, {self.pref_dim} objectives, {kind}>"

    # -- evaluation -------------------------------------------------------

    def _batch(self, obs: ArrayLike, omega: ArrayLike) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        o = np.ascontiguousarray(obs, dtype=np.float32)
        if o.ndim != 2 or o.shape[1] != self.obs_dim:
            raise ValueError(f"obs must have shape (N, {self.obs_dim}), not {o.shape}")
        w = np.ascontiguousarray(omega, dtype=np.float32)
        if w.ndim == 1:
            # One preference for every observation.
            w = np.ascontiguousarray(np.broadcast_to(w, (o.shape[0], w.shape[0])))
        if w.ndim != 2 or w.shape != (o.shape[0], self.pref_dim):
            raise ValueError(f"omega must have shape ({self.pref_dim},) or ({o.shape[0]}, {self.pref_dim}), not {w.shape}")
        return o, w

    def _single(self, obs: ArrayLike, omega: ArrayLike) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        o = np.asarray(obs, dtype=np.float32)
        if o.shape != (self.obs_dim,):
            raise ValueError(f"obs must have shape ({self.obs_dim},), not {o.shape}; act_batch takes many")
        w = np.asarray(omega, dtype=np.float32)
        if w.shape != (self.pref_dim,):
            raise ValueError(f"omega must have shape ({self.pref_dim},), not {w.shape}")
        return o[None, :], w[None, :]

    def _shape_out(self, out: NDArray[np.float32]) -> NDArray[Any]:
        return out[:, 0].astype(np.int64) if self.discrete else out

    def act_batch(self, obs: ArrayLike, omega: ArrayLike) -> NDArray[Any]:
        """Deterministic actions for ``obs`` ``(N, obs_dim)`` and ``omega``
        ``(N, pref_dim)`` (or one ``(pref_dim,)`` for all): ``(N, action_dim)``
        float32, or ``(N,)`` int64 indices for a discrete model. The Gaussian
        mean mapped into the action bounds as the model says (clip or tanh),
        or the argmax. The GIL is released."""
        o, w = self._batch(obs, omega)
        out = np.empty((o.shape[0], self._p.action_len), dtype=np.float32)
        self._p.act_into(o, w, out)
        return self._shape_out(out)

    def act(self, obs: ArrayLike, omega: ArrayLike) -> NDArray[np.float32] | int:
        """Deterministic action for one observation: a ``(action_dim,)``
        float32 array, or an ``int`` for a discrete model."""
        a = self.act_batch(*self._single(obs, omega))
        return int(a[0]) if self.discrete else a[0]

    def sample_batch(
        self, obs: ArrayLike, omega: ArrayLike, rng: np.random.Generator | int | None = None
    ) -> NDArray[Any]:
        """Stochastic actions: the Gaussian ``mean + exp(log_std)·z`` mapped
        into the bounds, or a draw from softmax(logits). The uniform noise
        comes from ``rng`` (a NumPy Generator, or a seed for one)."""
        o, w = self._batch(obs, omega)
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        noise = gen.random((o.shape[0], self._p.noise_len), dtype=np.float32)
        out = np.empty((o.shape[0], self._p.action_len), dtype=np.float32)
        self._p.sample_into(o, w, noise, out)
        return self._shape_out(out)

    def sample(
        self, obs: ArrayLike, omega: ArrayLike, rng: np.random.Generator | int | None = None
    ) -> NDArray[np.float32] | int:
        """One stochastic action (see :meth:`sample_batch`)."""
        a = self.sample_batch(*self._single(obs, omega), rng=rng)
        return int(a[0]) if self.discrete else a[0]

    def parameters(self) -> dict[str, Any]:
        """The model's parameters as NumPy arrays: ``obs_mean``, ``obs_var``,
        ``obs_clip``, ``obs_epsilon``, ``activation``, ``layers`` (a list of
        ``(weight (in, out), bias)``; the first layer reads
        ``[clip((obs − mean)/sqrt(var + ε), ±clip), ω/Σω]``) and, for
        continuous models, ``action_low``, ``action_high``, ``log_std``,
        ``squash``."""
        return self._p.parameters()

    def as_agent(self, gamma: float = 1.0) -> Any:
        """This policy as a morl-baselines-style agent (``eval(obs, w)`` and
        ``gamma``): see :class:`d3po.gym.PolicyAgent`."""
        from d3po.gym import PolicyAgent

        return PolicyAgent(self, gamma=gamma)
