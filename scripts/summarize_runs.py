"""Summarises reproduction runs (scripts/reproduce_hopper2d.sh) as a Markdown
table: per seed and mean ± std (sample std, n−1) of HV, EU and both
sparsities under each evaluation protocol, plus wall time and steps/s from
the metrics log.

    python3 scripts/summarize_runs.py runs/hopper2d
"""

import json
import statistics
import sys
from pathlib import Path


def load(path):
    with open(path) as f:
        return json.load(f)


def log_lines(path):
    """Complete JSON lines of a metrics log (a run still writing may end mid-line)."""
    out = []
    with open(path) as f:
        for line in f:
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                pass
    return out


def fmt(values, scale):
    values = [v / scale for v in values]
    if len(values) < 2:
        return f"{values[0]:.3f}"
    return f"{statistics.mean(values):.3f} ± {statistics.stdev(values):.3f}"


def main():
    root = Path(sys.argv[1])
    seeds = sorted(p for p in root.iterdir() if p.is_dir() and p.name.startswith("seed"))
    rows = {}
    for protocol in ("paper", "authors"):
        per = []
        for s in seeds:
            f = s / f"eval_{protocol}.json"
            if f.exists():
                r = load(f)
                m = r["metrics"]
                per.append((s.name, m["hv"]["value"], m["eu"], m["sparsity_morl_baselines"],
                            m["sparsity_paper_app_b"], m["cardinality"], r["gamma"],
                            len(r["preferences"]), r["episodes_per_preference"]))
        rows[protocol] = per
    print("| protocol | seed | HV (×10⁵) | EU (×10²) | SP morl-baselines (×10²) | SP App. B (×10²) | front points |")
    print("|---|---|---|---|---|---|---|")
    for protocol, per in rows.items():
        for name, hv, eu, sp, spb, card, gamma, n, k in per:
            print(f"| {protocol} (γ {gamma}, {n} ω × {k}) | {name} | {hv / 1e5:.3f} | {eu / 1e2:.3f} | {sp / 1e2:.3f} | {spb / 1e2:.3f} | {card} |")
        if per:
            print(f"| **{protocol}** | **mean ± std** | **{fmt([p[1] for p in per], 1e5)}** | **{fmt([p[2] for p in per], 1e2)}** "
                  f"| {fmt([p[3] for p in per], 1e2)} | {fmt([p[4] for p in per], 1e2)} | {statistics.mean(p[5] for p in per):.1f} |")
    print()
    print("| seed | steps | wall (s) | steps/s | rollout (s) | update (s) |")
    print("|---|---|---|---|---|---|")
    for s in seeds:
        m = s / "metrics.jsonl"
        if m.exists():
            l = log_lines(m)[-1]
            print(f"| {s.name} | {l['steps']} | {l['seconds']:.0f} | {l['steps']/l['seconds']:.0f} | "
                  f"{l['rollout_seconds']:.0f} | {l['update_seconds']:.0f} |")

    print()
    print("Training-time evaluation (32 energy ω × 1 episode, paper protocol), HV ×10⁵:")
    print()
    curves = {s.name: [(l["steps"], l["eval_hv"]) for l in log_lines(s / "metrics.jsonl")
                       if l.get("eval_hv") is not None] for s in seeds if (s / "metrics.jsonl").exists()}
    steps = sorted({st for c in curves.values() for st, _ in c})
    print("| steps | " + " | ".join(curves) + " |")
    print("|---|" + "---|" * len(curves))
    for st in steps:
        cells = [next((f"{hv / 1e5:.3f}" for s2, hv in c if s2 == st), "") for c in curves.values()]
        print(f"| {st} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
