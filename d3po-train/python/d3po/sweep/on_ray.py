"""Running a sweep's runs as Ray tasks, with progress lines on stderr.

Finished runs are skipped here in the driver, before Ray is started (a sweep
with nothing left to do does not start Ray at all). The others are submitted
as tasks of `cpus_per_run` CPUs; at most `max_parallel` are in flight, by
default as many as the cluster's CPUs hold, so a task that is submitted also
starts and "started" in the progress lines means it.

Ray is imported only here, and only when there is work, so the spec checks,
`--dry-run` and the aggregation run without it.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

from . import run as one_run
from .spec import Run


# Set when SIGTERM stopped the sweep (a flag, not an exception type: Ray's
# blocking calls re-raise an interrupt as a plain KeyboardInterrupt).
_sigterm_received = False


def sigterm_received() -> bool:
    """Whether the last `run_all` was stopped by SIGTERM rather than Ctrl-C."""
    return _sigterm_received


def _on_sigterm(_signum, _frame):
    global _sigterm_received
    _sigterm_received = True
    raise KeyboardInterrupt


class RayUnavailable(RuntimeError):
    """Ray is not installed, or did not start, or its cluster cannot be reached."""


class Progress:
    """Counts and one line per event on stderr: `[sweep] finished CELL/seedN (12.3 s) | 3/10 done ...`."""

    def __init__(self, total: int, stream=None):
        self.total = total
        self.counts = {"started": 0, "finished": 0, "failed": 0, "skipped": 0}
        self.stream = stream or sys.stderr

    def event(self, kind: str, label: str, detail: str = ""):
        self.counts[kind] += 1
        c = self.counts
        done = c["finished"] + c["failed"] + c["skipped"]
        running = c["started"] - c["finished"] - c["failed"]
        extra = f" ({detail})" if detail else ""
        print(
            f"[sweep] {kind} {label}{extra} | {done}/{self.total} done: {c['finished']} finished, "
            f"{c['skipped']} skipped, {c['failed']} failed; {running} running",
            file=self.stream,
            flush=True,
        )


def run_all(runs: list[Run], cpus_per_run: float, address: str | None = None,
            max_parallel: int | None = None, prefix: list[str] | None = None,
            progress: Progress | None = None) -> list[dict]:
    """Brings every run to finished (or failed); returns one record per run, in `runs`' order.
    `prefix` is the CLI the tasks call; None: each node's own `python -m d3po`."""
    progress = progress or Progress(len(runs))
    records: dict[int, dict] = {}
    todo = []
    for i, r in enumerate(runs):
        st = one_run.state(r)
        if st == "finished":
            records[i] = {"label": r.label, "cell": r.cell.name, "seed": r.seed, "dir": str(r.dir),
                          "status": "skipped", "seconds": 0.0}
            progress.event("skipped", r.label)
        elif st.startswith("foreign:"):
            # Never touched: checked again here so that no task is spent on it.
            records[i] = one_run.execute(r, prefix)
            progress.event("failed", r.label, records[i]["message"])
        else:
            todo.append(i)
    if not todo:
        return [records[i] for i in range(len(runs))]

    try:
        import ray
    except ImportError:
        raise RayUnavailable("Ray is not installed (pip install ray)") from None

    started_ray = not ray.is_initialized()
    if started_ray:
        try:
            if address is None:
                # "local": always a new Ray of our own, never one found running
                # on this machine (ray.init() alone would attach to it).
                ray.init(address="local", num_cpus=os.cpu_count(), include_dashboard=False,
                         log_to_driver=True)
            else:
                ray.init(address=address, log_to_driver=True)
        except Exception as e:  # noqa: BLE001 - Ray raises several kinds here
            where = f"connect to the Ray cluster at {address}" if address else "start a local Ray"
            raise RayUnavailable(f"cannot {where}: {type(e).__name__}: {e}") from None
    # SIGTERM (`kill`, a job scheduler, a machine shutting down) takes the
    # Ctrl-C path below. Left to Ray's handler, set by ray.init, it ends the
    # driver at once and the trainings die without their final checkpoint,
    # losing everything since their last evaluation. (Handlers can only be
    # set from the main thread.)
    global _sigterm_received
    _sigterm_received = False
    on_main_thread = threading.current_thread() is threading.main_thread()
    previous_sigterm = signal.signal(signal.SIGTERM, _on_sigterm) if on_main_thread else None
    try:
        capacity = int(ray.cluster_resources().get("CPU", 0) // cpus_per_run)
        if capacity < 1:
            raise RuntimeError(
                f"no Ray node has {cpus_per_run} CPUs for one run (cluster: "
                f"{ray.cluster_resources().get('CPU', 0)} CPUs); lower cpus_per_run"
            )
        limit = max_parallel or capacity
        # The task's code travels with it (pickled by value), so the nodes of
        # a cluster need only the CLI, not this package.
        from . import spec as spec_module

        for module in (one_run, spec_module):
            ray.cloudpickle.register_pickle_by_value(module)
        task = ray.remote(num_cpus=cpus_per_run, max_retries=0)(one_run.execute)
        pending = {}  # object ref → index
        queue = list(todo)
        while queue or pending:
            while queue and len(pending) < limit:
                i = queue.pop(0)
                pending[task.remote(runs[i], prefix)] = i
                progress.event("started", runs[i].label)
            try:
                ready, _ = ray.wait(list(pending), num_returns=1)
            except KeyboardInterrupt:
                _stop(ray, pending, progress)
                raise
            for ref in ready:
                i = pending.pop(ref)
                records[i] = _result(ray, ref, runs[i])
                rec = records[i]
                if rec["status"] == "failed":
                    progress.event("failed", rec["label"], rec["message"])
                elif rec["status"] == "skipped":
                    # Finished by someone else since the check: not counted as started.
                    progress.counts["started"] -= 1
                    progress.event("skipped", rec["label"])
                else:
                    how = "resumed, " if rec.get("resumed") else ""
                    progress.event("finished", rec["label"], f"{how}{rec['seconds']:.1f} s")
    finally:
        if on_main_thread:
            signal.signal(signal.SIGTERM, previous_sigterm)
        if started_ray:
            ray.shutdown()
    return [records[i] for i in range(len(runs))]


def _stop(ray, pending: dict, progress: Progress):
    """Ctrl-C: cancel the running tasks (each sends its step SIGTERM, so a
    `train` commits its checkpoint) and wait for them a while, then let Ray go."""
    print(f"[sweep] interrupted: stopping {len(pending)} running runs (train saves its checkpoint; "
          "Ctrl-C again to leave at once)", file=progress.stream, flush=True)
    for ref in pending:
        ray.cancel(ref)
    ray.wait(list(pending), num_returns=len(pending), timeout=one_run.STOP_GRACE_S + 5)


def _result(ray, ref, run: Run) -> dict:
    """The task's record; a task Ray itself lost (its worker or node died) becomes a failure too."""
    try:
        return ray.get(ref)
    except Exception as e:  # noqa: BLE001 - one lost task must not stop the sweep
        return {"label": run.label, "cell": run.cell.name, "seed": run.seed, "dir": str(run.dir),
                "status": "failed", "step": "ray", "exit_code": None,
                "message": f"the Ray task was lost: {type(e).__name__}: {e}", "log": None,
                "log_tail": "", "seconds": 0.0}


def measure_startup() -> dict:
    """Ray's own cost on this machine: `ray.init()` to the first task's result, and the RSS of Ray's processes."""
    import ray

    t0 = time.monotonic()
    ray.init(address="local", num_cpus=os.cpu_count(), include_dashboard=False)
    t_init = time.monotonic() - t0
    ray.get(ray.remote(lambda: 1).remote())
    t_first = time.monotonic() - t0
    rss = _ray_rss_kib()
    ray.shutdown()
    return {"init_s": t_init, "first_result_s": t_first, **rss}


def _ray_rss_kib() -> dict:
    """Sums VmRSS over this driver's descendants (Ray's raylet, GCS, workers...), from /proc (Linux)."""
    children = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(pid))
    total, count, stack = 0, 0, list(children.get(os.getpid(), []))
    while stack:
        pid = stack.pop()
        stack += children.get(pid, [])
        try:
            with open(f"/proc/{pid}/status") as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        total += int(line.split()[1])
                        count += 1
        except OSError:
            continue
    with open(f"/proc/{os.getpid()}/status") as f:
        driver = next(int(l.split()[1]) for l in f if l.startswith("VmRSS:"))
    return {"ray_processes": count, "ray_rss_kib": total, "driver_rss_kib": driver}
