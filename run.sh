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
  (none), demo [--real-time] [--live] [LAUNCH ARGS]
                   the main demo: the simulated lecture building and the whole mobile
                   stack as separate nodes; the robot drives Room23 -> Corridor22 ->
                   Elevator2 -> Corridor1 -> Room12 past a box that is not on the map,
                   rides the elevator and builds its line map; progress while it runs,
                   a summary table at the end, a bag and a PNG in build/demo/mobile_<time>/
                   (2x real time; --real-time runs at 1x; --live adds the Foxglove live view
                   on ws://localhost:8765)
  arm              the KR-160-class arm on the lecture-style Cartesian path under each of
                   the five control structures (one run each, recorded); prints the
                   deviation table, writes bags and tool_deviation.png to build/demo/arm_<time>/
  coverage [--method boustrophedon] [--real-time] [--region NAME LAUNCH ARGS]
                   (another region than the Office needs a start in it, e.g. --region Storeroom
                   --set "mobile_sim.start_pose=[11,1.2,1.57]" --set "fusion.initial_pose=[11,1.2,1.57]")
                   Henrich & Graf coverage of the furnished office of the coverage world,
                   driven by the navigator; the unmapped chair is found in the scans and
                   the rest replanned; prints cells driven and the swept share of the free
                   area; bag and PNG in build/demo/coverage_<time>/ (3x real time, about 4.5 min)
  replay [BAG]     plays a golden bag (mobile_tour, coverage, arm; default all) or a bag directory recorded
                   like one into the nodes and the cores and compares their outputs with the
                   recorded ones, as the replay tests do
  route            the smallest demo: topology node and route client exchange the
                   lecture building's map and the route Room23 -> Room12
  launch FILE      start a node set from a YAML launch file (rki_launch FILE [--single-process] ...)
  node NAME [ARGS] start one node by its executable name, e.g. ./run.sh node topology_node
  bench [NAME]     run benchmark bench/NAME.py (all when NAME is omitted, then one table of every
                   figure against its target); results in bench/results/; "bench summary" prints
                   that table from the last results only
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
# A demo runs on a domain of its own (so two runs, or other nodes on 42, never meet) unless
# ROS_DOMAIN_ID is set; single nodes and launch files default to 42 so that they find each other.
user_domain="${ROS_DOMAIN_ID:-}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
# mobile_run LAUNCH SUPERVISOR OUT [LAUNCH ARGS]: run a recorded mobile demo set, plot its bag, exit with its code.
mobile_run() {
  local launch="$1" supervisor="$2" out="$3"; shift 3
  local rc=0
  rki_launch "$launch" --set "recorder.output=$out/bag" --set "$supervisor.summary_file=$out/summary.json" "$@" || rc=$?
  if [[ -f "$out/bag/metadata.yaml" ]]; then
    rki_bag_plot "$out/bag" --out "$out" 2>/dev/null | sed 's/^/run.sh: /' || echo "run.sh: plotting the bag failed" >&2
  fi
  echo "run.sh: bag $out/bag, summary $out/summary.json, picture $out/mobile_summary.png"
  exit $rc
}
own_domain() {
  if [[ -z "$user_domain" ]]; then export ROS_DOMAIN_ID=$((100 + RANDOM % 100)); fi
  echo "run.sh: ROS domain $ROS_DOMAIN_ID (set ROS_DOMAIN_ID to choose it, e.g. to watch with your own tools)"
}

case "$cmd" in
  demo)
    shift || true
    extra=()
    live=0
    for a in "$@"; do
      case "$a" in
        --real-time) extra+=(--set mobile_sim.speed_factor=1.0) ;;
        --live) live=1 ;;
        *) extra+=("$a") ;;
      esac
    done
    own_domain
    out="build/demo/mobile_$(date +%Y%m%d-%H%M%S)"
    mkdir -p "$out"
    echo "run.sh: main demo, output in $out/"
    launch=src/rki_sim_bridge/launch/mobile_demo.yaml
    if [[ $live -eq 1 ]]; then   # the same set plus the live view
      launch="$out/launch.yaml"
      python - "$launch" <<'PY'
import sys, yaml
spec = yaml.safe_load(open("src/rki_sim_bridge/launch/mobile_demo.yaml"))
spec["nodes"].append({"name": "foxglove_bridge", "executable": "foxglove_bridge_node", "parameters": {"use_sim_time": True}})
open(sys.argv[1], "w").write(yaml.safe_dump(spec, sort_keys=False))
PY
      echo "run.sh: live view: open Foxglove and connect to ws://localhost:8765 (display frame: map)"
    fi
    mobile_run "$launch" mobile_demo "$out" ${extra[@]+"${extra[@]}"} ;;
  arm)
    shift
    own_domain
    out="build/demo/arm_$(date +%Y%m%d-%H%M%S)"
    mkdir -p "$out"
    echo "run.sh: arm demo, output in $out/"
    rc=0
    for s in feedforward axis axis_feedforward decoupled linear_state; do
      echo "run.sh: structure $s"
      rki_launch src/rki_sim_bridge/launch/arm_demo.yaml --set "axis_control.structure=$s" \
        --set "arm_demo.summary_file=$out/$s.json" --set "recorder.output=$out/$s" "$@" 2>&1 | grep -E "\[arm_demo\]|\[launch\]|ERROR|FATAL" || true
      [[ -f "$out/$s.json" ]] || rc=1
    done
    python -m rki_sim_bridge.arm_report "$out" || rc=1
    echo "run.sh: bags $out/<structure>/, figures $out/<structure>.json and $out/tool_deviation.png"
    exit $rc ;;
  coverage)
    shift
    extra=()
    while [[ $# -gt 0 ]]; do
      case "$1" in
        --region) extra+=(--set "coverage_demo.region=$2"); shift 2 ;;
        --method) extra+=(--set "coverage_demo.method=$2"); shift 2 ;;
        --real-time) extra+=(--set mobile_sim.speed_factor=1.0); shift ;;
        *) extra+=("$1"); shift ;;
      esac
    done
    own_domain
    out="build/demo/coverage_$(date +%Y%m%d-%H%M%S)"
    mkdir -p "$out"
    echo "run.sh: coverage demo, output in $out/"
    mobile_run src/rki_sim_bridge/launch/coverage_demo.yaml coverage_demo "$out" ${extra[@]+"${extra[@]}"} ;;
  replay)
    shift
    replay_tests() {   # the replay tests of a golden bag
      case "$1" in
        mobile_tour) echo tests/test_replay_mobile_tour.py tests/test_replay_line_map.py ;;
        coverage) echo tests/test_replay_coverage.py ;;
        arm) echo tests/test_replay_arm.py ;;
      esac
    }
    if [[ $# -eq 0 ]]; then
      # shellcheck disable=SC2046
      exec python -m pytest $(replay_tests mobile_tour) $(replay_tests coverage) $(replay_tests arm) -v
    fi
    bag="$1"; shift
    # shellcheck disable=SC2046
    if [[ -n "$(replay_tests "$bag")" ]]; then exec python -m pytest $(replay_tests "$bag") -v "$@"; fi
    [[ -f "$bag/metadata.yaml" ]] || { echo "run.sh: '$bag' is neither a golden bag (mobile_tour, coverage, arm) nor a bag directory" >&2; exit 2; }
    kind=$(python -c "
import sys
from rki_sim_bridge.bags import Bag
t = Bag(sys.argv[1]).topics
print('arm' if '/axis_control_state' in t else 'coverage' if '/coverage_path' in t
      else 'mobile_tour' if '/odometry/filtered' in t or '/odom' in t else '')" "$bag")
    [[ -n "$kind" ]] || { echo "run.sh: '$bag' has none of the arm's, the coverage run's or the mobile tour's topics" >&2; exit 2; }
    echo "run.sh: replaying $bag as a $kind bag"
    export "RKI_REPLAY_$(echo "$kind" | tr a-z A-Z)=$(cd "$bag" && pwd)"
    # shellcheck disable=SC2046
    exec python -m pytest $(replay_tests "$kind") -v "$@" ;;
  route)
    shift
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
    if [[ "${1:-}" == "summary" ]]; then exec python bench/_summary.py; fi
    if [[ $# -ge 1 ]]; then
      [[ -f "bench/$1.py" ]] || { echo "run.sh: no benchmark '$1' (see ./run.sh --help)" >&2; exit 2; }
      name="$1"; shift
      exec python "bench/$name.py" "$@"
    fi
    rc=0
    for b in bench/*.py; do [[ "$(basename "$b")" == _* ]] || python "$b" || rc=1; done
    echo
    python bench/_summary.py || rc=1
    exit $rc ;;
  *)
    echo "run.sh: unknown command '$cmd'" >&2; usage >&2; exit 2 ;;
esac
