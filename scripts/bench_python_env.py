"""Raw stepping rate of a Gymnasium / MO-Gymnasium env in one Python process,
random actions, reset when an episode ends: the baseline the bridge's
`d3po-train env bench` is compared with (docs/BENCHMARKS.md).

    .venv/bin/python scripts/bench_python_env.py mo-hopper-2obj-v5 --steps 100000
"""

import argparse
import json
import time

import gymnasium as gym
import mo_gymnasium  # noqa: F401  (registers the MO environments)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("id")
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    env = gym.make(args.id)
    env.reset(seed=args.seed)
    env.action_space.seed(args.seed)
    warm = max(args.steps // 100, 1)
    episodes = 0
    for i in range(warm + args.steps):
        if i == warm:
            started = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
            episodes += 1
    seconds = time.perf_counter() - started
    print(json.dumps({"id": args.id, "steps": args.steps, "seconds": seconds,
                      "steps_per_second": args.steps / seconds, "episodes": episodes}))


if __name__ == "__main__":
    main()
