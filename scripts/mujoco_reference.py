#!/usr/bin/env python3
"""Records the Python MuJoCo envs as fixtures for the native ones.

Runs MO-Gymnasium 1.3.2's `mo-hopper-v5`, `mo-hopper-2obj-v5`, `mo-ant-v5`,
`mo-ant-2obj-v5`, `mo-humanoid-v5` and `mo-swimmer-v5` (Gymnasium 1.4.0,
MuJoCo 3.17.0: the venv of scripts/setup-mujoco.sh, whose libmujoco.so.3.17.0 is
the library the native envs link) and writes, in d3po-train/tests/data/mujoco/,
    hopper_random.csv   default options; 1,000 random actions, the episode
                        restarting from a fresh reset after each termination
    hopper_options.csv  terminate_when_unhealthy=False, ctrl_cost_weight=0.002,
                        healthy_reward=0.5, reset_noise_scale=0.1,
                        exclude_current_positions_from_observation=False:
                        1,000 random actions, one episode cut by the time limit
    hopper_resets.csv   mean and std of qpos, qvel over 10,000 seeded resets
    ant_random.csv, ant_options.csv, ant_resets.csv   the same for Ant (options:
                        ctrl_cost_weight=0.1, contact_cost_weight=0.001,
                        healthy_z_range=(0.3, 0.8), contact_force_range=(-0.5, 0.5),
                        exclude_current_positions_from_observation=False)
    humanoid_random.csv   default options; 200 random actions (HUMANOID_STEPS:
                        a 348-d observation row is ~6.3 kB, so 1,000 steps
                        would be 6.3 MB), reset after each termination
    humanoid_options.csv  max_episode_steps=100, terminate_when_unhealthy=False,
                        ctrl_cost_weight=0.2, contact_cost_weight=1e-6,
                        contact_cost_range=(0.01, 0.5), healthy_reward=2.0,
                        healthy_z_range=(0.9, 2.1), reset_noise_scale=0.05,
                        exclude_current_positions_from_observation=False, no
                        cinert / cvel in the observation (142-d): 150 random
                        actions, truncated at step 100, then a fresh episode
    humanoid_resets.csv   mean and std of qpos, qvel over 10,000 seeded resets
    swimmer_random.csv, swimmer_options.csv, swimmer_resets.csv   the same for
                        Swimmer (1,000 steps each: it never terminates, so one
                        episode truncated at 1,000; options: ctrl_cost_weight=0.01,
                        reset_noise_scale=0.5, frame_skip=2,
                        exclude_current_positions_from_observation=False)
which d3po-train/tests/mujoco_envs.rs replays against the native envs
(cargo test -p d3po-train --features mujoco --test mujoco_envs).

    bash scripts/setup-mujoco.sh
    .venv-mujoco/bin/python scripts/mujoco_reference.py

Hopper's and Ant's two ids are stepped in lockstep from the same state with the same actions
(their dynamics are the same; only the reward vector differs), so each step row
carries both reward vectors. Every episode starts as the Python env's own reset
leaves it; the row records that qpos / qvel, which the Rust side sets through
MuJoCo (mj_resetData, qpos, qvel, mj_forward: Gymnasium's set_state) before
comparing. Actions are fresh float64 arrays, as the bridge sends them, drawn
uniformly from 1.2 times the action box ([-1.2, 1.2]; Humanoid [-0.48, 0.48])
so some lie outside it (MuJoCo clamps
the control; the control cost is of the action as given).
Numbers are written with repr(), which round-trips float64 exactly.
"""

import os
import sys

import gymnasium
import mo_gymnasium as mo_gym
import mujoco
import numpy as np

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "d3po-train", "tests", "data", "mujoco")
STEPS = 1000
# Humanoid observations are 348-d (~6.3 kB a row): 1,000 steps would be 6.3 MB,
# twice all the other fixtures, so fewer steps (still ~10 terminations).
HUMANOID_STEPS = 200
# The options run: 150 steps, truncated by max_episode_steps=100 (passed to
# gymnasium.make) and continued from a fresh reset.
HUMANOID_OPTION_STEPS = 150
RESETS = 10_000


def row(values):
    return ",".join(repr(float(x)) for x in values)


def header(f, what):
    f.write(f"# {what}\n")
    f.write(
        f"# written by scripts/mujoco_reference.py: mo-gymnasium {mo_gym.__version__}, "
        f"gymnasium {gymnasium.__version__}, mujoco {mujoco.__version__}, numpy {np.__version__}, "
        f"python {sys.version.split()[0]}\n"
    )


def lockstep(path, what, kwargs, seed, ids=("mo-hopper-v5", "mo-hopper-2obj-v5")):
    """Both ids, same states, same actions: `reset` and `step` rows."""
    env3 = mo_gym.make(ids[0], **kwargs)
    env2 = mo_gym.make(ids[1], **kwargs)
    nq, nv, nu = env3.unwrapped.model.nq, env3.unwrapped.model.nv, env3.unwrapped.model.nu
    rng = np.random.default_rng(seed)
    with open(path, "w") as f:
        header(f, what)
        f.write(f"# options: {' '.join(f'{k}={v}' for k, v in kwargs.items()) or '(defaults)'}\n")
        f.write(f"# reset,qpos({nq}),qvel({nv}),obs | step,action({nu}),obs,reward {ids[0]}(3),"
                f"reward {ids[1]}(2),terminated,truncated\n")

        def reset(s):
            obs3, _ = env3.reset(seed=s)
            qpos = env3.unwrapped.data.qpos.copy()
            qvel = env3.unwrapped.data.qvel.copy()
            env2.reset(seed=s)
            env2.unwrapped.set_state(qpos, qvel)
            f.write(f"reset,{row(qpos)},{row(qvel)},{row(obs3)}\n")

        reset(seed)
        for t in range(STEPS):
            action = rng.uniform(-1.2, 1.2, size=nu)
            obs3, r3, term3, trunc3, _ = env3.step(action.copy())
            obs2, r2, term2, trunc2, _ = env2.step(action.copy())
            assert np.array_equal(obs3, obs2) and (term3, trunc3) == (term2, trunc2), t
            assert r3.dtype == np.float32 and r2.dtype == np.float32
            f.write(f"step,{row(action)},{row(obs3)},{row(r3)},{row(r2)},{int(term3)},{int(trunc3)}\n")
            if (term3 or trunc3) and t + 1 < STEPS:
                reset(None)


def single(path, what, env_id, kwargs, seed, steps, bound):
    """One id (no lockstep twin): `reset` and `step` rows, `steps` actions
    drawn uniformly from [-1.2 bound, 1.2 bound]."""
    env = mo_gym.make(env_id, **kwargs)
    nq, nv, nu = env.unwrapped.model.nq, env.unwrapped.model.nv, env.unwrapped.model.nu
    rng = np.random.default_rng(seed)
    with open(path, "w") as f:
        header(f, what)
        f.write(f"# options: {' '.join(f'{k}={v}' for k, v in kwargs.items()) or '(defaults)'}\n")
        f.write(f"# reset,qpos({nq}),qvel({nv}),obs | step,action({nu}),obs,reward {env_id}"
                f"({env.unwrapped.reward_dim}),terminated,truncated\n")

        def reset(s):
            obs, _ = env.reset(seed=s)
            d = env.unwrapped.data
            f.write(f"reset,{row(d.qpos)},{row(d.qvel)},{row(obs)}\n")

        reset(seed)
        contact_costs = []
        for t in range(steps):
            action = rng.uniform(-1.2 * bound, 1.2 * bound, size=nu)
            obs, r, term, trunc, info = env.step(action.copy())
            assert r.dtype == np.float32
            contact_costs.append(-info.get("reward_contact", 0.0))
            f.write(f"step,{row(action)},{row(obs)},{row(r)},{int(term)},{int(trunc)}\n")
            if (term or trunc) and t + 1 < steps:
                reset(None)
        if "contact_cost_range" in kwargs:
            # How often the range clipped: the test wants both ends and the inside.
            lo, hi = kwargs["contact_cost_range"]
            c = np.array(contact_costs)
            f.write("# contact cost clipped: steps at the low end, at the high end, inside\n")
            f.write(f"# contact_cost,{(c == lo).sum()},{(c == hi).sum()},{((lo < c) & (c < hi)).sum()}\n")


def resets(path, seed, env_id="mo-hopper-v5", noise="default reset_noise_scale 5e-3"):
    env = mo_gym.make(env_id)
    env.reset(seed=seed)
    states = []
    for _ in range(RESETS):
        env.reset()
        d = env.unwrapped.data
        states.append(np.concatenate([d.qpos, d.qvel]))
    states = np.array(states)
    with open(path, "w") as f:
        header(f, f"{RESETS} resets of {env_id} ({noise}), seed {seed} then unseeded")
        f.write("# count | mean,qpos,qvel | std,qpos,qvel (population std, ddof 0)\n")
        f.write(f"count,{RESETS}\n")
        f.write(f"mean,{row(states.mean(axis=0))}\n")
        f.write(f"std,{row(states.std(axis=0))}\n")


def main():
    assert mujoco.__version__ == "3.17.0", mujoco.__version__
    os.makedirs(OUT, exist_ok=True)
    lockstep(os.path.join(OUT, "hopper_random.csv"),
             f"{STEPS} random actions, default options, reset after each termination", {}, 1)
    lockstep(
        os.path.join(OUT, "hopper_options.csv"),
        f"{STEPS} random actions, one episode (no termination) truncated by the time limit",
        {
            "terminate_when_unhealthy": False,
            "ctrl_cost_weight": 0.002,
            "healthy_reward": 0.5,
            "reset_noise_scale": 0.1,
            "exclude_current_positions_from_observation": False,
        },
        2,
    )
    resets(os.path.join(OUT, "hopper_resets.csv"), 3)
    ants = ("mo-ant-v5", "mo-ant-2obj-v5")
    lockstep(os.path.join(OUT, "ant_random.csv"),
             f"{STEPS} random actions, default options, reset after each termination", {}, 4, ants)
    lockstep(
        os.path.join(OUT, "ant_options.csv"),
        f"{STEPS} random actions, options, reset after each termination",
        {
            "ctrl_cost_weight": 0.1,
            "contact_cost_weight": 0.001,
            "healthy_z_range": (0.3, 0.8),
            "contact_force_range": (-0.5, 0.5),
            "exclude_current_positions_from_observation": False,
        },
        5,
        ants,
    )
    resets(os.path.join(OUT, "ant_resets.csv"), 6, "mo-ant-v5", "default reset_noise_scale 0.1")
    single(os.path.join(OUT, "humanoid_random.csv"),
           f"{HUMANOID_STEPS} random actions, default options, reset after each termination",
           "mo-humanoid-v5", {}, 7, HUMANOID_STEPS, 0.4)
    single(
        os.path.join(OUT, "humanoid_options.csv"),
        f"{HUMANOID_OPTION_STEPS} random actions, no termination, truncated at 100 steps",
        "mo-humanoid-v5",
        {
            "max_episode_steps": 100,
            "terminate_when_unhealthy": False,
            "ctrl_cost_weight": 0.2,
            "contact_cost_weight": 1e-6,
            "contact_cost_range": (0.01, 0.5),
            "healthy_reward": 2.0,
            "healthy_z_range": (0.9, 2.1),
            "reset_noise_scale": 0.05,
            "exclude_current_positions_from_observation": False,
            "include_cinert_in_observation": False,
            "include_cvel_in_observation": False,
        },
        8,
        HUMANOID_OPTION_STEPS,
        0.4,
    )
    resets(os.path.join(OUT, "humanoid_resets.csv"), 9, "mo-humanoid-v5", "default reset_noise_scale 1e-2")
    single(os.path.join(OUT, "swimmer_random.csv"),
           f"{STEPS} random actions, default options: one episode truncated by the time limit",
           "mo-swimmer-v5", {}, 10, STEPS, 1.0)
    single(
        os.path.join(OUT, "swimmer_options.csv"),
        f"{STEPS} random actions, options: one episode truncated by the time limit",
        "mo-swimmer-v5",
        {
            "ctrl_cost_weight": 0.01,
            "reset_noise_scale": 0.5,
            "exclude_current_positions_from_observation": False,
            "frame_skip": 2,
        },
        11,
        STEPS,
        1.0,
    )
    resets(os.path.join(OUT, "swimmer_resets.csv"), 12, "mo-swimmer-v5", "default reset_noise_scale 0.1")


if __name__ == "__main__":
    main()
