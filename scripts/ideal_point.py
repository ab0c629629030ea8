"""How far a learned front is from each objective's best: per objective, the best value over
the front and the return of the policy at the corner preference ω = e_i (when the evaluation's
preference set holds that corner, as the Riesz-energy sets do), mean ± std over the seeds.

    python3 scripts/ideal_point.py OUT_DIR [--protocol paper] [--names a,b,...] [--max v1,v2,...]

OUT_DIR is a scripts/reproduce.sh directory (seed*/eval_<protocol>.json). `--max` gives each
objective's physical maximum, to print the front's best as a fraction of it. Standard library only.
"""

import argparse
import json
import statistics
from pathlib import Path


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", type=Path)
    ap.add_argument("--protocol", default="paper")
    ap.add_argument("--names", help="comma-separated objective names")
    ap.add_argument("--max", help="comma-separated maximum of each objective")
    args = ap.parse_args()
    reports = [json.loads(p.read_text()) for p in sorted(args.dir.glob(f"seed*/eval_{args.protocol}.json"))]
    if not reports:
        raise SystemExit(f"no seed*/eval_{args.protocol}.json under {args.dir}")
    names = args.names.split(",") if args.names else None
    d = len(reports[0]["returns"][0])
    best = [[] for _ in range(d)]
    corner = [[] for _ in range(d)]
    for r in reports:
        front = r["front"]
        for i in range(d):
            best[i].append(max(p[i] for p in front))
        for w, ret in zip(r["preferences"], r["returns"]):
            hot = [k for k, x in enumerate(w) if x > 1.0 - 1e-9]
            if len(hot) == 1:
                corner[hot[0]].append(ret[hot[0]])
    maxima = [float(x) for x in args.max.split(",")] if args.max else None

    def ms(v):
        if not v:
            return "—"
        if len(v) == 1:
            return f"{v[0]:.1f}"
        return f"{statistics.mean(v):.1f} ± {statistics.stdev(v):.1f}"

    head = "| objective | best over the front | at ω = e_i |" + (" upper bound | best / bound |" if maxima else "")
    print(f"{len(reports)} seeds, protocol {args.protocol}")
    print()
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    for i in range(d):
        label = names[i] if names else f"objective {i}"
        row = f"| {label} | {ms(best[i])} | {ms(corner[i])} |"
        if maxima:
            row += f" {maxima[i]:.0f} | {statistics.mean(best[i]) / maxima[i]:.3f} |"
        print(row)


if __name__ == "__main__":
    main()
