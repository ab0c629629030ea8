"""Tests of `python -m d3po.sweep`.

The pure parts (spec checks, grid expansion, the bootstrap) run without Ray or
the CLI. `test_sweep_on_local_ray` runs a real 2-env × 2-seed sweep (DST and
fruit tree, 2048 steps) plus a cell that fails, on a local Ray, twice, then
resumes and restarts runs it made unfinished. It needs the d3po CLI:
`D3PO_CLI` (e.g. target/release/d3po-train) if set, else `python -m d3po`.

Run: PYTHONPATH=d3po-train/python D3PO_CLI=$PWD/target/release/d3po-train \
         python -m pytest d3po-train/python/tests/test_sweep.py
"""

from __future__ import annotations

import csv
import itertools
import json
import os
import re
import shlex
import statistics
import subprocess
import sys
from pathlib import Path

import pytest

from d3po.sweep import run as one_run
from d3po.sweep import stats
from d3po.sweep.spec import SpecError, parse

PACKAGE_ROOT = Path(__file__).resolve().parents[1]  # d3po-train/python

BASE = {"out": "o", "envs": ["deep-sea-treasure-v0"], "seeds": [0], "steps": 100}


def spec_with(**changes):
    table = dict(BASE)
    table.update(changes)
    return parse(table)


# --- grid expansion -------------------------------------------------------------


def test_grid_expansion_is_the_cartesian_product_with_variant_envs():
    envs = ["deep-sea-treasure-v0", "fruit-tree-v0"]
    presets = ["paper", "authors"]
    lrs, clips = [0.001, 0.0003], [0.1, 0.2]
    spec = spec_with(
        envs=envs, presets=presets, seeds={"first": 3, "count": 2},
        set={"eval_prefs": 8, "div_lambda": 0.01},
        grid={"lr": lrs, "clip": clips},
        variants=[{"name": "base"},
                  {"name": "no-div", "set": {"div_lambda": 0.0}, "envs": ["fruit-tree-v0"]}],
    )
    # Written out by hand: every combination, the variant only on fruit tree.
    expected = {}
    for env, preset, clip, lr in itertools.product(envs, presets, clips, lrs):
        for variant, div in (("base", 0.01), ("no-div", 0.0)):
            if variant == "no-div" and env != "fruit-tree-v0":
                continue
            name = f"{env}__{preset}__clip={clip}__lr={lr}__{variant}"
            expected[name] = (env, preset, {"eval_prefs": 8, "div_lambda": div, "lr": lr, "clip": clip})
    got = {c.name: (c.env, c.preset, dict(c.overrides)) for c in spec.cells}
    assert got == expected
    assert len(spec.cells) == 2 * 2 * 4 + 1 * 2 * 4
    runs = spec.runs()
    assert len(runs) == len(expected) * 2
    assert {r.seed for r in runs} == {3, 4}
    assert str(runs[0].dir) == f"o/{spec.cells[0].name}/seed3"


def test_cell_names_without_grid_or_variants_and_per_env_steps():
    spec = spec_with(envs=["deep-sea-treasure-v0", "fruit-tree-v0"],
                     steps={"deep-sea-treasure-v0": 10, "fruit-tree-v0": 20})
    assert [(c.name, c.steps) for c in spec.cells] == [
        ("deep-sea-treasure-v0__paper", 10), ("fruit-tree-v0__paper", 20)]


def test_command_line_of_a_run():
    spec = spec_with(set={"scalarization": "es", "hidden": [32, 32], "norm_obs": False, "lr": 1e-5},
                     options={"deep-sea-treasure-v0": {"float_state": True, "n": 3}})
    (run,) = spec.runs()
    cmd = one_run.train_command(run, ["CLI"], resume=False)
    assert cmd == ["CLI", "train", "--env", "deep-sea-treasure-v0", "--preset", "paper", "--steps", "100",
                   "--seed", "0", "--set", 'scalarization="es"', "--set", "hidden=[32, 32]",
                   "--set", "norm_obs=false", "--set", "lr=1e-05",
                   "--option", "float_state=true", "--option", "n=3",
                   "--out", "o/deep-sea-treasure-v0__paper/seed0", "--threads", "1", "--quiet"]
    assert one_run.train_command(run, ["CLI"], resume=True) == [
        "CLI", "train", "--env", "deep-sea-treasure-v0", "--steps", "100",
        "--resume", "o/deep-sea-treasure-v0__paper/seed0", "--threads", "1", "--quiet"]


def test_a_run_uses_the_cpus_ray_reserves_for_it_as_threads():
    (run,) = spec_with(cpus_per_run=2.5).runs()
    assert run.threads == 2
    train = one_run.train_command(run, ["CLI"], resume=False)
    evaluate = one_run.eval_command(run, ["CLI"], "paper", Path("e.json"))
    for cmd in (train, evaluate, one_run.train_command(run, ["CLI"], resume=True)):
        assert cmd[cmd.index("--threads") + 1] == "2", cmd
    # Not part of what the run is: a finished run is found again with
    # another cpus_per_run.
    (other,) = spec_with(cpus_per_run=1).runs()
    assert one_run.identity(run) == one_run.identity(other)


def test_cli_prefix_from_the_environment(monkeypatch):
    monkeypatch.setenv("D3PO_CLI", shlex.join(["/opt/my bin/d3po-train", "--x"]))
    assert one_run.cli_prefix() == ["/opt/my bin/d3po-train", "--x"]
    monkeypatch.delenv("D3PO_CLI")
    assert one_run.cli_prefix() == [sys.executable, "-m", "d3po"]


# --- spec errors name the key ---------------------------------------------------


@pytest.mark.parametrize("changes, message", [
    ({"env": ["x"]}, "unknown key(s) 'env'"),
    ({"envs": []}, "`envs` must be a non-empty list"),
    ({"envs": ["a", "a"]}, "`envs` lists a value twice"),
    ({"seeds": [0, -1]}, "`seeds`: -1"),
    ({"seeds": {"count": 0}}, "`seeds.count` must be at least 1"),
    ({"seeds": {"first": 0, "n": 2}}, "`seeds` as a table takes"),
    ({"steps": 0}, "`steps` must be a positive integer"),
    ({"steps": 1.5}, "`steps` must be a positive integer"),
    ({"steps": {"fruit-tree-v0": 5}}, "`steps`: 'fruit-tree-v0' not in `envs`"),
    ({"presets": ["papr"]}, "unknown preset 'papr'"),
    ({"cpus_per_run": 0}, "`cpus_per_run` must be a positive number"),
    ({"set": {"lr": float("nan")}}, "`set.lr`: nan is not a finite number"),
    ({"set": {"lr": {"a": 1}}}, "`set.lr`"),
    ({"grid": {"lr": []}}, "`grid.lr` must be a non-empty list"),
    ({"grid": {"lr": 0.1}}, "`grid.lr` must be a non-empty list"),
    ({"grid": {"lr": [1, 1]}}, "`grid.lr` lists a value twice"),
    ({"grid": {"lr": [1, 2]}, "set": {"lr": 3}}, "`grid.lr`: also in [set]"),
    ({"variants": [{"name": "a", "sett": {}}]}, "`variants[0]`: unknown key(s) 'sett'"),
    ({"variants": [{"set": {}}]}, "`variants[0].name`"),
    ({"variants": [{"name": "a/b"}]}, "`variants[0].name`"),
    ({"variants": [{"name": "a"}, {"name": "a"}]}, "`variants[1].name`: 'a' is used twice"),
    ({"variants": [{"name": "a", "envs": ["fruit-tree-v0"]}]}, "`variants[0].envs`: 'fruit-tree-v0' not in"),
    ({"grid": {"lr": [1, 2]}, "variants": [{"name": "a", "set": {"lr": 1}}]}, "`variants[0].set.lr`: also a grid key"),
    ({"options": {"fruit-tree-v0": {}}}, "`options.fruit-tree-v0`"),
    ({"options": {"deep-sea-treasure-v0": {"k": [1]}}}, "`options.deep-sea-treasure-v0.k`"),
    ({"grid": {"x": ["a/b", "a_b"]}}, "the same directory name"),
])
def test_spec_errors_name_the_key(changes, message):
    with pytest.raises(SpecError) as e:
        spec_with(**changes)
    assert message in str(e.value)


def test_missing_keys():
    for key in ("envs", "seeds", "steps", "out"):
        table = {k: v for k, v in BASE.items() if k != key}
        with pytest.raises(SpecError, match=f"`{key}` is missing"):
            parse(table)
    # --out stands in for `out`.
    assert str(parse({k: v for k, v in BASE.items() if k != "out"}, Path("cli")).out) == "cli"


def test_a_relative_out_is_this_directory(tmp_path, monkeypatch, capsys):
    # A Ray head started in another directory runs the tasks there: the
    # sweep hands them absolute paths (issue 29: every task wrote into the
    # head's runs/ and the table showed 0 / 0 seeds).
    from d3po.sweep import cli

    spec = tmp_path / "s.toml"
    spec.write_text('out = "rel/out"\nenvs = ["deep-sea-treasure-v0"]\nseeds = [0]\nsteps = 10\n')
    monkeypatch.chdir(tmp_path)
    assert cli.main([str(spec), "--dry-run"]) == 0
    printed = capsys.readouterr().out
    assert f"--out {tmp_path / 'rel/out/deep-sea-treasure-v0__paper/seed0'} " in printed, printed


def test_the_example_specs_parse():
    from d3po.sweep.spec import load

    documented = load(PACKAGE_ROOT / "examples" / "sweep_documented.toml")
    assert len(documented.cells) == 6 and len(documented.runs()) == 30
    small = load(PACKAGE_ROOT / "examples" / "sweep_small.toml")
    assert [c.name for c in small.cells] == ["deep-sea-treasure-v0__paper", "fruit-tree-v0__paper"]


# --- statistics -----------------------------------------------------------------


def test_sample_std_is_ddof_1():
    assert stats.sample_std([1.0, 2.0, 3.0, 4.0]) == pytest.approx(statistics.stdev([1, 2, 3, 4]))
    assert stats.sample_std([2.0, 4.0]) == pytest.approx(2**0.5)  # sqrt(((−1)² + 1²) / 1)
    assert stats.sample_std([5.0]) is None


def exact_bootstrap_quantile(xs, q):
    """The q-quantile of the exact bootstrap distribution of the mean: all n^n resamples, equally likely."""
    n = len(xs)
    means = sorted(sum(xs[i] for i in idx) / n for idx in itertools.product(range(n), repeat=n))
    # The smallest mean whose cumulative probability reaches q.
    k = next(i for i in range(len(means)) if (i + 1) / len(means) >= q)
    return means[k]


def test_bootstrap_interval_against_the_exact_bootstrap_distribution():
    # Two values: resampled means are a, (a+b)/2, b with probability 1/4, 1/2, 1/4,
    # so the 2.5 % and 97.5 % quantiles are a and b.
    assert stats.bootstrap_mean_interval([1.0, 3.0]) == (1.0, 3.0)
    # Four values (256 resamples, enumerated): the quantiles 2.5 % / 97.5 % are
    # 0.5 and 7.75, with over 1 % of probability on each side of them, which
    # 10 000 resamples resolve.
    xs = [0.0, 1.0, 2.0, 10.0]
    lo, hi = exact_bootstrap_quantile(xs, 0.025), exact_bootstrap_quantile(xs, 0.975)
    assert (lo, hi) == (0.5, 7.75)
    assert stats.bootstrap_mean_interval(xs) == (lo, hi)
    assert stats.bootstrap_mean_interval([2.5] * 5) == (2.5, 2.5)
    assert stats.bootstrap_mean_interval([2.5]) is None


def test_percentile_is_linear_interpolation():
    assert stats.percentile([0.0, 10.0], 0.25) == 2.5
    assert stats.percentile([1.0, 2.0, 4.0], 0.75) == 3.0
    assert stats.percentile([7.0], 0.9) == 7.0


# --- a real sweep on local Ray --------------------------------------------------

ENVS = ["deep-sea-treasure-v0", "fruit-tree-v0"]
GOOD = [f"{e}__paper__base" for e in ENVS]
BROKEN = "deep-sea-treasure-v0__paper__broken"


def sweep(spec_path: Path, *args) -> subprocess.CompletedProcess:
    """`python -m d3po.sweep` of the package this test imported (a checkout or an install)."""
    import d3po.sweep

    where = str(Path(d3po.sweep.__file__).resolve().parents[2])
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([where] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run([sys.executable, "-m", "d3po.sweep", str(spec_path), *args],
                          capture_output=True, text=True, env=env, timeout=600)


def counts(stderr: str) -> dict:
    """The counts of the last progress line, and how many runs were started."""
    last = [l for l in stderr.splitlines() if re.search(r"\| \d+/\d+ done", l)][-1]
    m = re.search(r"(\d+) finished, (\d+) skipped, (\d+) failed", last)
    started = sum(1 for l in stderr.splitlines() if l.startswith("[sweep] started "))
    return {"finished": int(m[1]), "skipped": int(m[2]), "failed": int(m[3]), "started": started}


def metrics_of(run_dir: Path, protocol: str):
    m = json.loads((run_dir / f"eval_{protocol}.json").read_text())["metrics"]
    return m["hv"]["value"], m["eu"]


def mtimes(out: Path) -> dict:
    return {str(p): p.stat().st_mtime_ns for p in out.rglob("*")
            if p.is_file() and "broken" not in str(p) and p.name not in ("results.md", "results.csv")
            and p.suffix != ".svg"}


def test_sweep_on_local_ray(tmp_path):
    cli = one_run.cli_prefix()
    try:
        p = subprocess.run(cli + ["env", "list"], capture_output=True, text=True)
        listed = p.stdout + p.stderr
    except OSError as e:
        listed = str(e)
    assert all(e in listed.split() for e in ENVS), \
        f"the d3po CLI {cli} does not list {ENVS} (set D3PO_CLI to a d3po-train binary): {listed[:300]}"
    out = tmp_path / "out"
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(f"""
out = "{out}"
envs = {json.dumps(ENVS)}
seeds = [0, 1]
steps = 2048
[set]
eval_prefs = 8
[[variants]]
name = "base"
[[variants]]
name = "broken"
envs = ["deep-sea-treasure-v0"]
set = {{ no_such_hyper_parameter = 1 }}
""")
    first = sweep(spec_path)
    assert first.returncode == 1, first.stderr
    assert counts(first.stderr) == {"finished": 4, "skipped": 0, "failed": 2, "started": 6}, first.stderr
    # The failure is reported with the CLI's own message, in the progress lines and results.md.
    assert "failed deep-sea-treasure-v0__paper__broken/seed0" in first.stderr
    md = (out / "results.md").read_text()
    assert "## Failed (2)" in md
    assert "## Resumed runs" not in md, "none was resumed"
    # Each with the tail of its log: the command, then train's error.
    tails = re.findall(r"```\n=== [^\n]*\n\$ [^\n]*--set no_such_hyper_parameter=1[^\n]*\n"
                       r"error: --set no_such_hyper_parameter=1: unknown hyper-parameter", md)
    assert len(tails) == 2, md

    # The table: one row per cell and report, numbers from the eval reports:
    # the final model under both protocols, and best.d3po under the paper's
    # (no untrained policy: these runs do not evaluate during training).
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [(r["cell"], r["report"]) for r in rows] == [
        (GOOD[0], "paper"), (GOOD[0], "authors"), (GOOD[0], "best_paper"),
        (BROKEN, "paper"), (BROKEN, "authors"),
        (GOOD[1], "paper"), (GOOD[1], "authors"), (GOOD[1], "best_paper")]
    for cell in GOOD:
        for s in (0, 1):
            report = json.loads((out / cell / f"seed{s}" / "eval_best_paper.json").read_text())
            assert report["protocol"]["name"] == "paper", report["protocol"]
            assert not (out / cell / f"seed{s}" / "eval_untrained_paper.json").exists()
    for row in rows:
        if row["cell"] == BROKEN:
            assert (row["seeds_finished"], row["seeds_failed"], row["hv_mean"]) == ("0", "2", "")
            continue
        assert (row["seeds_finished"], row["seeds_failed"], row["seeds"]) == ("2", "0", "0 1")
        hv, eu = zip(*(metrics_of(out / row["cell"] / f"seed{s}", row["report"]) for s in (0, 1)))
        for name, xs in (("hv", hv), ("eu", eu)):
            assert float(row[f"{name}_mean"]) == pytest.approx(statistics.mean(xs), rel=1e-12, abs=1e-12)
            assert float(row[f"{name}_std"]) == pytest.approx(statistics.stdev(xs), rel=1e-12, abs=1e-12)
            # Two seeds: the bootstrap interval is [min, max] (see the bootstrap test).
            assert (float(row[f"{name}_ci95_low"]), float(row[f"{name}_ci95_high"])) == (min(xs), max(xs))
        assert f"`{row['cell']}` | 2 / 0 |" in md
    for cell in GOOD:
        assert (out / cell / "front_paper.svg").is_file() and (out / cell / "curves.svg").is_file()

    # Again: the finished runs are skipped (no file of theirs touched), the broken ones retried.
    before = mtimes(out)
    second = sweep(spec_path)
    assert second.returncode == 1
    assert counts(second.stderr) == {"finished": 0, "skipped": 4, "failed": 2, "started": 2}, second.stderr
    assert mtimes(out) == before
    assert list(csv.DictReader((out / "results.csv").open())) == rows

    # Unfinished runs: one with its checkpoint (resumed: train has nothing left
    # to do, the evaluations are redone and give the same numbers), one without
    # (trained again from the start: training is deterministic, so the same
    # numbers again), and a directory the sweep did not make (left alone, failed).
    resumed, restarted = out / GOOD[0] / "seed0", out / GOOD[1] / "seed1"
    old = {d: [metrics_of(d, p) for p in one_run.PROTOCOLS] for d in (resumed, restarted)}
    for d in (resumed, restarted):
        for p in one_run.PROTOCOLS:
            (d / f"eval_{p}.json").unlink()
    (restarted / "checkpoint.json").unlink()
    stranger = out / BROKEN / "seed1"
    (stranger / one_run.RECORD).unlink()  # what the failed attempt left, minus the sweep's record
    (stranger / "mine.txt").write_text("not the sweep's")
    dry = sweep(spec_path, "--dry-run")
    assert f"{GOOD[0]}/seed0: resume" in dry.stdout and f"{GOOD[1]}/seed1: fresh" in dry.stdout, dry.stdout
    third = sweep(spec_path)
    assert third.returncode == 1
    assert counts(third.stderr) == {"finished": 2, "skipped": 2, "failed": 2, "started": 3}, third.stderr
    assert f"finished {GOOD[0]}/seed0 (resumed," in third.stderr
    assert "has no sweep_run.json: not made by a sweep" in third.stderr
    assert (stranger / "mine.txt").read_text() == "not the sweep's"
    for d in (resumed, restarted):
        assert [metrics_of(d, p) for p in one_run.PROTOCOLS] == old[d]
    assert "=== " in (resumed.parent / "seed0.log").read_text()


@pytest.mark.parametrize("stop", ["SIGINT", "SIGTERM"])
def test_interrupted_sweep_resumes_from_the_checkpoint(tmp_path, stop):
    """Ctrl-C (SIGINT) or SIGTERM of the sweep stops `train` through SIGTERM,
    which commits its checkpoint; the next sweep continues it with `train
    --resume` rather than from the start. (SIGTERM used to end the driver at
    once, and the trainings lost everything since their last evaluation.)"""
    import signal
    import time

    import d3po.sweep

    out = tmp_path / "out"
    spec_path = tmp_path / "spec.toml"
    # 300 epochs per update make each update ≈ 0.3–1 s, so the run (40
    # updates) is still training when the Ctrl-C, passed on through Ray's
    # cancellation, reaches it (with the default 10 epochs it finished first
    # on a fast machine: the whole run takes under a second).
    spec_path.write_text(
        f'out = "{out}"\nenvs = ["deep-sea-treasure-v0"]\nseeds = [0]\nsteps = 20480\n[set]\nepochs = 300\n')
    run_dir = out / "deep-sea-treasure-v0__paper" / "seed0"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(Path(d3po.sweep.__file__).resolve().parents[2])] + [p for p in [env.get("PYTHONPATH")] if p])
    # SIGINT back to its default in the child, in case this runs as a background job (ignored there).
    proc = subprocess.Popen([sys.executable, "-m", "d3po.sweep", str(spec_path)], env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    # Wait (polling, no time asserted) until a few updates are logged, then Ctrl-C.
    log = run_dir / "metrics.jsonl"
    while proc.poll() is None and not (log.is_file() and len(log.read_text().splitlines()) >= 2):
        time.sleep(0.2)
    assert proc.poll() is None, "the sweep ended before it could be interrupted: raise steps"
    signum = getattr(signal, stop)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 128 + signum, stderr
    checkpoint = json.loads((run_dir / "checkpoint.json").read_text())
    assert checkpoint["steps"] > 0, "train did not commit on the way out"
    assert "interrupted at step" in (run_dir.parent / "seed0.log").read_text()
    assert not (run_dir / "eval_paper.json").exists()
    before = log.read_text().splitlines()[: checkpoint["updates"]]

    again = sweep(spec_path)
    assert again.returncode == 0, again.stderr
    assert "finished deep-sea-treasure-v0__paper/seed0 (resumed," in again.stderr
    assert "## Resumed runs" in (out / "results.md").read_text()
    assert "`deep-sea-treasure-v0__paper/seed0`" in (out / "results.md").read_text().split("## Resumed runs")[1]
    # The committed updates' log lines are still the same bytes (a run started
    # over would have rewritten them, with other timings), and then one line
    # per update to the end, none twice.
    lines = log.read_text().splitlines()
    assert lines[: len(before)] == before and len(before) >= 1
    updates = [json.loads(l)["update"] for l in lines]
    assert updates == list(range(1, len(updates) + 1))
    assert updates[-1] * 512 >= 20480  # 4 envs × 128 steps per update (paper preset)
    assert (run_dir / "eval_paper.json").is_file() and (run_dir / "eval_authors.json").is_file()
