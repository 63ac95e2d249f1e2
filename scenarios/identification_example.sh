#!/bin/sh
# Dynamic-parameter identification on the virtual test-bed (docs/identification.md): the test-bed
# plays robots/iiwa14_payload.urdf (inertias off by up to 20 %, a 1.5 kg payload, 0.3 N m
# torque-sensor noise); we excite it, identify it starting from the paper's parameters
# (--prior iiwa14) and predict the torques of a second, random trajectory. CI runs it small
# (ctest example.identification); pass bigger numbers for a real design:
#   scenarios/identification_example.sh [SPACEHIL] [OUT] [RESTARTS] [ITERATIONS]
# Checks (exit 1 when one fails): the optimised excitation's condition number is below a random
# Fourier trajectory's of the same size; the logged joint angles, velocities and torques stay
# inside the limits excite was given; on the validation run the identified model's torque error
# is at the noise on every joint, the prior's is not.
set -eu
SPACEHIL=${1:-spacehil}
OUT=${2:-out/identification}
RESTARTS=${3:-1}
ITERATIONS=${4:-4}
HERE=$(dirname "$0")
mkdir -p "$OUT"
BASE="$HERE/identification_testbed.yaml"
LIMITS="--velocity-scale 0.6 --acceleration-max 3 --torque-scale 0.6 --margin-deg 5"
"$SPACEHIL" excite "$BASE" --out "$OUT/excite.yaml" --period 4 --harmonics 4 --periods 2 \
  --restarts "$RESTARTS" --iterations "$ITERATIONS" $LIMITS >"$OUT/excite.txt"
"$SPACEHIL" excite "$BASE" --out "$OUT/random.yaml" --period 4 --harmonics 4 --periods 1 --random --seed 9 \
  $LIMITS >"$OUT/random.txt"
sed -i 's/^name: .*/name: "validation"/' "$OUT/random.yaml"
"$SPACEHIL" run "$OUT/excite.yaml" --out "$OUT" --quiet >"$OUT/run_excite.txt"
"$SPACEHIL" run "$OUT/random.yaml" --out "$OUT" --quiet >"$OUT/run_validation.txt"
"$SPACEHIL" identify "$OUT/identification_testbed_excitation.h5" --prior iiwa14 \
  --validate "$OUT/validation.h5" --out "$OUT/identified.urdf" >"$OUT/identify.txt"
"$SPACEHIL" report "$OUT/identified.identification.json" >/dev/null
cat "$OUT/excite.txt"
sed -n '/torque prediction/,$p' "$OUT/identify.txt"
/usr/bin/python3 - "$OUT" <<'PY'
import json, math, re, sys
import h5py, numpy as np
out = sys.argv[1]
def cond(name):
    return float(re.search(r"condition number ([0-9.e+]+)", open(f"{out}/{name}").read()).group(1))
ok = True
def check(good, what):
    global ok
    print(("ok    " if good else "FAIL  ") + what)
    ok = ok and good
c_opt, c_rand = cond("excite.txt"), cond("random.txt")
check(c_opt < c_rand, f"optimised condition number {c_opt:.4g} < random Fourier trajectory's {c_rand:.4g}")
# Limits excite was given (iiwa 14 data sheet x the scales above, 5 deg inside the ranges).
q_max = np.radians([170, 120, 170, 120, 170, 120, 175]) - math.radians(5)
v_max = 0.6 * np.radians([85, 85, 100, 75, 130, 135, 135])
tau_max = 0.6 * np.array([320, 320, 176, 176, 110, 40, 40])
with h5py.File(f"{out}/identification_testbed_excitation.h5", "r") as f:
    t = f["t"][:]; q = f["theta_measured"][:]; tau = f["tau_measured"][:]
dq = np.diff(q, axis=0) / np.diff(t)[:, None]
check(bool(np.all(np.abs(q) <= q_max)), f"logged |theta| peaks {np.degrees(np.abs(q).max(0)).round(1)} deg inside the limits")
check(bool(np.all(np.abs(dq).max(0) <= v_max * 1.02)), f"logged |dtheta| peaks {np.abs(dq).max(0).round(3)} rad/s inside {v_max.round(3)}")
# The sensor noise (0.3 N m) rides on the torques: the limit holds for the torque without it.
check(bool(np.all(np.abs(tau).max(0) - 5 * 0.3 <= tau_max)), f"logged |tau| peaks {np.abs(tau).max(0).round(1)} N m inside {tau_max}")
res = json.load(open(f"{out}/identified.identification.json"))
p = res["predictions"][0]
noise = 0.3
check(all(r < 1.3 * noise for r in p["rms_identified"]), f"identified torque RMS {np.round(p['rms_identified'], 3)} < 1.3 x noise")
check(max(p["rms_prior"]) > 3 * noise, f"prior torque RMS {np.round(p['rms_prior'], 3)}: the prior is off")
check(res["consistent"]["physical"], "the written (consistent) model is physical")
sys.exit(0 if ok else 1)
PY
