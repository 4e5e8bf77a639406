#!/usr/bin/env bash
# The README's demo command: set up .venv (once), build, then run a 10-robot ROS 2 swarm
# (aggregation; world + metrics node + robot nodes), record it to runs/demo.mcap, replay it to
# runs/demo.rrd and print the final metrics. Extra options go to spawn_swarm.py.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup_env.sh"
cd "$ROOT"
mkdir -p runs
"$VENV/bin/python" scripts/spawn_swarm.py --params-file config/aggregation.yaml --with-world \
  --robots 10 --record runs/demo.mcap --force --json runs/demo.json "$@"
"$VENV/bin/python" -m swarm_polar replay runs/demo.mcap --save runs/demo.rrd
"$VENV/bin/python" -m swarm_polar inspect runs/demo.mcap
cat <<MSG

Look at the run:  $VENV/bin/rerun runs/demo.rrd
  (no display:    $VENV/bin/rerun runs/demo.rrd --serve-web, then open the printed address)
Batch engine, same experiment:  $VENV/bin/python -m swarm_polar sim --config config/aggregation.yaml
MSG
