"""The command: `python -m d3po.sweep SPEC.toml [--address ADDR] [--out DIR] [--dry-run] [--max-parallel N]`.

Exit codes: 0 all runs finished, 1 some run (or a cell's plot) failed, after
the table is written; 2 a bad spec or command line, or no Ray; 130 interrupted
by Ctrl-C, 143 stopped by SIGTERM. Both stop the running trainings the same
way: each `train` gets SIGTERM, commits its checkpoint, and the next sweep
resumes it.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from . import on_ray, results
from . import run as one_run
from .spec import SpecError, load


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m d3po.sweep",
        description="Run a grid of d3po trainings (envs × seeds × presets × --set overrides) as Ray "
        "tasks, skip the finished ones, and write the table over cells (OUT/results.md, .csv).",
    )
    p.add_argument("spec", type=Path, help="the sweep spec (TOML)")
    p.add_argument("--address", help="an existing Ray cluster (e.g. ray://head:10001, which needs "
                   "`pip install 'ray[client]'`, or auto); default: a local Ray started for this sweep. "
                   "OUT must be on storage every node shares; a relative OUT is taken from this directory.")
    p.add_argument("--out", type=Path, help="output directory (overrides the spec's `out`)")
    p.add_argument("--dry-run", action="store_true",
                   help="list the runs, their state and commands; start nothing")
    p.add_argument("--max-parallel", type=int, metavar="N",
                   help="at most N runs at once (default: as many as the cluster's CPUs hold)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if args.max_parallel is not None and args.max_parallel < 1:
        print("error: --max-parallel must be at least 1", file=sys.stderr)
        return 2
    try:
        spec = load(args.spec, args.out)
    except SpecError as e:
        print(f"error: {args.spec}: {e}", file=sys.stderr)
        return 2
    # Tasks run in the workers' directories (a head started elsewhere has
    # its own): a relative OUT means this one's.
    spec.out = spec.out.absolute()
    runs = spec.runs()
    prefix = one_run.cli_prefix()
    if args.dry_run:
        dry_run(runs, prefix)
        return 0
    print(f"[sweep] {len(spec.cells)} cells × {len(spec.seeds)} seeds = {len(runs)} runs → {spec.out}",
          file=sys.stderr)
    try:
        records = on_ray.run_all(runs, spec.cpus_per_run, args.address, args.max_parallel,
                                 one_run.explicit_cli())
    except KeyboardInterrupt:
        print("[sweep] interrupted; the next sweep resumes the unfinished runs", file=sys.stderr)
        return 143 if on_ray.sigterm_received() else 130
    except on_ray.RayUnavailable as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    failures = [r for r in records if r["status"] == "failed"]
    failures += results.plot_cells(spec, prefix)
    rows = results.aggregate(spec, records)
    results.write(spec, rows, failures)
    n = {s: sum(r["status"] == s for r in records) for s in ("finished", "skipped", "failed")}
    print(f"[sweep] done: {n['finished'] + n['skipped']} of {len(runs)} runs finished ({n['finished']} now, "
          f"{n['skipped']} before), {n['failed']} failed; table: {spec.out / 'results.md'}, "
          f"{spec.out / 'results.csv'}", file=sys.stderr)
    for f in failures:
        print(f"[sweep] FAILED {f['label']}: {f['message']}", file=sys.stderr)
    return 1 if failures else 0


def dry_run(runs, prefix: list[str]):
    for r in runs:
        st = one_run.state(r)
        print(f"{r.label}: {st.replace('foreign:', 'cannot run: ')}")
        if st in ("fresh", "resume"):
            print("  " + shlex.join(one_run.train_command(r, prefix, st == "resume")))
            for name, model, protocol in one_run.EXTRA_REPORTS:
                cmd = one_run.eval_command(r, prefix, protocol, one_run.eval_path(r, name), model)
                print("  " + shlex.join(cmd) + f"   (if {model} exists)")
            for p in one_run.PROTOCOLS:
                print("  " + shlex.join(one_run.eval_command(r, prefix, p, one_run.eval_path(r, p))))
