#!/usr/bin/env bash
# Set up the rki workspace: a virtual environment in .venv with the pinned
# ROS 2 Jazzy wheels and Python packages, the rki_msgs interfaces built and
# installed into it, and the Python packages installed in editable mode.
#
# Usage: scripts/setup.sh [--force]
#
# Every step records a stamp (a hash of its inputs) only when it succeeded, so
# a second call skips what is done and an interrupted or failed call is
# repaired by the next one. --force redoes every step. RKI_PYTHON chooses the
# interpreter the venv is made from (default: python3, must be >= 3.11).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
STAMPS="$ROOT/build/setup-stamps"
STEP_ORDER=(venv pip repair msgs packages verify)
LOGS="$ROOT/build/setup-logs"
PY_PACKAGES=(rki_mobile rki_manipulator rki_sim_bridge)
FORCE=0
[[ "${1:-}" == "--force" ]] && FORCE=1

say() { printf '[setup] %s\n' "$*"; }
die() { printf '[setup] FAILED: %s\n' "$*" >&2; exit 1; }

hash_files() {  # hash of the given files' contents (and names), order-stable
  (cd "$ROOT" && for f in "$@"; do printf '%s\n' "$f"; cat "$f"; done) | sha256sum | cut -c1-16
}

# Run one step: NAME KEY DESCRIPTION FUNCTION. Skipped when its stamp holds KEY.
run_step() {
  local name="$1" key="$2" what="$3" fn="$4"
  if [[ $FORCE -eq 0 && -f "$STAMPS/$name" && "$(cat "$STAMPS/$name")" == "$key" ]]; then
    return 0
  fi
  say "$what ..."
  mkdir -p "$LOGS"
  # This step and every later one are redone.
  local later=0 s
  for s in "${STEP_ORDER[@]}"; do
    [[ "$s" == "$name" ]] && later=1
    [[ $later -eq 1 ]] && rm -f "$STAMPS/$s"
  done
  rm -f "$STAMPS/complete"
  local t0=$SECONDS
  local rc
  set +e
  ( set -e; "$fn" ) >"$LOGS/$name.log" 2>&1
  rc=$?
  set -e
  if [[ $rc -ne 0 ]]; then
    printf "\n----- last lines of %s -----\n" "$LOGS/$name.log" >&2
    tail -n 25 "$LOGS/$name.log" >&2
    die "step '$name' ($what). The full log is $LOGS/$name.log; fix the cause and run the command again (scripts/setup.sh --force redoes every step)."
  fi
  mkdir -p "$STAMPS"
  printf '%s' "$key" >"$STAMPS/$name"
  say "  done in $((SECONDS - t0)) s"
}

# ---------------------------------------------------------------- steps
PYTHON="${RKI_PYTHON:-python3}"
command -v "$PYTHON" >/dev/null || die "no '$PYTHON' on PATH; install Python >= 3.11 or set RKI_PYTHON"
"$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
  || die "$("$PYTHON" --version 2>&1) is too old: rki needs Python >= 3.11 (set RKI_PYTHON)"
PYVER="$("$PYTHON" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"

step_system_tools() {  # not a stamped step: cheap enough to check every time
  local missing=()
  command -v cmake >/dev/null || missing+=(cmake)
  command -v g++ >/dev/null || missing+=(g++)
  command -v ninja >/dev/null || missing+=(ninja-build)
  [[ ${#missing[@]} -eq 0 ]] && { echo "cmake, g++ and ninja present"; return 0; }
  echo "missing: ${missing[*]}"
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y "${missing[@]}"
  else
    echo "install them with: sudo apt-get install ${missing[*]}"; return 1
  fi
}

step_venv() {
  rm -rf "$VENV"
  "$PYTHON" -m venv "$VENV"
  "$VENV/bin/python" -c 'import sys; print(sys.version)'
}

step_pip() {
  "$VENV/bin/python" -m pip install --disable-pip-version-check \
    -r "$ROOT/requirements.txt" -c "$ROOT/constraints.txt"
}

step_repair() {
  "$VENV/bin/python" "$ROOT/scripts/repair_ros_wheels.py" "$VENV"
}

step_msgs() {
  local build="$ROOT/build/rki_msgs"
  rm -rf "$build"
  export AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV" PATH="$VENV/bin:$PATH"
  cmake -S "$ROOT/src/rki_msgs" -B "$build" -G Ninja \
    -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
    -DCMAKE_INSTALL_PREFIX="$VENV" -DPython3_EXECUTABLE="$VENV/bin/python3"
  cmake --build "$build" -j "$(nproc)"
  cmake --install "$build"
}

step_packages() {
  local args=()
  for p in "${PY_PACKAGES[@]}"; do args+=(-e "$ROOT/src/$p"); done
  "$VENV/bin/python" -m pip install --disable-pip-version-check --no-deps --no-build-isolation "${args[@]}"
  # What an ament_python install puts into share/ (setup.py data_files), which an
  # editable install leaves out: the ament index marker, package.xml, and the
  # config and launch folders (linked, so edits in src/ are live).
  local p d
  for p in "${PY_PACKAGES[@]}"; do
    mkdir -p "$VENV/share/ament_index/resource_index/packages" "$VENV/share/$p"
    cp "$ROOT/src/$p/resource/$p" "$VENV/share/ament_index/resource_index/packages/$p"
    cp "$ROOT/src/$p/package.xml" "$ROOT/src/$p/README.md" "$VENV/share/$p/"
    for d in config launch; do
      [[ -d "$ROOT/src/$p/$d" ]] && ln -sfn "$ROOT/src/$p/$d" "$VENV/share/$p/$d"
    done
  done
}

step_verify() {
  AMENT_PREFIX_PATH="$VENV" "$VENV/bin/python" - <<'PY'
import importlib
for name in ("rclpy", "rki_msgs.msg", "rki_msgs.srv", "numpy", "pinocchio", "mcap", "rosbags",
             "rki_mobile", "rki_manipulator", "rki_sim_bridge"):
    importlib.import_module(name)
    print("import ok:", name)
from rki_msgs.msg import LineMap
from rki_msgs.srv import PlanRoute
from rclpy.serialization import serialize_message
assert serialize_message(LineMap()), "rki_msgs type support does not serialize"
print("rki_msgs type support ok:", PlanRoute.Request.__name__)
PY
}

# ---------------------------------------------------------------- main
mkdir -p "$ROOT/build"
exec 9>"$ROOT/build/setup.lock"
if command -v flock >/dev/null; then flock 9; fi

T0=$SECONDS
if [[ $FORCE -eq 0 && -f "$STAMPS/complete" && -x "$VENV/bin/python" ]]; then
  KEY_ALL="$(hash_files requirements.txt constraints.txt scripts/setup.sh scripts/repair_ros_wheels.py \
    $(cd "$ROOT" && ls src/rki_msgs/CMakeLists.txt src/rki_msgs/package.xml src/rki_msgs/msg/* src/rki_msgs/srv/* \
      src/*/setup.py src/*/setup.cfg src/*/package.xml 2>/dev/null | sort))-$PYVER"
  [[ "$(cat "$STAMPS/complete")" == "$KEY_ALL" ]] && exit 0
fi

K_VENV="$PYVER-$("$PYTHON" -c 'import sys; print(sys.executable)' | sha256sum | cut -c1-8)"
# A venv whose interpreter is gone or broken is made anew.
if [[ -f "$STAMPS/venv" ]] && ! "$VENV/bin/python" -c '' 2>/dev/null; then rm -f "$STAMPS/venv"; fi
K_PIP="$K_VENV-$(hash_files requirements.txt constraints.txt)"
K_REPAIR="$K_PIP-$(hash_files scripts/repair_ros_wheels.py)"
K_MSGS="$K_REPAIR-$(hash_files $(cd "$ROOT" && ls src/rki_msgs/CMakeLists.txt src/rki_msgs/package.xml src/rki_msgs/msg/* src/rki_msgs/srv/* | sort))"
K_PKGS="$K_PIP-$(hash_files scripts/setup.sh $(cd "$ROOT" && ls src/*/setup.py src/*/setup.cfg src/*/package.xml | sort))"
K_VERIFY="$K_MSGS-$K_PKGS"

# The system tools are checked on every full pass (a few milliseconds).
if ! step_system_tools >/dev/null 2>&1; then
  say "(1/7) installing missing system tools (cmake, g++, ninja) ..."
  step_system_tools || die "step 'system_tools': install cmake, g++ and ninja (Debian: apt-get install cmake g++ ninja-build) and run again"
fi
run_step venv "$K_VENV" "(2/7) creating the virtual environment .venv (Python $PYVER)" step_venv
run_step pip "$K_PIP" "(3/7) installing the pinned ROS 2 Jazzy wheels and Python packages (requirements.txt; about a minute on first use)" step_pip
run_step repair "$K_REPAIR" "(4/7) repairing the build-machine include paths in the ROS wheels' CMake exports" step_repair
run_step msgs "$K_MSGS" "(5/7) building and installing the rki_msgs interfaces into .venv" step_msgs
run_step packages "$K_PKGS" "(6/7) installing rki_mobile, rki_manipulator, rki_sim_bridge (editable)" step_packages
run_step verify "$K_VERIFY" "(7/7) verifying that everything imports" step_verify

KEY_ALL="$(hash_files requirements.txt constraints.txt scripts/setup.sh scripts/repair_ros_wheels.py \
  $(cd "$ROOT" && ls src/rki_msgs/CMakeLists.txt src/rki_msgs/package.xml src/rki_msgs/msg/* src/rki_msgs/srv/* \
    src/*/setup.py src/*/setup.cfg src/*/package.xml 2>/dev/null | sort))-$PYVER"
printf '%s' "$KEY_ALL" >"$STAMPS/complete"
if (( SECONDS - T0 > 1 )); then say "workspace ready in $((SECONDS - T0)) s (.venv)"; fi
