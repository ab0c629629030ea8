"""The sweep's table: one row per cell and report, from the runs' eval reports.

Every finished run of a cell counts (those of earlier sweeps included), read
from its `eval_paper.json` / `eval_authors.json` (the final model under each
protocol) and, where the run has them, `eval_best_paper.json` (`best.d3po`,
chosen on training-time evaluations: a labelled extra, never the result) and
`eval_untrained_paper.json` (the untrained policy): HV (`metrics.hv.value`),
EU, morl-baselines' sparsity and the number of front points. Written as `OUT/results.md` (for reading; failed runs listed
with their log's tail) and `OUT/results.csv` (full precision, for tools).
The front plot per cell is `d3po-train plot` over the cell's finished runs.
"""

from __future__ import annotations

import csv
import io
import json
import subprocess
from pathlib import Path

from . import stats
from .run import REPORTS, eval_path, resumed, state
from .spec import Cell, Run, Spec

METRICS = (("hv", "HV"), ("eu", "EU"), ("sp", "SP"), ("points", "front points"))
# What each report is, for the table's headings.
REPORT_TITLES = {
    "paper": "final model, protocol `paper`",
    "authors": "final model, protocol `authors`",
    "best_paper": "`best.d3po` (chosen on training-time evaluations, so optimistic), protocol `paper`",
    "untrained_paper": "the untrained policy (`model_initial.d3po`), protocol `paper`",
}
CSV_COLUMNS = (
    ["cell", "env", "preset", "variant", "grid", "report", "seeds_finished", "seeds_failed"]
    + [f"{m}_{s}" for m, _ in METRICS for s in ("mean", "std", "ci95_low", "ci95_high")]
    + ["seeds"]
)


def metric_values(report: dict) -> dict:
    m = report["metrics"]
    return {"hv": float(m["hv"]["value"]), "eu": float(m["eu"]),
            "sp": float(m["sparsity_morl_baselines"]), "points": float(m["cardinality"])}


def aggregate(spec: Spec, records: list[dict]) -> list[dict]:
    """One row per cell × report, cells in the spec's order; an extra report
    gets a row only where some finished run of the cell has it."""
    failed = {r["label"] for r in records if r["status"] == "failed"}
    by_cell: dict[str, list[Run]] = {}
    for r in spec.runs():
        by_cell.setdefault(r.cell.name, []).append(r)
    rows = []
    for cell in spec.cells:
        runs = by_cell[cell.name]
        finished = [r for r in runs if r.label not in failed and state(r) == "finished"]
        for report in REPORTS:
            having = [r for r in finished if eval_path(r, report).is_file()]
            if report not in ("paper", "authors") and not having:
                continue
            values = {m: [] for m, _ in METRICS}
            for r in having:
                got = metric_values(json.loads(eval_path(r, report).read_text()))
                for m in values:
                    values[m].append(got[m])
            row = {
                "cell": cell,
                "report": report,
                "seeds": [r.seed for r in having],
                "resumed": [r.seed for r in having if resumed(r)],
                "seeds_failed": sum(r.label in failed for r in runs),
            }
            for m, xs in values.items():
                row[m] = {
                    "mean": stats.mean(xs) if xs else None,
                    "std": stats.sample_std(xs),
                    "ci95": stats.bootstrap_mean_interval(xs),
                }
            rows.append(row)
    return rows


def plot_cells(spec: Spec, prefix: list[str]) -> list[dict]:
    """`plot` per cell with finished runs: OUT/<cell>/front_paper.svg and curves.svg. Returns the failures."""
    failures = []
    by_cell: dict[str, list[Run]] = {}
    for r in spec.runs():
        if state(r) == "finished":
            by_cell.setdefault(r.cell.name, []).append(r)
    for name, runs in by_cell.items():
        cmd = prefix + ["plot", *[str(r.dir) for r in runs], "--out", str(spec.out / name),
                        "--report", "eval_paper.json", "--front-name", "front_paper.svg"]
        try:
            p = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True)
            code, output = p.returncode, (p.stdout + p.stderr)
        except OSError as e:
            code, output = 127, f"cannot start {cmd[0]}: {e}"
        if code != 0:
            failures.append({"label": f"{name} (plot)", "step": "plot", "exit_code": code,
                             "message": f"plot exited with {code}", "log": None,
                             "log_tail": "\n".join(output.splitlines()[-30:])})
    return failures


def write(spec: Spec, rows: list[dict], failures: list[dict]):
    spec.out.mkdir(parents=True, exist_ok=True)
    _write_atomic(spec.out / "results.csv", to_csv(rows))
    _write_atomic(spec.out / "results.md", to_markdown(spec, rows, failures))


def to_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for row in rows:
        c: Cell = row["cell"]
        line = [c.name, c.env, c.preset, c.variant, json.dumps(dict(c.grid)), row["report"],
                len(row["seeds"]), row["seeds_failed"]]
        for m, _ in METRICS:
            s = row[m]
            lo, hi = s["ci95"] or (None, None)
            line += [_full(s["mean"]), _full(s["std"]), _full(lo), _full(hi)]
        line.append(" ".join(map(str, row["seeds"])))
        w.writerow(line)
    return buf.getvalue()


def to_markdown(spec: Spec, rows: list[dict], failures: list[dict]) -> str:
    out = [
        f"# Sweep results: {spec.out}",
        "",
        "Per cell (env × preset × grid point × variant) over its finished seeds: mean ± sample "
        f"std (ddof = 1) and the 95 % percentile bootstrap interval of the mean "
        f"({stats.BOOTSTRAP_RESAMPLES} resamples, seed {stats.BOOTSTRAP_SEED}) of the final "
        "model's HV and EU; SP (morl-baselines' sparsity) and front points as mean ± std. "
        "Full precision in results.csv; front plots and learning curves in each cell's directory.",
    ]
    for report in REPORTS:
        mine = [row for row in rows if row["report"] == report]
        if not mine:
            continue
        out += ["", f"## {REPORT_TITLES[report][0].upper()}{REPORT_TITLES[report][1:]}", "",
                "| cell | seeds ok / failed | HV mean ± std | HV 95 % CI | EU mean ± std | EU 95 % CI "
                "| SP | front points |",
                "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for row in mine:
            cells = [f"`{row['cell'].name}`", f"{len(row['seeds'])} / {row['seeds_failed']}"]
            for m, _ in METRICS:
                s = row[m]
                with_ci = m in ("hv", "eu")
                if s["mean"] is None:
                    cells += ["—", "—"] if with_ci else ["—"]
                    continue
                std = f" ± {_short(s['std'])}" if s["std"] is not None else ""
                cells.append(f"{_short(s['mean'])}{std}")
                if with_ci:
                    cells.append(f"[{_short(s['ci95'][0])}, {_short(s['ci95'][1])}]" if s["ci95"] else "—")
            out.append("| " + " | ".join(cells) + " |")
    split = sorted({f"`{row['cell'].name}/seed{seed}`" for row in rows for seed in row["resumed"]})
    if split:
        out += ["", "## Resumed runs", "",
                "Continued with `train --resume` (the results are those of an uninterrupted run; "
                "wall time and steps/s count only the last part): " + ", ".join(split) + "."]
    if failures:
        out += ["", f"## Failed ({len(failures)})"]
        for f in failures:
            where = f" — log: `{f['log']}`" if f.get("log") else ""
            out += ["", f"### `{f['label']}`: {f['step']}", "", f"{f['message']}{where}", "",
                    "```", f.get("log_tail") or "(no output)", "```"]
    return "\n".join(out) + "\n"


def _full(x) -> str:
    return "" if x is None else repr(x)


def _short(x: float) -> str:
    return f"{x:.4g}"


def _write_atomic(path: Path, text: str):
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)
