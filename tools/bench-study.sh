#!/bin/sh
# bench-study.sh -- what a study costs (`mmd sweep`, tables only): the
# Big Car on the paper grid (7,421 points) at 8 speeds, 50..120 km/h, on
# bicycle3dof (BENCH_STUDY_MODEL), best of 3 runs each:
#
#  1. a case against its diagram's sweep: the sum of the cases' own CPU
#     times (case.json cpu_s: setup, sweep, analysis, mmd.csv, run.json,
#     metrics.json, case.json, on the case's one thread) over the sum of
#     their sweeps' (run.json cpu_time_s), from the same -j 1 run, and the
#     same in wall time (time_s over wall_time_s); goal <= 1.10;
#  2. the case rate at -j 2 over -j 1 (wall time); goal >= 1.8;
#  3. mpirun -np 2 mmd-mpi over mmd sweep -j 2 (wall time); goal <= 1.10.
#
# Wall and user+sys CPU seconds are both printed: on a shared machine the
# CPU times are the steadier.
set -eu
B=${BUILD:-build}
MMD="$B/mmd"
MPI="$B/mmd-mpi"
model=${BENCH_STUDY_MODEL:-bicycle3dof}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cat > "$out/study.ini" <<EOF
[sweep]
name = bench-speed
scenario = $PWD/scenarios/paper-70kph.ini
vary = speed_kph
speed_kph = 50:120:10
[scenario]
model = $model
EOF
ncases=8

# timed DIR CMD...: run into a fresh DIR; sets wall and cpu (user + sys).
timed() {
  dir=$1
  shift
  rm -rf "$dir"
  /usr/bin/time -f "%e %U %S" -o "$out/time" "$@" >/dev/null 2>&1 || true
  wall=$(awk '{ print $1 }' "$out/time")
  cpu=$(awk '{ print $2 + $3 }' "$out/time")
}
min() {
  eval "$1=\$(awk -v a=\"\${$1}\" -v b=\"$2\" 'BEGIN { print (a == \"\" || b < a) ? b : a }')"
}
# sum FIELD FILE...: the sum of a JSON number field over files.
sum() {
  field=$1
  shift
  sed -n "s/.*\"$field\":[[:space:]]*\([0-9.e+-]*\).*/\1/p" "$@" |
    awk '{ s += $1 } END { print s }'
}

w1=""; c1=""; ratio=""; wratio=""
for k in 1 2 3; do
  timed "$out/j1" "$MMD" sweep "$out/study.ini" -o "$out/j1" -j 1 --no-plot -q
  min w1 "$wall"
  min c1 "$cpu"
  cases=$(sum cpu_s "$out"/j1/cases/*/case.json)
  sweeps=$(sum cpu_time_s "$out"/j1/cases/*/run.json)
  min ratio "$(awk -v a="$cases" -v b="$sweeps" 'BEGIN { print a / b }')"
  cases=$(sum time_s "$out"/j1/cases/*/case.json)
  sweeps=$(sum wall_time_s "$out"/j1/cases/*/run.json)
  min wratio "$(awk -v a="$cases" -v b="$sweeps" 'BEGIN { print a / b }')"
done
w2=""; c2=""
for k in 1 2 3; do
  timed "$out/j2" "$MMD" sweep "$out/study.ini" -o "$out/j2" -j 2 --no-plot -q
  min w2 "$wall"
  min c2 "$cpu"
done
wm=""; cm=""
if [ -x "$MPI" ] && command -v mpirun >/dev/null; then
  for k in 1 2 3; do
    timed "$out/mpi" env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
      mpirun -np 2 --oversubscribe --mca btl self,vader,tcp \
      --mca btl_tcp_if_include lo --mca oob_tcp_if_include lo \
      "$MPI" "$out/study.ini" -o "$out/mpi" --no-plot -q
    min wm "$wall"
    min cm "$cpu"
  done
fi
echo
echo "Study: $ncases cases of the paper grid ($model, 50..120 km/h), tables only, best of 3"
echo
echo "| run | wall s | user+sys s | cases/s |"
echo "|---|---|---|---|"
awk -v w="$w1" -v c="$c1" -v n="$ncases" 'BEGIN { printf "| mmd sweep -j 1 | %.2f | %.2f | %.2f |\n", w, c, n / w }'
awk -v w="$w2" -v c="$c2" -v n="$ncases" 'BEGIN { printf "| mmd sweep -j 2 | %.2f | %.2f | %.2f |\n", w, c, n / w }'
[ -n "$wm" ] && awk -v w="$wm" -v c="$cm" -v n="$ncases" 'BEGIN { printf "| mpirun -np 2 mmd-mpi | %.2f | %.2f | %.2f |\n", w, c, n / w }'
echo
awk -v r="$ratio" -v w="$wratio" 'BEGIN { printf "case / its sweep (-j 1, sums over the cases): CPU %.3f, wall %.3f (goal <= 1.10)\n", r, w }'
awk -v a="$w1" -v b="$w2" 'BEGIN { printf "case rate -j 2 / -j 1: %.2f (goal >= 1.8)\n", a / b }'
[ -n "$wm" ] && awk -v a="$wm" -v b="$w2" 'BEGIN { printf "MPI 2 ranks / -j 2, wall: %.3f (goal <= 1.10)\n", a / b }'
exit 0
