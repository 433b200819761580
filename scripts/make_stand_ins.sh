#!/bin/sh
# Makes the committed stand-in long jumps (docs/stand_ins.md) from their specs with the
# project's own commands:
#   references/longjump-nonamputee/  and  references/longjump-amputee/
#     longjump_2dplus.csv, longjump_3d.csv   coordinates (`longjump stand-in`, 250 Hz)
#       + .json (contacts, design, characteristics), _design.csv (CoM, designed force,
#       joint centres), _contactN_design_grf.csv (the designed force per contact)
#     longjump.c3d                           the marker set on the 3d stand-in, with noise
#     longjump_2dplus_id.csv, longjump_3d_id.csv   inverse dynamics with the designed force
#                                            (`longjump id`): the initial guess's torques
#     longjump_2dplus.png, longjump_3d.png   figures (scripts/plot_stand_in.py)
#
#   scripts/make_stand_ins.sh [--out DIR]
#
# --out writes everything below DIR instead (DIR/longjump-nonamputee/...), for a comparison
# with the committed files (tests/analysis/test_stand_in.cpp does that in C++).
# In place it needs a tree without uncommitted code or inputs (exit 2 otherwise), and every
# file names that tree's version.
set -eu
cd "$(dirname "$0")/.."
out=references
while [ $# -gt 0 ]; do
  case "$1" in
    --out)
      [ $# -ge 2 ] || { echo "make_stand_ins.sh: --out needs a folder" >&2; exit 2; }
      out="$2"; shift ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "make_stand_ins.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
[ -x build/longjump ] || { echo "make_stand_ins.sh: build/longjump missing (run scripts/setup.sh)" >&2; exit 2; }
# In place, every file names the code version the tree had at the start: the first outputs
# would otherwise make the later ones "-dirty" (src/experiments/runner.cpp, codeVersion).
if [ "$out" = references ]; then
  if [ -n "$(git status --porcelain --untracked-files=no -- src CMakeLists.txt scripts references subjects data 2>/dev/null)" ]; then
    echo "make_stand_ins.sh: uncommitted changes in the code or inputs; commit first so that the files name a clean code version (or use --out)" >&2
    exit 2
  fi
  LONGJUMP_CODE_VERSION=$(git describe --always --tags 2>/dev/null || true)
  export LONGJUMP_CODE_VERSION
fi
for athlete in nonamputee amputee; do
  spec=references/longjump-$athlete/stand_in.toml
  dir=$out/longjump-$athlete
  mkdir -p "$dir"
  for variant in 2d+ 3d; do
    stem=$dir/longjump_$(echo "$variant" | sed 's/+/plus/')
    c3d=""
    [ "$variant" = 3d ] && c3d="--c3d $dir/longjump.c3d"
    # shellcheck disable=SC2086
    build/longjump stand-in "$spec" --variant "$variant" -o "$stem.csv" $c3d
    # The designed force acts at the contact point: on the foot, or on the prosthesis' lower
    # blade for the athlete with BKA.
    seg_r=foot_r
    [ "$athlete" = amputee ] && seg_r=rsp_lower
    # 20 Hz rather than the default 12 (the stand-in has no noise; 12 Hz smears the take-off's
    # force pulse) and not none: unfiltered, the torques' second-derivative spikes made a
    # start 5 times more infeasible (inf_pr 130 against 27 on reconstruct-nonamputee-2d).
    build/longjump id "$stem.csv" --subject "$athlete" --variant "$variant" --no-plot --cutoff-hz 20 \
      --grf "${stem}_contact1_design_grf.csv:$seg_r" \
      --grf "${stem}_contact2_design_grf.csv:foot_l" \
      --grf "${stem}_contact3_design_grf.csv:$seg_r" -o "${stem}_id.csv" >/dev/null
    /usr/bin/python3 scripts/plot_stand_in.py "$stem.csv" -o "$stem.png"
  done
done
