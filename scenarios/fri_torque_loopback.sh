#!/bin/sh
# The FRI test-bed in TORQUE mode under joint impedance control, requesting the frame "PBase",
# and our FRI client (spacehil run --robot fri) running scenarios/fri_torque.yaml against it over
# loopback: 1 s of the paper's experiment with an additional 5 N m on A4. CI runs it (ctest
# example.fri_torque_loopback). The test-bed judges quality over 3 s: on a loaded CI machine the
# client's process can stall for 100 ms, which over a 1 s window (10 % of the answers) dropped
# the quality to FAIR and aborted the overlay.
#   scenarios/fri_torque_loopback.sh [SPACEHIL] [OUT]
set -u
SPACEHIL=${1:-spacehil}
OUT=${2:-out/fri_torque}
HERE=$(dirname "$0")
mkdir -p "$OUT"
"$SPACEHIL" testbed --command-mode torque --joint-stiffness 1000 --joint-damping 0.7 \
  --transformation PBase --transformation-log "$OUT/transformations.csv" \
  --port 30452 --overlay-after 0.2 --duration 5 --quality-window-s 3 --answer-deadline-ms 5 \
  >"$OUT/testbed.txt" 2>"$OUT/testbed.err" &
TESTBED=$!
"$SPACEHIL" run "$HERE/fri_torque.yaml" --robot fri:127.0.0.1:30453 --duration 1 --quiet --out "$OUT"
RUN=$?
kill -TERM "$TESTBED" 2>/dev/null
wait "$TESTBED"
TB=$?
cat "$OUT/testbed.txt"
[ "$RUN" -eq 0 ] || { echo "spacehil run failed ($RUN); the test-bed's events:"; cat "$OUT/testbed.err"; exit 1; }
[ "$TB" -eq 0 ] || { echo "spacehil testbed failed ($TB)"; cat "$OUT/testbed.err"; exit 1; }
grep -q "TORQUE under joint impedance control" "$OUT/testbed.txt" || { echo "not in TORQUE mode"; exit 1; }
ROWS=$(wc -l <"$OUT/transformations.csv")
[ "$ROWS" -gt 500 ] || { echo "only $ROWS lines in $OUT/transformations.csv"; exit 1; }
echo "ok: $ROWS lines in $OUT/transformations.csv"
