#!/bin/sh
# bench.sh -- time the paper grid (7,421 points, 70 km/h) per shipped model
# and method, whole process including file output (CSV, JSON, SVG and PNG),
# at -j 1 and -j 2, best of 3 runs each; "sweep" is the grid alone (best
# of the same 3, from run.json); steps are integrator steps (dynamic) or
# Newton iterations (steady).  Prints a Markdown table, the same at -j 2
# with --no-plot (tables only), then the ratio of the two methods'
# whole-process times at -j 2 per model.
set -eu
B=${BUILD:-build}
MMD="$B/mmd"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
models=${BENCH_MODELS:-"bicycle3dof multibody14"}
methods=${BENCH_METHODS:-"dynamic steady"}

# min VAR VALUE: VAR becomes the smaller of its value (if any) and VALUE.
min() {
  eval "$1=\$(awk -v a=\"\${$1}\" -v b=\"$2\" 'BEGIN { print (a == \"\" || b < a) ? b : a }')"
}

# timed DIR ARGS...: one paper-grid run into DIR; sets t to its wall time.
timed() {
  dir=$1
  shift
  t0=$(date +%s.%N)
  "$MMD" diagram scenarios/paper-70kph.ini -q -o "$dir" --min-converged 0 "$@" \
    >/dev/null 2>&1 || true
  t1=$(date +%s.%N)
  t=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
}
echo "| model | method | -j | whole process s | of which sweep s | points/s | converged | RHS evals/pt | steps/pt |"
echo "|---|---|---|---|---|---|---|---|---|"
for m in $models; do
  [ -f "$B/plugins/$m.so" ] || continue
  for meth in $methods; do
    for j in 1 2; do
      best=""
      sweep=""
      for k in 1 2 3; do
        timed "$out/$m-$meth" --model "$m" --method "$meth" -j "$j"
        min best "$t"
        min sweep "$(sed -n 's/.*"wall_time_s":[[:space:]]*\([0-9.e+-]*\).*/\1/p' "$out/$m-$meth/run.json" | head -n 1)"
      done
      conv=$(sed -n 's/.*"converged":[[:space:]]*\([0-9]*\).*/\1/p' "$out/$m-$meth/run.json" | head -n 1)
      evals=$(sed -n 's/.*"rhs_evals":[[:space:]]*\([0-9.e+]*\).*/\1/p' "$out/$m-$meth/run.json" | head -n 1)
      steps=$(sed -n 's/.*"steps":[[:space:]]*\([0-9.e+]*\).*/\1/p' "$out/$m-$meth/run.json" | head -n 1)
      awk -v m="$m" -v me="$meth" -v j="$j" -v t="$best" -v c="$conv" -v e="$evals" -v s="$sweep" -v st="$steps" \
        'BEGIN { printf "| %s | %s | %s | %.3f | %.3f | %.0f | %s/7421 | %.1f | %.1f |\n", m, me, j, t, s, 7421 / t, c, e / 7421, st / 7421 }'
      echo "$m $meth $j $best" >> "$out/times"
    done
  done
done
# Batch runs that leave the pictures for later (mmd plot DIR).
echo
echo "| model | method | -j | whole process, --no-plot s |"
echo "|---|---|---|---|"
for m in $models; do
  [ -f "$B/plugins/$m.so" ] || continue
  for meth in $methods; do
    best=""
    for k in 1 2 3; do
      timed "$out/$m-$meth-np" --model "$m" --method "$meth" -j 2 --no-plot
      min best "$t"
    done
    printf "| %s | %s | 2 | %.3f |\n" "$m" "$meth" "$best"
  done
done
echo
[ -f "$out/times" ] && awk '$3 == 2 { t[$1 " " $2] = $4; seen[$1] = 1 }
  END { for (m in seen) if ((m " dynamic") in t && (m " steady") in t)
          printf "%s: dynamic / steady at -j 2 = %.2f\n", m, t[m " dynamic"] / t[m " steady"] }' "$out/times"
# The model's own cost per call, CPU time (the "cost" check of
# `mmd plugin check`, which also runs every conformance probe).
echo
echo "| model | derivatives ns/call | outputs ns/call | velocities ns/call | plugin check s |"
echo "|---|---|---|---|---|"
for m in $models template; do
  [ -f "$B/plugins/$m.so" ] || continue
  t0=$(date +%s.%N)
  "$MMD" plugin check "$m" --json > "$out/check-$m.json" 2>/dev/null || true
  t1=$(date +%s.%N)
  num() { sed -n "s/.*\"$1\":[[:space:]]*\([0-9.e+-]*\).*/\1/p" "$out/check-$m.json" | head -n 1; }
  awk -v m="$m" -v d="$(num derivatives)" -v o="$(num outputs)" -v v="$(num velocities)" \
    -v a="$t0" -v b="$t1" 'BEGIN { printf "| %s | %.0f | %.0f | %s | %.2f |\n", m, d, o,
      v == "" ? "-" : sprintf("%.0f", v), b - a }'
done

# Isolation: worker processes against threads, runs interleaved so that a
# change in the machine's load hits both alike.
if [ -f "$B/plugins/bicycle3dof.so" ]; then
  runs=${BENCH_ISOLATE_RUNS:-7}
  wall_off=""; wall_proc=""; cpu_off=""; cpu_proc=""
  k=0
  while [ "$k" -lt "$runs" ]; do
    for iso in off process; do
      t0=$(date +%s.%N)
      /usr/bin/time -o "$out/cpu" -f "%U %S" "$MMD" diagram scenarios/paper-70kph.ini \
        -q -o "$out/iso-$iso" --min-converged 0 --model bicycle3dof -j 2 \
        --isolate "$iso" >/dev/null 2>&1 || true
      cpu=$(awk '{ print $1 + $2 }' "$out/cpu")
      t1=$(date +%s.%N)
      w=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
      if [ "$iso" = off ]; then min wall_off "$w"; min cpu_off "$cpu"
      else min wall_proc "$w"; min cpu_proc "$cpu"; fi
    done
    k=$((k + 1))
  done
  cmp -s "$out/iso-off/mmd.csv" "$out/iso-process/mmd.csv" && same=yes || same=NO
  echo
  echo "| bicycle3dof dynamic -j 2, paper grid | whole process s | CPU s (user + system) |"
  echo "|---|---|---|"
  printf "| --isolate off (threads) | %.3f | %.3f |\n" "$wall_off" "$cpu_off"
  printf "| --isolate process (default) | %.3f | %.3f |\n" "$wall_proc" "$cpu_proc"
  awk -v a="$wall_off" -v b="$wall_proc" -v c="$cpu_off" -v d="$cpu_proc" -v s="$same" \
    'BEGIN { printf "isolation costs %+.1f%% wall, %+.1f%% CPU (best of each); mmd.csv identical: %s\n", 100 * (b / a - 1), 100 * (d / c - 1), s }'
fi

# The dedicated solves of the analysis (origin, trim, boundaries: issue 11)
# against the rest of a diagram: paper grid, -j 1, whole process with the
# pictures.  Two measures: instructions by callgrind (mmd_dedicated_apply
# inclusive, against the total without it) and the model evaluations
# (metrics.json's dedicated_solves against run.json's sweep).  The goal:
# at most 10% more.  In-process (--isolate off), so that callgrind counts
# the sweep where it follows.
if command -v valgrind >/dev/null && [ "${BENCH_CALLGRIND:-1}" = 1 ]; then
  echo
  echo "| model | method | instructions, whole process | of which dedicated solves | added | RHS evals: sweep | dedicated | added |"
  echo "|---|---|---|---|---|---|---|---|"
  for m in $models; do
    [ -f "$B/plugins/$m.so" ] || continue
    for meth in $methods; do
      d="$out/ded-$m-$meth"
      ir=$(valgrind --tool=callgrind --callgrind-out-file="$out/cg-ded" "$MMD" diagram \
             scenarios/paper-70kph.ini --model "$m" --method "$meth" -j 1 -q -o "$d" \
             --min-converged 0 --isolate off 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
      ded=$(callgrind_annotate --inclusive=yes "$out/cg-ded" 2>/dev/null |
            sed -n 's/^ *\([0-9,]*\) .*:mmd_dedicated_apply .*/\1/p' | head -n 1 | tr -d ,)
      se=$(sed -n 's/.*"rhs_evals":[[:space:]]*\([0-9.e+]*\).*/\1/p' "$d/run.json" | head -n 1)
      de=$(tr -d '\n\t ' < "$d/metrics.json" |
           sed -n 's/.*"dedicated_solves":{[^}]*"rhs_evals":\([0-9.e+]*\).*/\1/p')
      awk -v m="$m" -v me="$meth" -v ir="$ir" -v ded="${ded:-0}" -v se="$se" -v de="${de:-0}" \
        'BEGIN { printf "| %s | %s | %.0f | %.0f | %+.1f%% | %.0f | %.0f | %+.1f%% |\n", m, me, ir, ded,
                 100 * ded / (ir - ded), se, de, 100 * de / se }'
    done
  done
fi

# The FMU bridge: the test FMUs' bicycle (tests/fmu/bicycle.h) as a native
# plugin (fmu_twin), as an FMI 2.0 FMU with mmd's names, as a vendor-style
# FMU through its mapping file and as an FMI 3.0 FMU, on the paper grid with the model defaults, -j 1,
# --no-plot.  Instructions by callgrind (whole process and the sweep alone;
# timings on a shared machine vary, counts do not), wall time best of 3.
# The goal: the FMU at most 15% over the native plugin.
twin="$B/tests/plugins/fmu_twin.so"
if [ -f "$twin" ] && [ -f "$B/tests/fmu/bicycle.fmu" ]; then
  XDG_CACHE_HOME=$out/cache
  export XDG_CACHE_HOME
  # In-process (--isolate off): callgrind then counts the sweep in the
  # process it follows, not in forked workers.
  grid="--handwheel -320:320:16 --beta -9:9:0.1 --speed 70 -j 1 --no-plot -q --min-converged 0 --isolate off"
  echo
  echo "| bicycle model as | whole process s | instructions, whole process | sweep | vs native |"
  echo "|---|---|---|---|---|"
  base=""
  for m in "$twin" "$B/tests/fmu/bicycle.fmu" "$B/tests/fmu/vendor-map.ini" "$B/tests/fmu/bicycle3.fmu"; do
    best=""
    for k in 1 2 3; do
      t0=$(date +%s.%N)
      # shellcheck disable=SC2086
      "$MMD" diagram --model "$m" $grid -o "$out/fmu" >/dev/null 2>&1 || true
      t1=$(date +%s.%N)
      min best "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')"
    done
    ir="n/a"; sw="n/a"; rel=""
    if command -v valgrind >/dev/null && [ "${BENCH_CALLGRIND:-1}" = 1 ]; then
      # shellcheck disable=SC2086
      ir=$(valgrind --tool=callgrind --callgrind-out-file="$out/cg" "$MMD" diagram --model "$m" $grid \
             -o "$out/fmu" 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
      # the sweep alone: mmd_sweep_run without its after-job (the
      # dedicated solves, which run inside it here)
      sw=$(callgrind_annotate --inclusive=yes "$out/cg" 2>/dev/null | awk '
           /:mmd_sweep_run / && !s { gsub(",", "", $1); s = $1 }
           /:mmd_dedicated_job_after / && !a { gsub(",", "", $1); a = $1 }
           END { printf "%.0f", s - a }')
      [ -z "$base" ] && base=$sw
      rel=$(awk -v a="$sw" -v b="$base" 'BEGIN { printf "%+.1f%%", 100 * (a / b - 1) }')
    fi
    printf "| %s | %.3f | %s | %s | %s |\n" "$(basename "$m")" "$best" "$ir" "$sw" "$rel"
  done
fi
# Co-Simulation: the same bicycle stepping itself (its own RK4 at 1 ms)
# against its Model Exchange twin (one binary, --fmu-interface), on the
# paper grid, -j 2, whole process (wall time and CPU of mmd and its
# workers, best of BENCH_CS_RUNS, default 3), with the simulated time a
# point took (mean of mmd.csv's sim_time_s) and the FMU's steps per point.
# cs10: DefaultExperiment 10 ms; cskeep: warm starts from the kept FMU
# state; csnostate: no FMU state functions.  The goal: CS with the FMU
# state at most 5x the Model Exchange twin.
if [ -f "$B/tests/fmu/dual.fmu" ] && [ -f "$B/tests/fmu/cs10.fmu" ]; then
  XDG_CACHE_HOME=$out/cache
  export XDG_CACHE_HOME
  echo
  echo "| bicycle as | whole process s | CPU s | vs ME twin (CPU) | simulated s/point | FMU steps/point |"
  echo "|---|---|---|---|---|---|"
  cpu_me=""
  for spec in "me:$B/tests/fmu/dual.fmu --fmu-interface me" \
              "cs10:$B/tests/fmu/cs10.fmu" "cs:$B/tests/fmu/cs.fmu" \
              "csnostate:$B/tests/fmu/csnostate.fmu" "cskeep:$B/tests/fmu/cskeep.fmu"; do
    name=${spec%%:*}
    model=${spec#*:}
    best=""; cpu=""
    k=0
    while [ "$k" -lt "${BENCH_CS_RUNS:-3}" ]; do
      k=$((k + 1))
      t0=$(date +%s.%N)
      # shellcheck disable=SC2086
      /usr/bin/time -o "$out/cs-time" -f "%U %S" "$MMD" diagram --model $model -j 2 \
        --no-plot -q --min-converged 0 -o "$out/cs" >/dev/null 2>&1 || true
      c=$(tail -n 1 "$out/cs-time" | awk '{ print $1 + $2 }')
      t1=$(date +%s.%N)
      min best "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')"
      min cpu "$c"
    done
    [ -z "$cpu_me" ] && cpu_me=$cpu
    awk -F, -v n="$name" -v w="$best" -v c="$cpu" -v m="$cpu_me" '
      NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "sim_time_s") s = i; if ($i == "rhs_evals") e = i }; next }
      { st += $s; ev += $e; p++ }
      END { printf "| %s | %.2f | %.2f | %.1fx | %.3f | %s |\n", n, w, c, c / m, st / p,
                   n == "me" ? "(CVODE)" : sprintf("%.0f", ev / p) }' "$out/cs/mmd.csv"
  done
fi
# Studies (mmd sweep): a case against its sweep, -j 2 against -j 1, MPI.
BUILD="$B" tools/bench-study.sh

# Hangs: a model that hangs beyond 5 deg.
echo
BUILD="$B" tools/bench-hang.sh
