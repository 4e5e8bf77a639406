#!/usr/bin/env bash
# The README's demo command: set up .venv (once), build, run a demo swarm.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup_env.sh"
cd "$ROOT"
mkdir -p runs
exec "$VENV/bin/swarm-polar" sim --config config/aggregation.yaml --seeds 4 \
  --json runs/demo.json "$@"
