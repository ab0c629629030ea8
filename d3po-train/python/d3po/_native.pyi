"""Type stubs of the extension module (Rust, PyO3). Use the public modules:
``d3po.metrics``, ``d3po.Policy``, ``d3po.train``/``d3po.evaluate``."""

from typing import Any, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "D3poError",
    "__version__",
    "MAX_MODEL_BYTES",
    "hypervolume_details",
    "expected_utility",
    "maximum_utility_loss",
    "sparsity_of",
    "igd",
    "pareto_indices",
    "weight_set",
    "Policy",
    "main",
    "run",
]

__version__: str
MAX_MODEL_BYTES: int

class D3poError(RuntimeError):
    """A d3po command failed (training, evaluation, a model file); the message is the CLI's."""

# metrics
def hypervolume_details(
    points: NDArray[np.float64],
    reference: NDArray[np.float64],
    method: str,
    samples: int,
    seed: int,
    work_budget: int,
    threads: int,
) -> dict[str, Any]: ...
def expected_utility(front: NDArray[np.float64], weights: NDArray[np.float64]) -> float: ...
def maximum_utility_loss(
    front: NDArray[np.float64], reference_front: NDArray[np.float64], weights: NDArray[np.float64]
) -> float: ...
def sparsity_of(front: NDArray[np.float64], form: str) -> float: ...
def igd(known_front: NDArray[np.float64], estimate: NDArray[np.float64]) -> float: ...
def pareto_indices(points: NDArray[np.float64]) -> NDArray[np.uint64]: ...
def weight_set(kind: str, dim: int, count: int, seed: int) -> NDArray[np.float64]: ...

# policies
@final
class Policy:
    @staticmethod
    def from_bytes(bytes: bytes) -> Policy: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def pref_dim(self) -> int: ...
    @property
    def action_len(self) -> int: ...
    @property
    def noise_len(self) -> int: ...
    @property
    def n_actions(self) -> int | None: ...
    def act_into(self, obs: NDArray[np.float32], omega: NDArray[np.float32], out: NDArray[np.float32]) -> None: ...
    def sample_into(
        self,
        obs: NDArray[np.float32],
        omega: NDArray[np.float32],
        noise: NDArray[np.float32],
        out: NDArray[np.float32],
    ) -> None: ...
    def parameters(self) -> dict[str, Any]: ...

# the command line
def main(argv: list[str]) -> int: ...
def run(argv: list[str]) -> None: ...
