#!/usr/bin/env bash
# Interleaved (run it on a quiet machine): raw Python vs the bridge with default (spinning) and blocking reads.
# Writes one line per measurement; docs/BENCHMARKS.md §6 records a run.
# Needs: cargo build --release -p d3po-train, bash scripts/setup-python.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
B=target/release/d3po-train
sps() { python3 -c 'import json,sys; print(round(json.loads(sys.stdin.read().strip().splitlines()[-1])["steps_per_second"]))'; }
NOSPIN="--option bridge_spin_us=0 --option bridge_worker_spin_us=0"
for round in 1 2 3; do
  echo "round $round $(date +%T) load $(cut -d' ' -f1 /proc/loadavg)"
  echo "  hopper raw 1 process: $(.venv/bin/python scripts/bench_python_env.py mo-hopper-2obj-v5 --steps 20000 2>/dev/null | sps)"
  a=$(mktemp); b=$(mktemp)
  .venv/bin/python scripts/bench_python_env.py mo-hopper-2obj-v5 --steps 20000 2>/dev/null >$a & .venv/bin/python scripts/bench_python_env.py mo-hopper-2obj-v5 --steps 20000 2>/dev/null >$b; wait
  echo "  hopper raw 2 processes at once (sum): $(( $(sps <$a) + $(sps <$b) ))"; rm -f $a $b
  echo "  hopper bridge 1 env 1 worker default: $($B env bench gym:mo-hopper-2obj-v5 --envs 1 --steps 20000 --option bridge_workers=1 2>/dev/null | sps)"
  echo "  hopper bridge 1 env 1 worker blocking: $($B env bench gym:mo-hopper-2obj-v5 --envs 1 --steps 20000 --option bridge_workers=1 $NOSPIN 2>/dev/null | sps)"
  echo "  hopper bridge 4 envs 2 workers default: $($B env bench gym:mo-hopper-2obj-v5 --envs 4 --steps 40000 2>/dev/null | sps)"
  echo "  hopper bridge 4 envs 2 workers blocking: $($B env bench gym:mo-hopper-2obj-v5 --envs 4 --steps 40000 $NOSPIN 2>/dev/null | sps)"
  echo "  dst raw: $(.venv/bin/python scripts/bench_python_env.py deep-sea-treasure-v0 --steps 100000 2>/dev/null | sps)"
  echo "  dst bridge 1 worker default: $($B env bench gym:deep-sea-treasure-v0 --envs 1 --steps 50000 --option bridge_workers=1 2>/dev/null | sps)"
  echo "  dst bridge 1 worker blocking: $($B env bench gym:deep-sea-treasure-v0 --envs 1 --steps 50000 --option bridge_workers=1 $NOSPIN 2>/dev/null | sps)"
done
for o in "" "$NOSPIN"; do
  rm -rf /tmp/tr-b
  echo "train 40k paper preset ${o:-default}: $($B train --env gym:mo-hopper-2obj-v5 --steps 40000 --preset paper --set eval_every=0 --out /tmp/tr-b $o 2>&1 | grep '^done')"
done
