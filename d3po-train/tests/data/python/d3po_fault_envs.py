"""A small multi-objective env that misbehaves on request, for the bridge's
fault tests (d3po-train/tests/gym_cli.rs): `gym:d3po_fault_envs:D3poFault-v0`
with PYTHONPATH pointing here.

Two objectives, a 2-d observation, two actions; an episode is 10 steps. After
`after` steps of one env instance, `step` does what `fault` says:
  "none"  nothing (a healthy env),
  "raise" raises RuntimeError("injected fault ..."),
  "hang"  sleeps forever inside `step`,
  "spin"  loops forever in Python (holds the GIL between switches),
  "exit"  ends the process at once (os._exit), as a crash in C code would.
`reward_scale` multiplies the rewards (finite, but 1e200 overflows any
running variance). With `child_pid_file`, the env's first reset also starts a long-running
child process (as envs that drive an external simulator do) and appends its
pid to that file, so a test can check it does not outlive the run.
"""

import os
import subprocess
import time

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class FaultEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, fault="none", after=0, child_pid_file=None, reward_scale=1.0):
        if fault not in ("none", "raise", "hang", "spin", "exit"):
            raise ValueError(f"unknown fault {fault!r}")
        self.fault, self.after = fault, int(after)
        self.reward_scale = float(reward_scale)
        self.observation_space = spaces.Box(0.0, 10.0, shape=(2,), dtype=np.float64)
        self.action_space = spaces.Discrete(2)
        self.reward_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self.steps_taken = 0
        self.t = 0
        self.child_pid_file, self.child = child_pid_file, None

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        if self.child_pid_file and self.child is None:
            self.child = subprocess.Popen(["sleep", "600"])
            with open(self.child_pid_file, "a") as f:
                f.write(f"{self.child.pid}\n")
        self.t = 0
        return np.array([0.0, self.np_random.uniform()]), {}

    def step(self, action):
        self.steps_taken += 1
        if self.fault != "none" and self.steps_taken > self.after:
            self.misbehave()
        self.t += 1
        reward = np.array([1.0, -1.0]) if action == 1 else np.array([-1.0, 1.0])
        reward = reward * self.reward_scale
        obs = np.array([float(self.t), self.np_random.uniform()])
        return obs, reward, self.t >= 10, False, {}

    def misbehave(self):
        if self.fault == "raise":
            raise RuntimeError(f"injected fault after {self.after} steps")
        if self.fault == "hang":
            while True:
                time.sleep(3600)
        if self.fault == "spin":
            while True:
                pass
        if self.fault == "exit":
            os._exit(7)


gym.register(id="D3poFault-v0", entry_point=FaultEnv, max_episode_steps=10)
