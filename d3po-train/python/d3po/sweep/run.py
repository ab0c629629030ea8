"""One run of a sweep: train, then evaluate the final model under both protocols.

This is what a Ray task executes, on whichever node Ray picks, so it uses the
standard library only and never raises: whatever goes wrong becomes a
failure record (exit code, the step, the log's tail) and the other runs go on.

A run directory is *finished* when `eval_paper.json` and `eval_authors.json`
exist in it (both written through a temporary and a rename, so a killed eval
leaves no half file). An unfinished directory with a `checkpoint.json` is
continued with `train --resume` (the checkpoint is the trainer's commit point,
see `d3po-train train --help`); one without is removed and trained from the
start. `sweep_run.json`, written first, records what the directory was made
for (env, preset, steps, seed, overrides, options): a directory made for
something else is never reused or deleted, it is reported as a failure.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from .spec import Run

PROTOCOLS = ("paper", "authors")
# Reports beside the final model's: (name, model file in the run directory,
# protocol). `best.d3po` is the model of the best training-time evaluation,
# so chosen on evaluations (a separate, labelled column, never the result);
# `model_initial.d3po` (written when `eval_every` > 0) is the untrained
# policy, the baseline a run must beat. Run before the two final-model
# evaluations, so a finished run has them too.
EXTRA_REPORTS = (("best_paper", "best.d3po", "paper"), ("untrained_paper", "model_initial.d3po", "paper"))
REPORTS = PROTOCOLS + tuple(name for name, _, _ in EXTRA_REPORTS)
RECORD = "sweep_run.json"
LOG_TAIL_LINES = 30
# How long a cancelled step may take to commit and exit before it is killed.
STOP_GRACE_S = 60


def cli_prefix() -> list[str]:
    """The d3po CLI: `D3PO_CLI` (shell-split) if set, else `python -m d3po` of this Python."""
    return explicit_cli() or [sys.executable, "-m", "d3po"]


def explicit_cli() -> list[str] | None:
    """`D3PO_CLI` shell-split, or None. The driver passes this to the tasks, so
    that without it each node runs its own Python's `-m d3po` (the driver's
    interpreter path need not exist on another node)."""
    env = os.environ.get("D3PO_CLI")
    return shlex.split(env) if env else None


def identity(run: Run) -> dict:
    """What a run directory is for; equal identities mean the same run."""
    c = run.cell
    return {
        "env": c.env,
        "preset": c.preset,
        "steps": c.steps,
        "seed": run.seed,
        "set": [[k, v] for k, v in c.overrides],
        "options": [[k, v] for k, v in c.options],
    }


def eval_path(run: Run, report: str) -> Path:
    """`eval_<report>.json`: a protocol's report of the final model, or an extra report."""
    return run.dir / f"eval_{report}.json"


def log_path(run: Run) -> Path:
    """Beside the run directory, so removing the directory keeps the log."""
    return run.dir.with_name(run.dir.name + ".log")


def resumed(run: Run) -> bool:
    """Whether the run was continued with `train --resume` in some sweep (its
    log, kept across sweeps, says so): its wall time and steps/s then count
    only the last part."""
    try:
        text = log_path(run).read_text()
    except OSError:
        return False
    return any(line.startswith("=== ") and f" resume {run.label}" in line for line in text.splitlines())


def state(run: Run) -> str:
    """`finished`, `resume`, `fresh` or `foreign:<why>` (a directory made for another run)."""
    d = run.dir
    if not d.exists():
        return "fresh"
    try:
        recorded = json.loads((d / RECORD).read_text())
    except FileNotFoundError:
        if d.is_dir() and not any(d.iterdir()):
            return "fresh"
        return f"foreign:{d} exists but has no {RECORD}: not made by a sweep; remove it or choose another out"
    except (OSError, ValueError) as e:
        return f"foreign:{d / RECORD} is unreadable ({e}); remove the directory to rerun it"
    if recorded != identity(run):
        return (
            f"foreign:{d} was made for another run ({json.dumps(recorded)}), "
            f"the spec now asks for {json.dumps(identity(run))}; remove it or choose another out"
        )
    if all(eval_path(run, p).is_file() for p in PROTOCOLS):
        return "finished"
    if (d / "checkpoint.json").is_file():
        return "resume"
    return "fresh"


def train_command(run: Run, prefix: list[str], resume: bool) -> list[str]:
    c = run.cell
    if resume:
        # Hyper-parameters, seed and options come from the checkpoint.
        return prefix + ["train", "--env", c.env, "--steps", str(c.steps), "--resume", str(run.dir),
                         "--threads", str(run.threads), "--quiet"]
    return (
        prefix
        + ["train", "--env", c.env, "--preset", c.preset, "--steps", str(c.steps), "--seed", str(run.seed)]
        + c.set_args()
        + c.option_args()
        + ["--out", str(run.dir), "--threads", str(run.threads), "--quiet"]
    )


def eval_command(run: Run, prefix: list[str], protocol: str, out: Path, model: str = "model.d3po") -> list[str]:
    return (
        prefix
        + ["eval", "--model", str(run.dir / model), "--env", run.cell.env]
        + run.cell.option_args()
        + ["--protocol", protocol, "--seed", str(run.seed), "--out", str(out), "--threads", str(run.threads)]
    )


def execute(run: Run, prefix: list[str] | None = None) -> dict:
    """Brings one run to finished with the CLI `prefix` (default `cli_prefix()`
    on this node); returns its record (never raises)."""
    prefix = prefix or cli_prefix()
    started = time.monotonic()
    record = {"label": run.label, "cell": run.cell.name, "seed": run.seed, "dir": str(run.dir)}
    log = log_path(run)
    try:
        st = state(run)
        if st == "finished":
            return record | {"status": "skipped", "seconds": 0.0}
        if st.startswith("foreign:"):
            return record | {"status": "failed", "step": "check", "exit_code": None,
                             "message": st.removeprefix("foreign:"), "log": None, "log_tail": ""}
        resume = st == "resume"
        if not resume:
            shutil.rmtree(run.dir, ignore_errors=True)
            run.dir.mkdir(parents=True)
            _write_atomic(run.dir / RECORD, json.dumps(identity(run), indent=1))
        # (name, command, (temporary, final) report, a model file the step needs).
        steps = [("train", train_command(run, prefix, resume), None, None)]
        for name, model, protocol in EXTRA_REPORTS:
            tmp = run.dir / f"eval_{name}.json.tmp"
            steps.append((f"eval {name}", eval_command(run, prefix, protocol, tmp, model),
                          (tmp, eval_path(run, name)), model))
        for p in PROTOCOLS:
            tmp = run.dir / f"eval_{p}.json.tmp"
            steps.append((f"eval {p}", eval_command(run, prefix, p, tmp), (tmp, eval_path(run, p)), None))
        with open(log, "a") as f:
            attempt_start = f.tell()
            f.write(f"=== {time.strftime('%Y-%m-%d %H:%M:%S')} {'resume' if resume else 'start'} {run.label}\n")
        for name, cmd, rename, needs in steps:
            # Decided when the step runs, after training: model_initial.d3po
            # exists only if the run evaluated during training.
            if needs and not (run.dir / needs).is_file():
                continue
            with open(log, "a") as f:
                f.write(f"$ {shlex.join(cmd)}\n")
                f.flush()
                code = _call(cmd, f)
            if code != 0:
                tail = _tail(log, attempt_start)
                last = tail.splitlines()[-1] if tail else ""
                return record | {"status": "failed", "step": name, "exit_code": code,
                                 "message": f"{name} exited with {_describe(code)}: {last}",
                                 "log": str(log), "log_tail": tail,
                                 "seconds": time.monotonic() - started}
            if rename:
                os.replace(*rename)
        return record | {"status": "finished", "seconds": time.monotonic() - started, "resumed": resume}
    except Exception as e:  # noqa: BLE001 - a task must not raise out of Ray
        return record | {"status": "failed", "step": "sweep", "exit_code": None,
                         "message": f"{type(e).__name__}: {e}", "log": str(log),
                         "log_tail": _tail(log, 0) if log.exists() else "",
                         "seconds": time.monotonic() - started}


def _call(cmd: list[str], log) -> int:
    """Runs one step with its output in the log; a missing program is exit code 127, as in a shell."""
    try:
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                preexec_fn=_die_with_parent)
    except OSError as e:
        log.write(f"cannot start {cmd[0]}: {e}\n")
        return 127
    try:
        # In short waits: Ray's cancellation is raised between Python
        # bytecodes, never inside one blocking wait.
        while True:
            try:
                return proc.wait(timeout=0.5)
            except subprocess.TimeoutExpired:
                continue
    except BaseException:
        # The task was cancelled (Ctrl-C of the sweep: Ray raises
        # KeyboardInterrupt here). SIGTERM lets `train` finish the update
        # under way and commit its checkpoint, so the next sweep resumes it.
        proc.terminate()
        try:
            proc.wait(timeout=STOP_GRACE_S)
        except subprocess.TimeoutExpired:
            proc.kill()
        raise


def _die_with_parent():
    """SIGTERM the step if its Ray worker dies without cancelling it (a
    crashed or killed worker), instead of an orphan training on (Linux only)."""
    if sys.platform.startswith("linux"):
        import ctypes

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def _describe(code: int) -> str:
    if code < 0:
        return f"signal {-code} ({signal.Signals(-code).name})" if -code in signal.valid_signals() else f"signal {-code}"
    return f"exit code {code}"


def _tail(log: Path, start: int) -> str:
    with open(log, errors="replace") as f:
        f.seek(start)
        lines = f.read().splitlines()
    return "\n".join(lines[-LOG_TAIL_LINES:])


def _write_atomic(path: Path, text: str):
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
