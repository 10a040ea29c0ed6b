#!/usr/bin/env bash
# Run every test of the rki workspace (sets the workspace up on first use).
# Extra arguments go to pytest, e.g. ./test.sh -k topology -x
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
scripts/setup.sh
source scripts/env.sh
set +e
python -m pytest "$@"
rc=$?
set -e
if [[ $rc -eq 5 ]]; then
  echo "test.sh: pytest collected no tests; that is a failure, not a pass" >&2
  exit 1
fi
exit $rc
