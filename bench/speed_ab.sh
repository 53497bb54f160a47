#!/usr/bin/env bash
# bench/speed_ab.sh BASE_BIN NEW_BIN
#
# A speed A/B of two builds of `twopass` on one thread, both builds at once: for each case the
# base and the new binary run at the same time, each with --threads 1 pinned to its own core
# (taskset -c 0 / -c 1), then again with the cores swapped; ROUNDS such rounds, the cases
# interleaved within a round, so that drift in the machine's speed and a faster core fall on both
# builds alike. Each run's wall time (process start to exit: scene load included) is measured,
# and for renders the EXR's twopass:renderSeconds (the method's own time; final/guided count
# their gather tables) is read back. Printed per case: min and median of each build, the ratios
# new/base of the medians and of the minima, and the median of the per-pair ratios (the two runs
# of a pair share the machine's load at that moment).
#
# Cases (CASES="pass1 path final guided firstpass"), all on SCENE at RESOLUTION:
#   pass1      twopass pass1 --particles PASS1_PARTICLES
#   path       render --method path --spp SPP_PATH
#   final      render --method final --spp SPP_FINAL --pass1 FILE
#   guided     render --method guided --spp SPP_GUIDED --pass1 FILE
#   firstpass  render --method firstpass --spp SPP_FIRSTPASS --pass1 FILE
# FILE is each build's own pass 1 of SOLUTION_PARTICLES, computed once before the rounds (not
# timed), so that the render cases time pass 2 alone.
#
# Settings (environment), defaults sized for ~5-10 s a run on one core of the 2-core machine:
#   ROUNDS=4 SCENE=REPO/scenes/kitchen/kitchen.gltf RESOLUTION=160x90 SEED=1
#   SPP_PATH=160 SPP_FINAL=256 SPP_GUIDED=96 SPP_FIRSTPASS=1536 PASS1_PARTICLES=4000000
#   SOLUTION_PARTICLES=1000000 CORES="0 1" OUTDIR=REPO/build-identity/speed-ab
# It is a measurement, not a test: exit 0 unless a run fails.
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}
[[ $# -eq 2 ]] || usage
[[ $1 == -h || $1 == --help ]] && usage

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BASE_BIN=$(readlink -f "$1")
NEW_BIN=$(readlink -f "$2")
for bin in "$BASE_BIN" "$NEW_BIN"; do
  [[ -x $bin ]] || { echo "speed_ab: $bin is not an executable" >&2; exit 2; }
done
ROUNDS=${ROUNDS:-4}
SCENE=${SCENE:-$REPO/scenes/kitchen/kitchen.gltf}
RESOLUTION=${RESOLUTION:-160x90}
SEED=${SEED:-1}
SPP_PATH=${SPP_PATH:-160}
SPP_FINAL=${SPP_FINAL:-256}
SPP_GUIDED=${SPP_GUIDED:-96}
SPP_FIRSTPASS=${SPP_FIRSTPASS:-1536}
PASS1_PARTICLES=${PASS1_PARTICLES:-4000000}
SOLUTION_PARTICLES=${SOLUTION_PARTICLES:-1000000}
CASES=${CASES:-pass1 path final guided firstpass}
read -r -a CORE <<<"${CORES:-0 1}"
OUTDIR=${OUTDIR:-$REPO/build-identity/speed-ab}
mkdir -p "$OUTDIR/base" "$OUTDIR/new"
[[ ${#CORE[@]} == 2 ]] || { echo "speed_ab: CORES needs two core numbers" >&2; exit 2; }
if [[ $(nproc) -lt 2 ]]; then
  echo "speed_ab: warning: $(nproc) core(s): the two runs of a pair compete for one core" >&2
fi

bin_of() { [[ $1 == base ]] && echo "$BASE_BIN" || echo "$NEW_BIN"; }

# ARGS=(the arguments of case NAME for build SIDE, writing into PREFIX, without extension).
case_args() {
  local name=$1 side=$2 prefix=$3
  local solution=$OUTDIR/$side/solution.tp1
  local common=(--resolution "$RESOLUTION" --seed "$SEED" --threads 1 -q -o "$prefix.exr")
  case $name in
    pass1) ARGS=(pass1 "$SCENE" --particles "$PASS1_PARTICLES" --seed "$SEED" --threads 1 -q -o "$prefix.tp1") ;;
    path) ARGS=(render "$SCENE" --method path --spp "$SPP_PATH" "${common[@]}") ;;
    final) ARGS=(render "$SCENE" --method final --spp "$SPP_FINAL" --pass1 "$solution" "${common[@]}") ;;
    guided) ARGS=(render "$SCENE" --method guided --spp "$SPP_GUIDED" --pass1 "$solution" "${common[@]}") ;;
    firstpass) ARGS=(render "$SCENE" --method firstpass --spp "$SPP_FIRSTPASS" --pass1 "$solution" "${common[@]}") ;;
    *) echo "speed_ab: unknown case '$name'" >&2; exit 2 ;;
  esac
}

# timed CORE PREFIX BIN ARGS...: run pinned to CORE; PREFIX.ms gets the wall time in ms
# (or FAILED), PREFIX.log the output.
timed() {
  local core=$1 prefix=$2
  shift 2
  local t0 t1 rc=0
  t0=$(date +%s%N)
  taskset -c "$core" "$@" >"$prefix.log" 2>&1 || rc=$?
  t1=$(date +%s%N)
  if [[ $rc == 0 ]]; then echo $(((t1 - t0) / 1000000)) >"$prefix.ms"; else echo "FAILED($rc)" >"$prefix.ms"; fi
}

render_seconds() {
  [[ -f $1 ]] || { echo "-"; return; }
  iinfo -v "$1" 2>/dev/null | sed -n 's/^ *twopass:renderSeconds: *"\{0,1\}\([0-9.eE+-]*\)"\{0,1\}.*/\1/p' | head -1
}

START=$SECONDS
echo "speed_ab: base $BASE_BIN"
echo "speed_ab: new  $NEW_BIN"
echo "speed_ab: $SCENE at $RESOLUTION, $ROUNDS rounds x 2 core placements (cores ${CORE[0]} and ${CORE[1]}), --threads 1"
uptime_text=$(uptime)
echo "speed_ab: load before: ${uptime_text##*load average: }"

# Each build's pass-1 file for the render cases (two threads, not timed).
for side in base new; do
  if [[ " $CASES " =~ \ (final|guided|firstpass)\  ]]; then
    echo "speed_ab: $side: pass 1 for the renders ($SOLUTION_PARTICLES particles, not timed)"
    "$(bin_of $side)" pass1 "$SCENE" --particles "$SOLUTION_PARTICLES" --seed "$SEED" --threads 2 -q \
      -o "$OUTDIR/$side/solution.tp1" || { echo "speed_ab: $side: pass 1 failed" >&2; exit 1; }
  fi
done

declare -A WALL RSEC   # WALL[case,side] = space-separated ms; RSEC[case,side] = renderSeconds
declare -A PAIRS       # PAIRS[case] = space-separated new/base ratios of simultaneous runs
FAILED=0
for ((round = 1; round <= ROUNDS; ++round)); do
  for name in $CASES; do
    for placement in 0 1; do
      base_core=${CORE[$placement]}
      new_core=${CORE[$((1 - placement))]}
      tag=$name-r$round-p$placement
      case_args "$name" base "$OUTDIR/base/$tag"
      base_args=("${ARGS[@]}")
      case_args "$name" new "$OUTDIR/new/$tag"
      new_args=("${ARGS[@]}")
      rm -f "$OUTDIR"/{base,new}/"$tag".*
      timed "$base_core" "$OUTDIR/base/$tag" "$BASE_BIN" "${base_args[@]}" &
      timed "$new_core" "$OUTDIR/new/$tag" "$NEW_BIN" "${new_args[@]}" &
      wait
      b=$(cat "$OUTDIR/base/$tag.ms")
      n=$(cat "$OUTDIR/new/$tag.ms")
      if [[ $b == FAILED* || $n == FAILED* ]]; then
        echo "speed_ab: $tag: base $b, new $n (logs in $OUTDIR)" >&2
        FAILED=1
        continue
      fi
      WALL[$name,base]+="$b "
      WALL[$name,new]+="$n "
      PAIRS[$name]+="$(awk -v n="$n" -v b="$b" 'BEGIN { printf "%.4f", n / b }') "
      if [[ $name != pass1 ]]; then
        RSEC[$name,base]+="$(render_seconds "$OUTDIR/base/$tag.exr") "
        RSEC[$name,new]+="$(render_seconds "$OUTDIR/new/$tag.exr") "
      fi
      rm -f "$OUTDIR"/{base,new}/"$tag".tp1
      printf 'speed_ab: round %d %-9s base core %s %6.2f s | new core %s %6.2f s\n' "$round" "$name" "$base_core" \
        "$(awk -v x="$b" 'BEGIN { print x / 1000 }')" "$new_core" "$(awk -v x="$n" 'BEGIN { print x / 1000 }')"
    done
  done
done

# min and median of a list of numbers
stats() { tr ' ' '\n' <<<"$1" | grep -E '^[0-9.eE+-]+$' | sort -g |
  awk '{ v[NR] = $1 } END { if (!NR) { print "- -"; exit } m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; print v[1], m }'; }
ratio() { awk -v n="$1" -v b="$2" 'BEGIN { if (b > 0 && n != "-") printf "%.3f", n / b; else print "-" }'; }

echo
uptime_text=$(uptime)
echo "speed_ab: load after: ${uptime_text##*load average: }; $((SECONDS - START)) s in all"
echo
echo "Wall time of the whole process, seconds (n = runs of each build; renderSeconds: the EXR's, medians):"
echo
echo "| case | n | base min | base median | new min | new median | new/base median | new/base min | paired median | renderSeconds base / new |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
for name in $CASES; do
  read -r bmin bmed <<<"$(stats "${WALL[$name,base]:-}")"
  read -r nmin nmed <<<"$(stats "${WALL[$name,new]:-}")"
  read -r _ pmed <<<"$(stats "${PAIRS[$name]:-}")"
  count=$(wc -w <<<"${WALL[$name,base]:-}")
  rs="-"
  if [[ $name != pass1 ]]; then
    read -r _ rbmed <<<"$(stats "${RSEC[$name,base]:-}")"
    read -r _ rnmed <<<"$(stats "${RSEC[$name,new]:-}")"
    [[ $rbmed != - ]] && rs="$(printf '%.2f / %.2f' "$rbmed" "$rnmed") ($(ratio "$rnmed" "$rbmed"))"
  fi
  s() { if [[ $1 == - ]]; then echo -; else awk -v x="$1" 'BEGIN { printf "%.2f", x / 1000 }'; fi; }
  echo "| $name | $count | $(s "$bmin") | $(s "$bmed") | $(s "$nmin") | $(s "$nmed") | $(ratio "$nmed" "$bmed") |" \
    "$(ratio "$nmin" "$bmin") | $(ratio "$pmed" 1) | $rs |"
done
[[ $FAILED == 0 ]] || { echo "speed_ab: some runs failed (see above)" >&2; exit 1; }
exit 0
