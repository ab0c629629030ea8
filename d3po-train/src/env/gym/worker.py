"""d3po bridge worker: hosts Gymnasium / MO-Gymnasium environments for d3po-train.

Started by the trainer as `python -I -c <this file> <config JSON>` (isolated:
the current directory is not on sys.path, PYTHON* variables are ignored);
talks over its
stdin/stdout in fixed-size little-endian binary frames (layout in protocol.rs).
Anything the worker prints for people goes to stderr, which the trainer keeps
in a log file and quotes when the worker fails.

Config: {"id": str, "count": int, "kwargs": {...}, "autoreset": bool,
"spin_us": int, "path": [str]}; `path` (the trainer's $PYTHONPATH, absolute)
goes first on sys.path. A request read spins on the non-blocking pipe for up to
spin_us microseconds before it blocks: waking a sleeping process on another
(idle) vCPU costs ~50 us per hand-over on a VM, and the next request usually
arrives within a few microseconds of the answer.
Every reply starts with a status byte: 0 = ok, 1 = error followed by
u32 length + UTF-8 text (a Python traceback).

Ids of the form "module:Env-v0" import `module` first (Gymnasium's own
convention for envs registered by user code); `module` must be importable
from `path` or the installed packages.

Faults: SIGUSR1 dumps every thread's stack to stderr (the trainer sends it to
a worker that missed its deadline, so the report shows where it hung). When
the trainer is gone, nothing will reap what the envs started, so the worker
ends its whole process group (it leads it; the envs' processes are in it),
itself included: on end-of-file or a broken pipe (the trainer was killed
while the worker waited or stepped), and from a watchdog thread when the
parent changes (killed while the worker is stuck in a step that never
returns).
"""

import faulthandler
import importlib
import json
import os
import select
import signal
import struct
import sys
import threading
import time
import traceback

OK, ERR = b"\x00", b"\x01"


def send_error(out, text):
    data = text.encode("utf-8", "replace")
    out.write(ERR + struct.pack("<I", len(data)) + data)
    out.flush()


class Requests:
    """Reads requests from a non-blocking stdin: spin for a budget, then block."""

    def __init__(self, fd, spin_us):
        self.fd = fd
        self.spin_ns = max(0, int(spin_us)) * 1000
        os.set_blocking(fd, False)

    def read_into(self, view):
        got, n = 0, len(view)
        spin_until = time.perf_counter_ns() + self.spin_ns
        while got < n:
            try:
                k = os.readv(self.fd, [view[got:]])
            except BlockingIOError:
                if time.perf_counter_ns() < spin_until:
                    # Let a runnable process (the trainer) have this core.
                    os.sched_yield()
                else:
                    select.select([self.fd], [], [])
                continue
            if k == 0:
                raise EOFError("trainer closed the pipe")
            got += k


def frame_pipes():
    """The trainer's pipes, moved off fds 0 and 1: a process an env starts
    inherits fds 0-2, and must neither keep the frame pipe open after this
    worker dies nor write into it (nor may a C library's printf). Fd 1 then
    goes to the stderr log, fd 0 to /dev/null. Returns (request fd, answer
    stream)."""
    requests, answers = os.dup(0), os.dup(1)  # dup'd fds are not inherited
    os.dup2(2, 1)
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.close(null)
    return requests, os.fdopen(answers, "wb")


def end_group():
    """SIGKILLs this worker's process group: the worker and whatever its
    envs started (simulators). Never returns."""
    os.killpg(os.getpgid(0), signal.SIGKILL)
    os._exit(3)


def exit_when_orphaned(parent, period=0.25):
    """Ends the process once its parent (the trainer) has died: the kernel
    re-parents an orphan, so a changed parent id means the trainer is gone.
    A daemon thread, so it also runs while the main thread is stuck in a step
    (pure-Python loops and sleeps give it the GIL). Also ends what the envs
started in the worker's process group."""

    def watch():
        while os.getppid() == parent:
            time.sleep(period)
        end_group()

    threading.Thread(target=watch, name="d3po-orphan-watchdog", daemon=True).start()


def import_env_module(env_id):
    """For "module:Env-v0", imports `module` (which registers the env) and
    returns "Env-v0"; a plain id is returned unchanged."""
    if ":" not in env_id:
        return env_id
    module, name = env_id.split(":", 1)
    try:
        importlib.import_module(module)
    except ModuleNotFoundError as e:
        if e.name == module.split(".")[0] or e.name == module:
            raise KeyError(f"UNKNOWN_MODULE {module}: {e}") from e
        raise
    return name


def floats(values):
    """JSON has no infinities: send them as the strings "inf" / "-inf"."""
    import math

    return [float(x) if math.isfinite(x) else ("inf" if x > 0 else "-inf") for x in map(float, values)]


def reward_dim_of(env, sample_reward):
    space = getattr(env.unwrapped, "reward_space", None)
    if space is not None:
        return int(space.shape[0]), floats(space.low), floats(space.high)
    if sample_reward is None:
        return 1, ["-inf"], ["inf"]
    import numpy as np

    n = int(np.asarray(sample_reward).size)
    return n, ["-inf"] * n, ["inf"] * n


def describe(env, env_id):
    import numpy as np
    from gymnasium import spaces

    obs_space = env.observation_space
    if not isinstance(obs_space, spaces.Box):
        raise TypeError(f"{env_id}: observation space {obs_space} is not a Box (only Box observations are supported)")
    act_space = env.action_space
    if isinstance(act_space, spaces.Discrete):
        if int(act_space.start) != 0:
            raise TypeError(f"{env_id}: Discrete action space starts at {act_space.start}, not 0")
        action = {"kind": "discrete", "n": int(act_space.n)}
    elif isinstance(act_space, spaces.Box) and len(act_space.shape) == 1:
        action = {
            "kind": "box",
            "low": floats(act_space.low),
            "high": floats(act_space.high),
        }
    else:
        raise TypeError(f"{env_id}: action space {act_space} is neither Discrete nor a 1-d Box")
    rd, rlow, rhigh = reward_dim_of(env, None)
    spec = env.spec
    return {
        "id": env_id,
        "obs_low": floats(np.ravel(obs_space.low)),
        "obs_high": floats(np.ravel(obs_space.high)),
        "action": action,
        "reward_dim": rd,
        "reward_low": rlow,
        "reward_high": rhigh,
        "max_episode_steps": None if spec is None else spec.max_episode_steps,
        "versions": versions(),
    }


def versions():
    out = {"python": sys.version.split()[0]}
    for name in ("gymnasium", "mo_gymnasium", "numpy", "mujoco"):
        mod = sys.modules.get(name)
        if mod is not None:
            out[name] = getattr(mod, "__version__", "?")
    return out


def main():
    requests_fd, out = frame_pipes()
    # Nothing else may write to the frame pipe: Python-level prints go to stderr.
    sys.stdout = sys.stderr
    exit_when_orphaned(os.getppid())
    faulthandler.register(signal.SIGUSR1, file=sys.stderr, all_threads=True)
    try:
        cfg = json.loads(sys.argv[1])
        sys.path[:0] = [str(p) for p in cfg.get("path", [])]
        env_id, count, autoreset = cfg["id"], int(cfg["count"]), bool(cfg["autoreset"])
        requests = Requests(requests_fd, cfg.get("spin_us", 0))
        import numpy as np
        import gymnasium as gym

        try:
            import mo_gymnasium  # noqa: F401  (registers the MO environments)
        except ImportError:
            pass
        registered = import_env_module(env_id)
        if registered not in gym.registry:
            raise KeyError(f"UNKNOWN_ID {env_id}")
        envs = [gym.make(registered, **cfg["kwargs"]) for _ in range(count)]
        hello = describe(envs[0], env_id)
    except Exception:
        send_error(out, traceback.format_exc())
        return 1
    data = json.dumps(hello).encode()
    out.write(OK + struct.pack("<I", len(data)) + data)
    out.flush()

    od = len(hello["obs_low"])
    rd = hello["reward_dim"]
    discrete = hello["action"]["kind"] == "discrete"
    ad = 1 if discrete else len(hello["action"]["low"])
    # One preallocated answer buffer with NumPy views on its parts, and one
    # request buffer: a step copies values, it builds no new frames.
    sizes = [1, 8 * count * od, 8 * count * rd, 2 * count, 8 * count * od]
    answer = bytearray(sum(sizes))
    offsets = [sum(sizes[:i]) for i in range(len(sizes))]
    obs = np.frombuffer(answer, np.float64, count * od, offsets[1]).reshape(count, od)
    rew = np.frombuffer(answer, np.float64, count * rd, offsets[2]).reshape(count, rd)
    flags = np.frombuffer(answer, np.uint8, 2 * count, offsets[3]).reshape(count, 2)
    final = np.frombuffer(answer, np.float64, count * od, offsets[4]).reshape(count, od)
    step_answer = memoryview(answer)
    reset_answer = memoryview(answer)[: 1 + 8 * count * od]
    request = bytearray(8 * count * max(ad, 2))
    actions = np.frombuffer(request, np.int64 if discrete else np.float64, count * ad).reshape(count, ad)
    step_request = memoryview(request)[: 8 * count * ad]
    opcode = memoryview(bytearray(1))
    reset_request = memoryview(bytearray(9 * count))

    try:
        while True:
            requests.read_into(opcode)
            op = opcode.tobytes()
            if op == b"Q":
                return 0
            if op == b"R":
                requests.read_into(reset_request)
                for i, env in enumerate(envs):
                    has_seed, seed = struct.unpack_from("<BQ", reset_request, 9 * i)
                    o, _ = env.reset(seed=int(seed) if has_seed else None)
                    obs[i] = np.ravel(o)
                out.write(reset_answer)
            elif op == b"S":
                requests.read_into(step_request)
                final.fill(0.0)
                for i, env in enumerate(envs):
                    o, r, term, trunc, _ = env.step(int(actions[i, 0]) if discrete else actions[i].copy())
                    rew[i] = r
                    flags[i, 0] = term
                    flags[i, 1] = trunc
                    if autoreset and (term or trunc):
                        final[i] = np.ravel(o)
                        o, _ = env.reset()
                    obs[i] = np.ravel(o)
                out.write(step_answer)
            else:
                raise ValueError(f"unknown opcode {op!r}")
            out.flush()
    except (EOFError, BrokenPipeError):
        # The trainer closed the pipe without "Q" or died: end the group.
        end_group()
    except Exception:
        try:
            send_error(out, traceback.format_exc())
        except BrokenPipeError:
            end_group()
        return 1


if __name__ == "__main__":
    sys.exit(main())
