#!/bin/sh
# Campaign scaling on this machine (issue 11, docs/performance.md): the same campaign of RUNS
# ideal-test-bed runs of the paper's 20 s scenario (dispersed initial joint angles and
# satellite mass), made by `spacehil campaign` with 1 worker, 2 workers and over MPI with 2
# ranks (mpirun -n 2: both run runs, rank 0 also hands them out), REPEATS times interleaved.
# Prints the wall time of each, their medians and ratios, and checks that the three results
# tables are the same bytes. Each repeat also makes a 2-run campaign both ways: the fixed cost of starting
# (processes, MPI_Init, loading the campaign, MPI_Finalize), so the per-run cost of MPI and the
# pool can be compared apart from it.
#
#   bench/campaign_scaling.sh [BUILD_DIR [RUNS [REPEATS]]]     # defaults: build 1000 3
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
runs=${2:-1000}
repeats=${3:-3}
cli=$build/apps/spacehil
[ -x "$cli" ] || { echo "no $cli: build the spacehil target first" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/c.yaml" <<YAML
name: scaling
base: $here/scenarios/ideal.yaml
seed: 11
runs: $runs
sampling: random
dispersions:
  - key: initial.theta_deg
    normal: {mean: 0, std: 2}
    apply: add
  - key: satellite.mass_kg
    uniform: {low: 0.8, high: 1.2}
    apply: scale
criteria:
  - {outcome: final_position_error_m, max: 0.001}
logs: {first: 0, failures: false}
YAML
sed 's/^runs: .*/runs: 2/' "$tmp/c.yaml" > "$tmp/c2.yaml"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
now() { date +%s.%N; }
one() {  # $1 name, rest: the command; appends "name seconds" to times
  name=$1; shift
  rm -rf "$tmp/$name"
  t0=$(now)
  "$@" > "$tmp/$name.log" 2>&1 || { cat "$tmp/$name.log" >&2; exit 1; }
  t1=$(now)
  echo "$name $(awk "BEGIN {print $t1 - $t0}")" | tee -a "$tmp/times"
}
for r in $(seq "$repeats"); do
  one workers1 "$cli" campaign "$tmp/c.yaml" --out "$tmp/workers1" --workers 1 --quiet --no-figure
  one workers2 "$cli" campaign "$tmp/c.yaml" --out "$tmp/workers2" --workers 2 --quiet --no-figure
  one mpi2 mpirun --allow-run-as-root -n 2 "$cli" campaign "$tmp/c.yaml" \
    --out "$tmp/mpi2" --mpi --quiet --no-figure
  one start_workers2 "$cli" campaign "$tmp/c2.yaml" --out "$tmp/start_workers2" --workers 2 --quiet --no-figure
  one start_mpi2 mpirun --allow-run-as-root -n 2 "$cli" campaign "$tmp/c2.yaml" \
    --out "$tmp/start_mpi2" --mpi --quiet --no-figure
done
cmp "$tmp/workers1/results.csv" "$tmp/workers2/results.csv"
cmp "$tmp/workers1/results.csv" "$tmp/mpi2/results.csv"
echo "results tables: the same bytes for 1 worker, 2 workers and MPI"
median() { grep "^$1 " "$tmp/times" | cut -d' ' -f2 | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
w1=$(median workers1); w2=$(median workers2); m2=$(median mpi2)
s2=$(median start_workers2); sm=$(median start_mpi2)
echo "$runs runs, median of $repeats: 1 worker $w1 s, 2 workers $w2 s, MPI (2 ranks) $m2 s"
echo "2 runs (start-up), median of $repeats: 2 workers $s2 s, MPI $sm s"
awk -v n="$runs" -v a="$w1" -v b="$w2" -v m="$m2" -v sb="$s2" -v sm="$sm" 'BEGIN {
  printf "runs/s: 1 worker %.2f, 2 workers %.2f, MPI %.2f\n", n / a, n / b, n / m
  printf "scaling 1 -> 2 workers: %.3fx; MPI / pool at 2 workers: %.3f\n", a / b, m / b
  printf "MPI start-up beyond the pool'"'"'s: %.2f s; per run past start-up, MPI / pool: %.3f\n", sm - sb, (m - sm) / (b - sb) }'
