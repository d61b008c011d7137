#!/usr/bin/env bash
# Runs a representative set of `cablekit simulate` commands with one binary and keeps what they
# write (text, JSON, CSV, exit status), so two binaries can be compared run by run.
#
#   scripts/compare-simulate.sh record BINARY DIR   # run every case, outputs into DIR
#   scripts/compare-simulate.sh diff DIR_A DIR_B    # compare two recorded sets
#
# The wall-clock figures (wall time, real-time factor) are the only lines that differ between two
# runs of one binary: they are blanked before comparing. Plots are not compared (gnuplot's files).
set -euo pipefail

# name|arguments
CASES=(
  "sophia3_joint|sophia3 --exercise polygon_sophia3"
  "sophia3_joint_track|sophia3 --exercise polygon_sophia3 --blocks track --hand spring"
  "sophia3_force_repeat_tilt|sophia3 --controller force --exercise polygon_sophia3 --repeat 2 --tilt 30"
  "sophia3_force_track|sophia3 --controller force --exercise polygon_sophia3 --blocks track"
  "sophia3_tunnel_push|sophia3 --controller tunnel --hand push --hand-start 0.5 --hand-end 2"
  "sophia3_tunnel_target_track|sophia3 --controller tunnel --target 40,20 --blocks track --repeat 2"
  "sophia3_wall|sophia3 --controller wall"
  "sophia3_wall_clamp|sophia3 --controller wall --scaling clamp"
  "cube2_joint|cube2 --exercise cube2_shoulder_flexion --hand hold"
  "cube2_voltage_repeat|cube2 --exercise cube2_shoulder_flexion --drive voltage --repeat 2"
  "cube2_force_circle|cube2 --controller force --exercise cube2_frontal_circle --duration 3"
  "ennaiem_figure8|ennaiem --exercise ennaiem_figure8"
  "ennaiem_figure8_repeat_push|ennaiem --exercise ennaiem_figure8 --repeat 2 --hand push"
  "ennaiem_force_short|ennaiem --controller force --exercise ennaiem_figure8 --duration 2"
  "bad_option|sophia3 --controller wall --wall-stiffness -1"
)

blank() {  # the wall-clock figures
  sed -E -e 's/^(simulated [^ ]+ s in ).*$/\1<wall>/' \
    -e 's/^( *"(wall_time|real_time_factor)": )[^,]*(,?)$/\1"<wall>"\3/'
}

record() {
  local bin=$1 dir=$2
  mkdir -p "$dir"
  for c in "${CASES[@]}"; do
    local name=${c%%|*} args=${c#*|} rc
    # shellcheck disable=SC2086
    set +e
    "$bin" simulate $args --out "$dir/$name" --json >"$dir/$name.json" 2>"$dir/$name.json.err"
    rc=$?
    # shellcheck disable=SC2086
    "$bin" simulate $args --out "$dir/$name" >"$dir/$name.txt" 2>"$dir/$name.txt.err"
    echo "$rc $?" >"$dir/$name.rc"
    set -e
    rm -f "$dir/$name"_*.png "$dir/$name"_*.svg
    sed -i "s#$dir/##g" "$dir/$name.json" "$dir/$name.txt"
    blank <"$dir/$name.json" >"$dir/$name.json.tmp" && mv "$dir/$name.json.tmp" "$dir/$name.json"
    blank <"$dir/$name.txt" >"$dir/$name.txt.tmp" && mv "$dir/$name.txt.tmp" "$dir/$name.txt"
    echo "$name: exit $(cat "$dir/$name.rc")"
  done
}

case "${1:-}" in
  record) record "$2" "$3" ;;
  diff)
    same=0 differ=0
    for f in "$2"/*; do
      b="$3/$(basename "$f")"
      if cmp -s "$f" "$b"; then same=$((same + 1)); else differ=$((differ + 1)); echo "differs: $(basename "$f")"; fi
    done
    echo "$same identical, $differ different"
    [ "$differ" -eq 0 ]
    ;;
  *) sed -n 2,9p "$0"; exit 2 ;;
esac
