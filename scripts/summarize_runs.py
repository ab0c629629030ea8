"""Summarises reproduction runs (scripts/reproduce.sh, scripts/reproduce_hopper2d.sh) as
Markdown tables: per seed, then mean ± sample std (n−1) and a 95 % t-interval of the
mean, of HV, EU and both sparsities under each evaluation protocol (the final
model.d3po of each seed), then wall time and steps/s from the metrics log, then the
training-time evaluation curve.

    python3 scripts/summarize_runs.py OUT_DIR [--hv-scale 1e31] [--eu-scale 1e3]
    python3 scripts/summarize_runs.py --compare DIR1 DIR2 ...   # one row per run set

Scales default to the power of ten of the paper's table for the env in
OUT_DIR/command.txt (or of the mean). Standard library only.
"""

import argparse
import json
import math
import statistics
from pathlib import Path

# Two-sided 95 % Student t quantiles, by degrees of freedom.
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}
# The paper's table units (HV, EU) per env id.
PAPER_SCALES = {
    "building-9d": (1e31, 1e3),
    "minecart-v0": (1e2, 1e-1),
    "mo-lunar-lander-v3": (1e9, 1e1),
    "mo-hopper-2obj-v5": (1e5, 1e2),
    "mo-hopper-v5": (1e7, 1e2),
    "mo-ant-2obj-v5": (1e5, 1e2),
    "mo-ant-v5": (1e7, 1e2),
    "mo-humanoid-v5": (1e5, 1e2),
}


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


def stats(values):
    """(mean, sample std, 95 % half-width) — std and interval None for one value."""
    m = statistics.mean(values)
    if len(values) < 2:
        return m, None, None
    s = statistics.stdev(values)
    return m, s, T95.get(len(values) - 1, 1.96) * s / math.sqrt(len(values))


def fmt(values, scale, digits=3):
    m, s, h = stats([v / scale for v in values])
    if s is None:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} ± {s:.{digits}f} [{m - h:.{digits}f}, {m + h:.{digits}f}]"


def env_of(root):
    cmd = root / "command.txt"
    if cmd.exists():
        for word in cmd.read_text().split():
            if word.startswith("env="):
                return word[4:]
    for s in seed_dirs(root):
        cfg = s / "config.json"
        if cfg.exists():
            return load(cfg).get("env")
    return None


def seed_dirs(root):
    return sorted((p for p in root.iterdir() if p.is_dir() and p.name.startswith("seed")),
                  key=lambda p: int(p.name[4:]) if p.name[4:].isdigit() else p.name)


def scale_label(x):
    e = round(math.log10(x))
    sup = str(e).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))
    return f"×10{sup}"


def protocol_rows(root, protocol):
    per = []
    for s in seed_dirs(root):
        f = s / f"eval_{protocol}.json"
        if f.exists():
            r = load(f)
            m = r["metrics"]
            per.append(dict(seed=s.name, hv=m["hv"]["value"], eu=m["eu"],
                            sp=m["sparsity_morl_baselines"], spb=m["sparsity_paper_app_b"],
                            card=m["cardinality"], gamma=r["gamma"],
                            n=len(r["preferences"]), k=r["episodes_per_preference"]))
    return per


def scales(root, args, per):
    env = env_of(root)
    hv_s, eu_s = PAPER_SCALES.get(env, (None, None))
    if args.hv_scale:
        hv_s = args.hv_scale
    if args.eu_scale:
        eu_s = args.eu_scale
    if hv_s is None and per:
        hv_s = 10 ** math.floor(math.log10(abs(statistics.mean(p["hv"] for p in per)) or 1))
    if eu_s is None and per:
        eu_s = 10 ** math.floor(math.log10(abs(statistics.mean(p["eu"] for p in per)) or 1))
    return hv_s or 1.0, eu_s or 1.0


def summary(root, args):
    first = protocol_rows(root, "paper") or protocol_rows(root, "authors")
    hv_s, eu_s = scales(root, args, first)
    print(f"HV {scale_label(hv_s)}, EU {scale_label(eu_s)}; mean ± std [95 % interval of the mean]")
    print()
    print("| protocol | seed | HV | EU | SP morl-baselines | SP App. B | front points |")
    print("|---|---|---|---|---|---|---|")
    for protocol in ("paper", "authors"):
        per = protocol_rows(root, protocol)
        for p in per:
            print(f"| {protocol} (γ {p['gamma']}, {p['n']} ω × {p['k']}) | {p['seed']} | {p['hv'] / hv_s:.3f} "
                  f"| {p['eu'] / eu_s:.3f} | {p['sp']:.4g} | {p['spb']:.4g} | {p['card']} |")
        if per:
            print(f"| **{protocol}** | **mean ± std** | **{fmt([p['hv'] for p in per], hv_s)}** "
                  f"| **{fmt([p['eu'] for p in per], eu_s)}** | {fmt([p['sp'] for p in per], 1, 4)} "
                  f"| {fmt([p['spb'] for p in per], 1, 4)} | {statistics.mean(p['card'] for p in per):.1f} |")
    untrained = [(s.name, load(s / "eval_untrained_paper.json")["metrics"]) for s in seed_dirs(root)
                 if (s / "eval_untrained_paper.json").exists()]
    if untrained:
        print()
        print("Untrained policy (model_initial.d3po), paper protocol:")
        print()
        print("| seed | HV | EU |")
        print("|---|---|---|")
        for name, m in untrained:
            print(f"| {name} | {m['hv']['value'] / hv_s:.3f} | {m['eu'] / eu_s:.3f} |")
        print(f"| **mean ± std** | {fmt([m['hv']['value'] for _, m in untrained], hv_s)} "
              f"| {fmt([m['eu'] for _, m in untrained], eu_s)} |")
    print()
    print("| seed | steps | wall (s) | steps/s | rollout (s) | update (s) | initial HV (32 ω) | best training-time HV (32 ω) |")
    print("|---|---|---|---|---|---|---|---|")
    for s in seed_dirs(root):
        m = s / "metrics.jsonl"
        if not m.exists():
            continue
        lines = log_lines(m)
        if not lines:
            continue
        last = lines[-1]
        init = s / "eval_initial.json"
        init_hv = f"{load(init)['metrics']['hv']['value'] / hv_s:.3f}" if init.exists() else ""
        evals = [l["eval_hv"] for l in lines if l.get("eval_hv") is not None]
        best = f"{max(evals) / hv_s:.3f}" if evals else ""
        print(f"| {s.name} | {last['steps']} | {last['seconds']:.0f} | {last['steps'] / last['seconds']:.0f} | "
              f"{last['rollout_seconds']:.0f} | {last['update_seconds']:.0f} | {init_hv} | {best} |")
    print()
    print(f"Training-time evaluation (32 energy ω × 1 episode, paper protocol), HV {scale_label(hv_s)}:")
    print()
    curves = {s.name: [(l["steps"], l["eval_hv"]) for l in log_lines(s / "metrics.jsonl")
                       if l.get("eval_hv") is not None]
              for s in seed_dirs(root) if (s / "metrics.jsonl").exists()}
    steps = sorted({st for c in curves.values() for st, _ in c})
    print("| steps | " + " | ".join(curves) + " |")
    print("|---|" + "---|" * len(curves))
    for st in steps:
        cells = [next((f"{hv / hv_s:.3f}" for s2, hv in c if s2 == st), "") for c in curves.values()]
        print(f"| {st} | " + " | ".join(cells) + " |")


def compare(roots, args):
    """One row per run set (e.g. the variants of an ablation), both protocols."""
    first = next((protocol_rows(r, "paper") for r in roots if protocol_rows(r, "paper")), [])
    hv_s, eu_s = scales(roots[0], args, first)
    print(f"HV {scale_label(hv_s)}, EU {scale_label(eu_s)}; mean ± std [95 % interval of the mean], final model.d3po")
    print()
    print("| run set | seeds | HV (paper) | EU (paper) | HV (authors) | EU (authors) | lowest HV (paper) | SP App. B (paper) | front points (paper) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in roots:
        p, a = protocol_rows(r, "paper"), protocol_rows(r, "authors")
        if not p:
            continue
        cells = [fmt([x["hv"] for x in p], hv_s), fmt([x["eu"] for x in p], eu_s),
                 fmt([x["hv"] for x in a], hv_s) if a else "", fmt([x["eu"] for x in a], eu_s) if a else "",
                 f"{min(x['hv'] for x in p) / hv_s:.3f}",
                 f"{statistics.mean(x['spb'] for x in p):.4g} ± {statistics.stdev(x['spb'] for x in p) if len(p) > 1 else 0:.2g}",
                 f"{statistics.mean(x['card'] for x in p):.1f}"]
        print(f"| {r.name} | {len(p)} | " + " | ".join(cells) + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--compare", action="store_true", help="one row per directory")
    ap.add_argument("--hv-scale", type=float)
    ap.add_argument("--eu-scale", type=float)
    args = ap.parse_args()
    if args.compare:
        compare(args.dirs, args)
    else:
        for d in args.dirs:
            summary(d, args)


if __name__ == "__main__":
    main()
