#!/usr/bin/env bash
# Peers of `solve_all` on Dietmaier's platform, measured on this machine (docs/forward-kinematics.md).
#   bash crates/forward-kinematics/peers/run_peers.sh [TIMEOUT_SECONDS]
# Needs Singular (`apt-get install -y singular`) and, for the homotopy peers,
# `pip install pycontinuum==0.1.1` and `pip install bertini==2.0.0` (the versions of the doc's table);
# a missing tool is reported and skipped. SKIP_PYCONTINUUM=1 skips pycontinuum (it did not finish
# in 1 800 s). Not part of CI.
set -u
here="$(cd "$(dirname "$0")" && pwd)"
limit="${1:-900}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "== Singular: std of the 7-quadric Study system (exact rationals), timeout ${limit}s"
if command -v Singular >/dev/null; then
  python3 "$here/singular_fk.py" > "$tmp/fk.sing"
  Singular --version 2>&1 | head -1
  start=$(date +%s.%N)
  timeout "$limit" Singular -q "$tmp/fk.sing"
  status=$?
  end=$(date +%s.%N)
  echo "exit status $status, total wall time $(echo "$end - $start" | bc) s"
else
  echo "Singular not installed: skipped"
fi
echo "== homotopy peer (pycontinuum, total-degree homotopy), timeout ${limit}s"
if [ "${SKIP_PYCONTINUUM:-0}" = 1 ]; then
  echo "skipped (SKIP_PYCONTINUUM=1)"
elif python3 -c "import pycontinuum" 2>/dev/null; then
  timeout "$limit" python3 "$here/homotopy_peer.py"
  echo "exit status $?"
else
  echo "pycontinuum not installed: skipped"
fi
echo "== homotopy peer (Bertini 2, PyPI \`bertini\`, total-degree + Cauchy endgame), timeout ${limit}s"
if python3 -c "import bertini" 2>/dev/null; then
  timeout "$limit" python3 "$here/bertini_peer.py"
  echo "exit status $?"
else
  echo "bertini not installed: skipped"
fi
echo "== ours: cargo bench -p forward-kinematics --bench fk -- \"all 40 modes, Dietmaier\""
(cd "$here/../../.." && cargo bench -q -p forward-kinematics --bench fk -- "all 40 modes, Dietmaier" 2>&1 | grep -E "^all|time:")
