#!/usr/bin/env bash
# Run an rki demo (sets the workspace up on first use).
#   ./run.sh              the main demo
#   ./run.sh --help       what it can run
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

usage() {
  cat <<'TXT'
usage: ./run.sh [COMMAND] [ARGS...]

commands:
  (none), demo     the main demo: the topology node and a route client, two processes,
                   exchange the lecture building's rki_msgs/TopoGraph and answer the
                   rki_msgs/PlanRoute request Room23 -> Room12, then stop
  launch FILE      start a node set from a YAML launch file (rki_launch FILE [--single-process] ...)
  node NAME [ARGS] start one node by its executable name, e.g. ./run.sh node topology_node
  bench [NAME]     run benchmark bench/NAME.py (all when NAME is omitted); results in bench/results/
  setup            only set the workspace up (scripts/setup.sh; --force redoes every step)
  --help           this text
TXT
  if [[ -d bench ]]; then
    echo; echo "benchmarks:"; for b in bench/*.py; do [[ "$(basename "$b")" == _* ]] || echo "  $(basename "$b" .py)"; done
  fi
}

cmd="${1:-demo}"
case "$cmd" in
  -h|--help|help) usage; exit 0 ;;
esac
if [[ "$cmd" == "setup" ]]; then shift; exec scripts/setup.sh "$@"; fi
scripts/setup.sh
source scripts/env.sh
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"

case "$cmd" in
  demo)
    shift || true
    exec rki_launch src/rki_sim_bridge/launch/route_demo.yaml "$@" ;;
  launch)
    shift; [[ $# -ge 1 ]] || { usage >&2; exit 2; }
    exec rki_launch "$@" ;;
  node)
    shift; [[ $# -ge 1 ]] || { usage >&2; exit 2; }
    exe="$1"; shift
    command -v "$exe" >/dev/null || { echo "run.sh: no node executable '$exe' in .venv/bin" >&2; exit 2; }
    exec "$exe" "$@" ;;
  bench)
    shift
    if [[ $# -ge 1 ]]; then
      [[ -f "bench/$1.py" ]] || { echo "run.sh: no benchmark '$1' (see ./run.sh --help)" >&2; exit 2; }
      name="$1"; shift
      exec python "bench/$name.py" "$@"
    fi
    rc=0
    for b in bench/*.py; do [[ "$(basename "$b")" == _* ]] || python "$b" || rc=1; done
    exit $rc ;;
  *)
    echo "run.sh: unknown command '$cmd'" >&2; usage >&2; exit 2 ;;
esac
