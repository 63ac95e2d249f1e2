#!/bin/sh
# Microgravity emulation over FRI (issue 15, docs/emulation.md): the FRI test-bed plays the
# contact scenario (its mock-up included) in TORQUE mode under joint impedance, and our client
# (spacehil run --robot fri) runs the emulation against it over loopback: 2 s, the emulated arm
# pressed against the mock-up, FRI's external torque as the input, the emulated arm's torques on
# top of the impedance. CI runs it (ctest example.emulation_fri_loopback). The test-bed judges
# quality over 3 s, as in scenarios/fri_torque_loopback.sh.
#   scenarios/emulation/fri_loopback.sh [SPACEHIL] [OUT]
set -u
SPACEHIL=${1:-spacehil}
OUT=${2:-out/emulation_fri}
HERE=$(dirname "$0")
SCENARIO="$HERE/contact_fri_torque.yaml"
mkdir -p "$OUT"
"$SPACEHIL" testbed "$SCENARIO" --command-mode torque --joint-stiffness 1000 --joint-damping 0.7 \
  --port 30462 --overlay-after 0.2 --duration 8 --quality-window-s 3 --answer-deadline-ms 5 \
  >"$OUT/testbed.txt" 2>"$OUT/testbed.err" &
TESTBED=$!
"$SPACEHIL" run "$SCENARIO" --robot fri:127.0.0.1:30463 --realtime --quiet --out "$OUT" >"$OUT/run.txt" 2>"$OUT/run.err"
RUN=$?
kill -TERM "$TESTBED" 2>/dev/null
wait "$TESTBED"
TB=$?
cat "$OUT/run.txt"
[ "$RUN" -eq 0 ] || { echo "spacehil run failed ($RUN):"; cat "$OUT/run.err"; echo "the test-bed's events:"; cat "$OUT/testbed.err"; exit 1; }
[ "$TB" -eq 0 ] || { echo "spacehil testbed failed ($TB)"; cat "$OUT/testbed.err"; exit 1; }
grep -q "TORQUE under joint impedance control" "$OUT/testbed.txt" || { echo "not in TORQUE mode"; exit 1; }
grep -q "status  *completed" "$OUT/run.txt" || { echo "the emulation did not complete"; exit 1; }
grep -q "^emulation " "$OUT/run.txt" || { echo "no emulation summary"; exit 1; }
echo "ok: $OUT/emulation_contact_fri_torque.h5"
