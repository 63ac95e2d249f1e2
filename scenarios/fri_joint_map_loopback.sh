#!/bin/sh
# The FRI test-bed playing scenarios/fri_joint_map.yaml as a controller whose axes are numbered
# from the flange (and joints 2, 4, 6 flipped), and our FRI client running the same scenario
# against it over loopback: 1 s of the paper's experiment through that signed permutation of the
# axes. CI runs it (ctest example.fri_joint_map_loopback). The test-bed judges quality over 3 s
# (a loaded CI machine can stall the client for 100 ms).
#   scenarios/fri_joint_map_loopback.sh [SPACEHIL] [OUT]
set -u
SPACEHIL=${1:-spacehil}
OUT=${2:-out/fri_joint_map}
HERE=$(dirname "$0")
mkdir -p "$OUT"
"$SPACEHIL" testbed "$HERE/fri_joint_map.yaml" --port 30472 --overlay-after 0.2 --duration 5 \
  --quality-window-s 3 --answer-deadline-ms 5 >"$OUT/testbed.txt" 2>"$OUT/testbed.err" &
TESTBED=$!
"$SPACEHIL" run "$HERE/fri_joint_map.yaml" --robot fri:127.0.0.1:30473 --duration 1 --out "$OUT" >"$OUT/run.txt"
RUN=$?
kill -TERM "$TESTBED" 2>/dev/null
wait "$TESTBED"
TB=$?
cat "$OUT/run.txt"
[ "$RUN" -eq 0 ] || { echo "spacehil run failed ($RUN); the test-bed's events:"; cat "$OUT/testbed.txt" "$OUT/testbed.err"; exit 1; }
[ "$TB" -eq 0 ] || { echo "spacehil testbed failed ($TB)"; cat "$OUT/testbed.err"; exit 1; }
# The model reports the map per controller axis (1-based file joints).
"$SPACEHIL" model --scenario "$HERE/fri_joint_map.yaml" --only controller_joint_order >"$OUT/model.json" || exit 1
grep -q '\[7,6,5,4,3,2,1\]' "$OUT/model.json" || { echo "spacehil model: $(cat "$OUT/model.json")"; exit 1; }
echo "ok: the paper's experiment through the controller's axis order $(cat "$OUT/model.json")"
