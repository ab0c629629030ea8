"""Prints `mod.rs` beside this file: the reference values the native
environments are checked against (d3po-train/tests/envs.rs).

Run with MO-Gymnasium 1.3.2 (Gymnasium 1.4.0, NumPy 2.4, SciPy 1.17) installed,
e.g. `python -m venv /tmp/mogym && /tmp/mogym/bin/pip install mo-gymnasium==1.3.2`:
    /tmp/mogym/bin/python generate_mo_gymnasium.py > mod.rs
Everything printed comes from the reference environments themselves; the
scripted controllers below only choose actions (fixed lists, or rules on the
observations). Trajectories avoid the reference's random draws (NumPy
streams cannot be reproduced natively), so they replay exactly.
"""

import numpy as np
import mo_gymnasium as mo_gym

np.set_printoptions(precision=17)


def f(x):
    return repr(float(x))


def row(values):
    return "[" + ", ".join(f(v) for v in values) + "]"


def minecart_trip(env_id, mine_xy, max_steps=400):
    """Drive to a mine at 45°, brake, mine until full, turn, drive home."""
    env = mo_gym.make(env_id)
    obs, _ = env.reset(seed=0)
    steps, phase, accel_left = [], "out", 3
    for _ in range(max_steps):
        x, y, speed = obs[0], obs[1], obs[2]
        fill = obs[5] + obs[6]
        if phase == "out":
            if accel_left > 0:
                a, accel_left = 3, accel_left - 1
            elif np.hypot(x - mine_xy[0], y - mine_xy[1]) <= 0.12:
                a, phase = 4, "mine"
            else:
                a = 5
        elif phase == "mine":
            if fill * 1.5 >= 1.5 - 1e-9:
                a, phase, turns = 1, "turn", 3
            else:
                a = 0
        elif phase == "turn":
            if turns > 0:
                a, turns = 1, turns - 1
            else:
                a, phase, accel_left = 3, "home", 2
        else:
            if accel_left > 0:
                a, accel_left = 3, accel_left - 1
            else:
                a = 5
        obs, r, term, trunc, _ = env.step(a)
        steps.append((a, obs.tolist(), r.tolist(), term, trunc, str(r.dtype), str(obs.dtype)))
        if term or trunc:
            break
    return steps


def print_minecart(name, steps):
    print(f"// {name}: {len(steps)} steps, reward dtype {steps[0][5]}, obs dtype {steps[0][6]}")
    print(f"pub const {name}: &[(usize, [f64; 7], [f64; 3], bool)] = &[")
    for a, o, r, term, _, _, _ in steps:
        print(f"    ({a}, {row(o)}, {row(r)}, {str(term).lower()}),")
    print("];")


def mountaincar_pump():
    """From position -0.5 at rest: push in the direction of the velocity."""
    env = mo_gym.make("mo-mountaincar-v0")
    obs, _ = env.reset(seed=0, options={"low": -0.5, "high": -0.5})
    out = []
    for _ in range(200):
        a = 2 if obs[1] >= 0 else 0
        obs, r, term, trunc, _ = env.step(a)
        out.append((a, obs.tolist(), r.tolist(), term, trunc))
        if term or trunc:
            break
    return out


HEADER = """//! Values printed by the real MO-Gymnasium 1.3.2 (Gymnasium 1.4.0, NumPy
//! 2.4, SciPy 1.17) with `generate_mo_gymnasium.py` beside this file: the
//! independent reference the native environments are checked against.
//! Trajectories are `(action, observation after the step, reward,
//! terminated[, truncated])`. Regenerate with that script; do not edit.
#![allow(
    dead_code,
    clippy::approx_constant,
    clippy::excessive_precision,
    clippy::type_complexity
)]

/// One recorded step of a reference environment made with `mo_gym.make`
/// (so registered time limits apply).
pub struct Step {
    pub action: usize,
    pub obs: &'static [f64],
    pub reward: &'static [f64],
    pub terminated: bool,
    pub truncated: bool,
}

/// An episode from `reset(seed=0)` with keyword arguments `options`
/// (names and values as our `EnvOptions` spell them).
pub struct Trajectory {
    pub name: &'static str,
    pub id: &'static str,
    pub options: &'static [(&'static str, &'static str)],
    pub reset_obs: &'static [f64],
    pub steps: &'static [Step],
}

/// Spaces and registration of a reference id.
pub struct Spaces {
    pub id: &'static str,
    pub obs_low: &'static [f64],
    pub obs_high: &'static [f64],
    pub actions: usize,
    pub reward_dim: usize,
    pub max_episode_steps: Option<usize>,
}
"""


def bool_(b):
    return "true" if b else "false"


def record(name, env_id, actions, kwargs=None, options=None):
    """Runs a fixed action list from reset(seed=0); stops at the episode end."""
    kwargs = kwargs or {}
    env = mo_gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=0)
    lines = [f"    Trajectory {{", f"        name: {name!r},".replace("'", '"'), f'        id: "{env_id}",']
    opts = ", ".join(f'("{k}", "{str(v).lower()}")' for k, v in kwargs.items())
    lines.append(f"        options: &[{opts}],")
    lines.append(f"        reset_obs: &{row(obs.tolist())},")
    lines.append("        steps: &[")
    n = 0
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        n += 1
        lines.append(
            f"            Step {{ action: {a}, obs: &{row(obs.tolist())}, reward: &{row(r.tolist())}, "
            f"terminated: {bool_(term)}, truncated: {bool_(trunc)} }},"
        )
        if term or trunc:
            break
    assert n == len(actions), f"{name}: episode ended after {n} of {len(actions)} actions"
    lines.append("        ],")
    lines.append("    },")
    return "\n".join(lines)


def print_front(name, points, dim):
    print(f"pub const {name}: [[f64; {dim}]; {len(points)}] = [")
    for p in points:
        print(f"    {row(p)},")
    print("];")


def mountaincar_from(position, policy, steps):
    env = mo_gym.make("mo-mountaincar-v0")
    obs, _ = env.reset(seed=0, options={"low": position, "high": position})
    out = []
    for _ in range(steps):
        a = policy(obs)
        obs, r, term, trunc, _ = env.step(a)
        out.append((a, obs.tolist(), r.tolist(), term, trunc))
        if term or trunc:
            break
    return out


def print_mountaincar(name, steps):
    print(f"// {name}: {len(steps)} steps")
    print(f"pub const {name}: &[(usize, [f64; 2], [f64; 3], bool, bool)] = &[")
    for a, o, r, term, trunc in steps:
        print(f"    ({a}, {row(o)}, {row(r)}, {bool_(term)}, {bool_(trunc)}),")
    print("];")


if __name__ == "__main__":
    print(HEADER)
    print_minecart("MINECART_DETERMINISTIC_TRIP", minecart_trip("minecart-deterministic-v0", (0.84, 0.84)))
    # No mining: the random variant is deterministic too (only mining draws numbers).
    env = mo_gym.make("minecart-v0")
    env.reset(seed=0)
    wall = []
    for a in [3, 3, 3, 3, 2, 2] + [5] * 40 + [1] * 6 + [3] * 2 + [5] * 60:
        obs, r, term, trunc, _ = env.step(a)
        wall.append((a, obs.tolist(), r.tolist(), term, trunc, "", ""))
        if term:
            break
    print_minecart("MINECART_WALL_TRIP", wall)

    mc = mountaincar_pump()
    print(f"// MOUNTAINCAR_PUMP: {len(mc)} steps")
    print("pub const MOUNTAINCAR_PUMP: &[(usize, [f64; 2], [f64; 3], bool, bool)] = &[")
    for a, o, r, term, trunc in mc:
        print(f"    ({a}, {row(o)}, {row(r)}, {str(term).lower()}, {str(trunc).lower()}),")
    print("];")

    for g in (1.0, 0.99):
        pf = sorted(map(tuple, mo_gym.make("minecart-v0").unwrapped.pareto_front(gamma=g)))
        name = "MINECART_FRONT_GAMMA_" + ("1" if g == 1.0 else "099")
        print(f"pub const {name}: [[f64; 3]; {len(pf)}] = [")
        for p in pf:
            print(f"    {row(p)},")
        print("];")

    pf = mo_gym.make("deep-sea-treasure-v0").unwrapped.pareto_front(gamma=0.99)
    print(f"pub const DST_FRONT_GAMMA_099: [[f64; 2]; {len(pf)}] = [")
    for p in pf:
        print(f"    {row(p)},")
    print("];")

    pf = sorted(map(tuple, mo_gym.make("resource-gathering-v0").unwrapped.pareto_front(gamma=0.99)))
    print(f"pub const RESOURCE_GATHERING_FRONT_GAMMA_099: [[f64; 3]; {len(pf)}] = [")
    for p in pf:
        print(f"    {row(p)},")
    print("];")

    # Grid envs: fixed action lists, none of which step onto an enemy (the
    # only random draw of these envs).
    right, down, up, left = 3, 1, 0, 2
    trajectories = [
        record("dst_first_treasure", "deep-sea-treasure-v0", [down]),
        record("dst_second_treasure", "deep-sea-treasure-v0", [right, down, down]),
        record("dst_last_treasure", "deep-sea-treasure-v0", [right] * 9 + [down] * 10),
        # Up and left at the origin, then a rock bump at (5, 6) before 19.6.
        record("dst_bumps", "deep-sea-treasure-v0", [up, left] + [right] * 6 + [down] * 5 + [left, down, down]),
        record("dst_time_limit", "deep-sea-treasure-v0", [up] * 100),
        record("dst_float_state", "deep-sea-treasure-v0", [right, down, down], kwargs={"float_state": True}),
        record("dst_concave_last_treasure", "deep-sea-treasure-concave-v0", [right] * 9 + [down] * 10),
        record("fruit_tree_leftmost", "fruit-tree-v0", [0] * 6),
        record("fruit_tree_rightmost", "fruit-tree-v0", [1] * 6),
        record("fruit_tree_leaf_41", "fruit-tree-v0", [1, 0, 1, 0, 0, 1]),
        record("fruit_tree_depth_5", "fruit-tree-v0", [1, 1, 0, 1, 0], kwargs={"depth": 5}),
        record("fruit_tree_depth_7", "fruit-tree-v0", [0, 1, 1, 0, 1, 0, 1], kwargs={"depth": 7}),
        # Home (4,2) → (4,1) → up to (0,1) → gold (0,2) → back the same way.
        record("rg_gold_and_home", "resource-gathering-v0", [left] + [up] * 4 + [right, left] + [down] * 4 + [right]),
        # Home → (4,4) → up to the gem (1,4) → back.
        record("rg_gem_and_home", "resource-gathering-v0", [right, right, up, up, up, down, down, down, left, left]),
        # "Down" at home is a bump: the agent is home again, the episode ends empty-handed.
        record("rg_bump_at_home", "resource-gathering-v0", [down]),
        record("rg_time_limit", "resource-gathering-v0", [left] * 100),
    ]
    print("pub const TRAJECTORIES: &[Trajectory] = &[")
    print("\n".join(trajectories))
    print("];")

    # From 0.45 at rest, always reverse: rolls down, climbs the left hill,
    # meets the wall at -1.2 (velocity zeroed), and runs into the 200-step limit.
    print_mountaincar("MOUNTAINCAR_REVERSE_WALL", mountaincar_from(0.45, lambda obs: 0, 200))

    for env_id, dim in (("deep-sea-treasure-v0", 2), ("deep-sea-treasure-concave-v0", 2)):
        pf = [p.tolist() for p in mo_gym.make(env_id).unwrapped.pareto_front(gamma=1.0)]
        name = "DST_CONCAVE_FRONT_GAMMA_1" if "concave" in env_id else "DST_FRONT_GAMMA_1"
        print_front(name, pf, dim)
    pf = [p.tolist() for p in mo_gym.make("fruit-tree-v0").unwrapped.pareto_front(gamma=1.0)]
    print_front("FRUIT_TREE_FRONT_DEPTH_6", pf, 6)
    pf = sorted(map(tuple, mo_gym.make("resource-gathering-v0").unwrapped.pareto_front(gamma=1.0)))
    print_front("RESOURCE_GATHERING_FRONT_GAMMA_1", pf, 3)

    print("pub const SPACES: &[Spaces] = &[")
    for env_id in ["deep-sea-treasure-v0", "deep-sea-treasure-concave-v0", "fruit-tree-v0",
                   "resource-gathering-v0", "minecart-v0", "minecart-deterministic-v0", "mo-mountaincar-v0"]:
        env = mo_gym.make(env_id)
        limit = env.spec.max_episode_steps
        print("    Spaces {")
        print(f'        id: "{env_id}",')
        print(f"        obs_low: &{row(env.observation_space.low.tolist())},")
        print(f"        obs_high: &{row(env.observation_space.high.tolist())},")
        print(f"        actions: {int(env.action_space.n)},")
        print(f"        reward_dim: {env.unwrapped.reward_space.shape[0]},")
        print(f"        max_episode_steps: {'None' if limit is None else f'Some({limit})'},")
        print("    },")
    print("];")
