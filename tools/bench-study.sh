#!/bin/sh
# bench-study.sh -- what a study costs (`mmd sweep`, tables only), on the
# Big Car with the paper grid (7,421 points) at several speeds, best of 3:
#
#  1. a case against its diagram: the sum of the cases' wall times
#     (case.json time_s: the case's process, setup, sweep, dedicated
#     solves, analysis, mmd.csv, run.json, metrics.json, case.json) over
#     the sum of their diagrams' computation (run.json: the sweep,
#     wall_time_s, and its dedicated solves, dedicated_solves_wall_time_s),
#     from one -j 1 run; goal <= 1.10.  The same in CPU time (case.json
#     cpu_s, the case's processes, over run.json cpu_time_s plus the
#     dedicated solves), and the case over its sweep alone (what a case
#     adds to the points: the analysis and the tables, which a plain
#     `mmd diagram` has too).  And the study's whole -j 1 run against
#     `mmd diagram --no-plot -j 1` run once per case, whole processes.
#     On bicycle3dof (8 speeds: the cheapest sweep, so the worst case) and
#     on multibody14 (16 speeds);
#  2. the case rate at -j 2 over -j 1 (wall time, multibody14, 16 cases);
#     goal >= 1.8;
#  3. mpirun -np 2 mmd-mpi over mmd sweep -j 2 (wall time, the same
#     study, Open MPI's start-up included); goal <= 1.10.  With
#     --mca pml ob1, Open MPI's own transports, as on one machine without
#     a fabric: the default first tries UCX, which doubles MPI_Init's
#     0.25 s here (an MPI hello world takes 0.50 s, 0.25 s with ob1).
#  4. planning a million cases (1000 speeds x 1000 zipped (mass, yaw
#     inertia) pairs, bicycle3dof): `mmd sweep --sbatch` makes the cases,
#     finds duplicates and writes study-plan.json without running any;
#     `mmd sweep collect --if-complete` reads the plan back and looks for
#     every case.json.  Wall time and peak resident memory (GNU time's
#     %M), best of 3; goal: well under 1 GB and under a minute.
#
# Wall and user+sys CPU seconds are both printed: on a shared machine the
# CPU times are the steadier.
set -eu
B=${BUILD:-build}
MMD="$B/mmd"
MPI="$B/mmd-mpi"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# study NAME MODEL SPEEDS: a speed study, $out/NAME.ini.
study() {
  printf '[sweep]\nname = bench-%s\nscenario = %s/scenarios/paper-70kph.ini\n' \
    "$1" "$PWD" > "$out/$1.ini"
  printf 'vary = speed_kph\nspeed_kph = %s\n[scenario]\nmodel = %s\n' \
    "$3" "$2" >> "$out/$1.ini"
}
study small bicycle3dof 50:120:10
study big multibody14 45:120:5
ncases=16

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
# ratios NAME MODEL [parallel]: three rounds of a study, each a -j 1 run and
# the same diagrams one `mmd diagram` each (with "parallel": then -j 2 and
# mpirun -np 2 too), interleaved so that a change in the machine's load
# hits all alike; sets rc, rw, rs (the least case / diagram and case /
# sweep ratios, CPU and wall), rd (the least study / diagrams ratio), w1,
# c1, w2, c2, wm, cm (the least wall and CPU times).
ratios() {
  w1=""; c1=""; rc=""; rw=""; rs=""; rd=""; w2=""; c2=""; wm=""; cm=""
  for k in 1 2 3; do
    timed "$out/j1" "$MMD" sweep "$out/$1.ini" -o "$out/j1" -j 1 --no-plot -q
    min w1 "$wall"
    min c1 "$cpu"
    ded=$(sum dedicated_solves_wall_time_s "$out"/j1/cases/*/run.json)
    a=$(sum cpu_s "$out"/j1/cases/*/case.json)
    b=$(sum cpu_time_s "$out"/j1/cases/*/run.json)
    min rc "$(awk -v a="$a" -v b="$b" -v d="$ded" 'BEGIN { print a / (b + d) }')"
    a=$(sum time_s "$out"/j1/cases/*/case.json)
    b=$(sum wall_time_s "$out"/j1/cases/*/run.json)
    min rw "$(awk -v a="$a" -v b="$b" -v d="$ded" 'BEGIN { print a / (b + d) }')"
    min rs "$(awk -v a="$a" -v b="$b" 'BEGIN { print a / b }')"
    study_wall=$wall
    t0=$(date +%s.%N)
    for v in $(sed -n 's/^speed_kph = //p' "$out/$1.ini" | tr ':' ' ' |
               awk '{ for (x = $1; x <= $2 + 1e-9; x += $3) print x }'); do
      "$MMD" diagram scenarios/paper-70kph.ini --model "$2" --speed "$v" \
        --no-plot -j 1 -q -o "$out/one" --min-converged 0 >/dev/null 2>&1 || true
    done
    t1=$(date +%s.%N)
    min rd "$(awk -v s="$study_wall" -v a="$t0" -v b="$t1" 'BEGIN { print s / (b - a) }')"
    [ "${3:-}" = parallel ] || continue
    timed "$out/j2" "$MMD" sweep "$out/$1.ini" -o "$out/j2" -j 2 --no-plot -q
    min w2 "$wall"
    min c2 "$cpu"
    if [ -x "$MPI" ] && command -v mpirun >/dev/null; then
      timed "$out/mpi" env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
        mpirun -np 2 --oversubscribe --mca pml ob1 --mca btl self,vader,tcp \
        --mca btl_tcp_if_include lo --mca oob_tcp_if_include lo \
        "$MPI" "$out/$1.ini" -o "$out/mpi" --no-plot -q
      min wm "$wall"
      min cm "$cpu"
    fi
  done
}

ratios small bicycle3dof
small_rc=$rc
small_rw=$rw
small_rs=$rs
small_rd=$rd
ratios big multibody14 parallel
echo
echo "Study: $ncases cases of the paper grid (multibody14, 45..120 km/h by 5), tables only, best of 3"
echo
echo "| run | wall s | user+sys s | cases/s |"
echo "|---|---|---|---|"
awk -v w="$w1" -v c="$c1" -v n="$ncases" 'BEGIN { printf "| mmd sweep -j 1 | %.2f | %.2f | %.2f |\n", w, c, n / w }'
awk -v w="$w2" -v c="$c2" -v n="$ncases" 'BEGIN { printf "| mmd sweep -j 2 | %.2f | %.2f | %.2f |\n", w, c, n / w }'
[ -n "$wm" ] && awk -v w="$wm" -v c="$cm" -v n="$ncases" 'BEGIN { printf "| mpirun -np 2 mmd-mpi | %.2f | %.2f | %.2f |\n", w, c, n / w }'
echo
awk -v r="$small_rc" -v w="$small_rw" 'BEGIN { printf "case / its diagram (sweep + dedicated solves), bicycle3dof (-j 1, 8 cases): wall %.3f (goal <= 1.10), CPU %.3f\n", w, r }'
awk -v r="$rc" -v w="$rw" 'BEGIN { printf "case / its diagram (sweep + dedicated solves), multibody14 (-j 1, 16 cases): wall %.3f (goal <= 1.10), CPU %.3f\n", w, r }'
awk -v a="$small_rs" -v b="$rs" 'BEGIN { printf "case / its sweep alone, wall: bicycle3dof %.3f, multibody14 %.3f\n", a, b }'
awk -v a="$small_rd" -v b="$rd" 'BEGIN { printf "study -j 1 / one mmd diagram --no-plot -j 1 per case, wall: bicycle3dof %.3f, multibody14 %.3f\n", a, b }'
awk -v a="$w1" -v b="$w2" 'BEGIN { printf "case rate -j 2 / -j 1: %.2f (goal >= 1.8)\n", a / b }'
[ -n "$wm" ] && awk -v a="$wm" -v b="$w2" 'BEGIN { printf "MPI 2 ranks / -j 2, wall: %.3f (goal <= 1.10)\n", a / b }'

# 4. A million cases planned and read back.
printf '[sweep]\nname = bench-million\nscenario = %s/scenarios/paper-70kph.ini\n' \
  "$PWD" > "$out/million.ini"
printf 'vary = speed_kph vehicle.sprung_mass vehicle.yaw_inertia\n' >> "$out/million.ini"
printf 'zip = vehicle.sprung_mass vehicle.yaw_inertia\nspeed_kph = 1:1000:1\n' >> "$out/million.ini"
printf 'vehicle.sprung_mass = 1000:1999:1\nvehicle.yaw_inertia = 2000:2999:1\n' >> "$out/million.ini"
pw=""; pm=""; rw=""; rm=""
for k in 1 2 3; do
  rm -rf "$out/million"
  /usr/bin/time -f "%e %M" -o "$out/time" "$MMD" sweep "$out/million.ini" \
    -o "$out/million" --sbatch -q >/dev/null 2>&1 || true
  min pw "$(awk '{ print $1 }' "$out/time")"
  min pm "$(awk '{ printf "%.0f", $2 / 1024 }' "$out/time")"
  /usr/bin/time -f "%e %M" -o "$out/time" "$MMD" sweep collect "$out/million" \
    --if-complete -q >/dev/null 2>&1 || true
  min rw "$(awk '{ print $1 }' "$out/time")"
  min rm "$(awk '{ printf "%.0f", $2 / 1024 }' "$out/time")"
done
cases=$(grep -c '"id"' "$out/million/study-plan.json")
plan_mb=$(du -m "$out/million/study-plan.json" | awk '{ print $1 }')
echo
echo "A million-case study ($cases cases, study-plan.json $plan_mb MB), best of 3"
echo
echo "| step | wall s | peak resident MB |"
echo "|---|---|---|"
echo "| plan (mmd sweep --sbatch) | $pw | $pm |"
echo "| read back (mmd sweep collect --if-complete) | $rw | $rm |"
echo "goal: each well under 1 GB (1024 MB) and under 60 s"
exit 0
