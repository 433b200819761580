#!/bin/sh
# Makes the committed reference solutions experiments/results/NAME/ with the project's own
# command, `longjump run NAME -o experiments/results/NAME`, from the committed inputs
# (experiments/NAME.toml, references/, subjects/). Each summary.json records the command and
# the code version (git describe) that made it.
#
#   scripts/make_results.sh [--check] [--threads N] [NAME ...]
#
# Without names: every experiment that has a committed result. --check solves into a
# temporary folder instead and compares status, objective and RMSE with the committed
# summary (exit 1 on a difference), leaving the committed files untouched. Exit 1 also when a
# solve does not converge; 2 on bad input (an unknown name or option: longjump's message).
set -eu
cd "$(dirname "$0")/.."
check=0
threads=2
names=""
while [ $# -gt 0 ]; do
  case "$1" in
    --check) check=1 ;;
    --threads)
      [ $# -ge 2 ] || { echo "make_results.sh: --threads needs a number" >&2; exit 2; }
      threads="$2"; shift ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    -*) echo "make_results.sh: unknown option $1" >&2; exit 2 ;;
    *) names="$names $1" ;;
  esac
  shift
done
[ -x build/longjump ] || { echo "make_results.sh: build/longjump missing (run scripts/setup.sh)" >&2; exit 2; }
if [ -z "$names" ]; then
  for d in experiments/results/*/; do names="$names $(basename "$d")"; done
fi
if [ "$check" = 0 ] && [ -n "$(git status --porcelain -- src CMakeLists.txt scripts experiments/*.toml references subjects data musclemodels 2>/dev/null)" ]; then
  echo "make_results.sh: uncommitted changes in the code or inputs; commit first so that the summaries name a clean code version" >&2
  exit 2
fi
status=0
scratch=""
if [ "$check" = 1 ]; then
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
fi
for n in $names; do
  if [ "$check" = 1 ] && [ ! -f "experiments/results/$n/summary.json" ]; then
    echo "make_results.sh: --check $n: no committed result (experiments/results/$n/summary.json) to compare with" >&2
    exit 2
  fi
  if [ "$check" = 1 ]; then
    out=$scratch/$n
  else
    out=experiments/results/$n
  fi
  echo "== $n -> $out"
  rc=0
  build/longjump run "$n" --threads "$threads" -o "$out" --quiet || rc=$?
  if [ "$rc" = 3 ]; then
    echo "make_results.sh: $n did not converge (its earlier result is left as it was)" >&2
    status=1; continue
  elif [ "$rc" != 0 ]; then
    echo "make_results.sh: longjump run $n stopped with exit $rc (see its message above)" >&2
    exit 2
  fi
  if [ "$check" = 1 ]; then
    /usr/bin/python3 - "$out/summary.json" "experiments/results/$n/summary.json" <<'EOF' || status=1
import json, sys
new, old = (json.load(open(p)) for p in sys.argv[1:3])
bad = []
if new["status"] != old["status"]:
    bad.append(f"status {new['status']} (committed {old['status']})")
for key, rel in (("objective", 1e-4), ("rmse_translation_m", 1e-3), ("rmse_rotation_rad", 1e-3)):
    a, b = new[key], old[key]
    if abs(a - b) > rel * max(abs(b), 1e-3):
        bad.append(f"{key} {a:.6g} (committed {b:.6g})")
print("  agrees with the committed result" if not bad else "  differs: " + "; ".join(bad))
sys.exit(1 if bad else 0)
EOF
  fi
done
exit $status
