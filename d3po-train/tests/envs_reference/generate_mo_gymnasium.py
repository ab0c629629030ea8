"""Prints the reference values embedded in `mod.rs` beside this file.

Run with MO-Gymnasium 1.3.2 (and Gymnasium 1.2.x, NumPy, SciPy) installed:
    python generate_mo_gymnasium.py > /tmp/reference.txt
Everything printed comes from the reference environments themselves; the
scripted controllers below only choose actions from the observations.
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


if __name__ == "__main__":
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
