#!/bin/sh
# bench-base.sh -- this build against a base revision, in the same run:
# `BASE=REV make bench`.  The base is built in a temporary worktree of this
# repository (its own build folder, its own plugins), then every figure
# runs A (this build) and B (the base) in turn, the order swapped every
# round so that neither always runs first, BENCH_RUNS rounds (default 9).
# Prints each figure's median wall and CPU time (user + system, of the
# process and its children) for A and B, and the median, lowest and
# highest of the paired ratios A/B: a ratio holds while the machine's speed
# drifts, absolute times do not.  Whole processes, as a user runs them.
set -eu
B=${BUILD:-build}
: "${BASE:?BASE=REV (a commit, tag or branch) names the base}"
runs=${BENCH_RUNS:-9}
command -v git >/dev/null || { echo "bench-base: needs git" >&2; exit 1; }
rev=$(git rev-parse --verify "$BASE^{commit}") ||
  { echo "bench-base: $BASE is no commit of this repository" >&2; exit 1; }
tmp=$(mktemp -d)
cleanup() {
  git worktree remove --force "$tmp/base" >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT INT TERM
git worktree add --detach "$tmp/base" "$rev" >/dev/null 2>&1
echo "building the base $(git log -1 --format='%h %s' "$rev" | cut -c1-70) ..."
make -C "$tmp/base" -j2 all >"$tmp/base-build.log" 2>&1 ||
  { tail -n 20 "$tmp/base-build.log"; echo "bench-base: the base did not build" >&2; exit 1; }
A="$B/mmd"
BB="$tmp/base/build/mmd"

# one WHICH DIR ARGS...: one sample, $reps runs back to back (a diagram
# into DIR); appends the wall and CPU seconds per run to $tmp/WHICH.times.
# Wall from the clock in ns, CPU from time(1), whose 10 ms steps the
# repetitions make small against a sample.
one() {
  which=$1; dir=$2; shift 2
  mmd=$A; [ "$which" = b ] && mmd=$BB
  if [ "$1" = diagram ]; then set -- "$@" -o "$dir"; fi
  t0=$(date +%s%N)
  /usr/bin/time -o "$tmp/t" -f "%U %S" sh -c '
    n=$1; shift
    while [ "$n" -gt 0 ]; do "$@" >/dev/null 2>&1; n=$((n - 1)); done' sh "$reps" "$mmd" "$@" || true
  t1=$(date +%s%N)
  awk -v a="$t0" -v b="$t1" -v r="$reps" '{ printf "%.6f %.6f\n", (b - a) / 1e9 / r, ($1 + $2) / r }' \
    "$tmp/t" >> "$tmp/$which.times"
}

# figure NAME ARGS...: BENCH_RUNS paired rounds; prints a table row.
figure() {
  name=$1; shift
  rm -f "$tmp/a.times" "$tmp/b.times"
  reps=1
  one a "$tmp/out-a" "$@"   # warm-up of both, not counted
  one b "$tmp/out-b" "$@"
  # repetitions per sample: enough for about 0.5 s of A
  reps=$(awk '{ r = int(0.5 / ($1 > 0.001 ? $1 : 0.001)) + 1; print (r > 20 ? 20 : r) }' "$tmp/a.times")
  rm -f "$tmp/a.times" "$tmp/b.times"
  k=0
  while [ "$k" -lt "$runs" ]; do
    if [ $((k % 2)) -eq 0 ]; then
      one a "$tmp/out-a" "$@"; one b "$tmp/out-b" "$@"
    else
      one b "$tmp/out-b" "$@"; one a "$tmp/out-a" "$@"
    fi
    k=$((k + 1))
  done
  paste "$tmp/a.times" "$tmp/b.times" | awk -v name="$name" '
    function median(v, n,   i, j, t) {
      for (i = 2; i <= n; i++)
        for (j = i; j > 1 && v[j - 1] > v[j]; j--) { t = v[j]; v[j] = v[j - 1]; v[j - 1] = t }
      return n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
    }
    { n++; aw[n] = $1; ac[n] = $2; bw[n] = $3; bc[n] = $4
      rw[n] = $3 > 0 ? $1 / $3 : 0; rc[n] = $4 > 0 ? $2 / $4 : 0
      if (n == 1 || rw[n] < lo) lo = rw[n]; if (n == 1 || rw[n] > hi) hi = rw[n] }
    END { printf "| %s | %.4f | %.4f | %.4f | %.4f | %.3f (%.3f to %.3f) | %.3f |\n", name,
            median(aw, n), median(bw, n), median(ac, n), median(bc, n), median(rw, n), lo, hi,
            median(rc, n) }'
}

paper="diagram scenarios/paper-70kph.ini -q --min-converged 0 -j 2"
point="diagram -q --steer 0:0:1 --beta 0:0:1 -j 2"
echo
echo "A: this build ($A); B: $BASE ($(git log -1 --format=%h "$rev")); $runs paired rounds, medians;"
echo "times per run (a sample repeats a short run up to 20 times)"
echo
echo "| figure | A wall s | B wall s | A CPU s | B CPU s | A/B wall (lowest to highest) | A/B CPU |"
echo "|---|---|---|---|---|---|---|"
# shellcheck disable=SC2086
{
  figure "paper grid, bicycle3dof, pictures" $paper
  figure "paper grid, bicycle3dof, --no-plot" $paper --no-plot
  figure "paper grid, bicycle3dof, steady, --no-plot" $paper --method steady --no-plot
  figure "paper grid, multibody14, pictures" $paper --model multibody14
  figure "paper grid, multibody14, --no-plot" $paper --model multibody14 --no-plot
  figure "one point, --no-plot" $point --no-plot
  figure "one point, pictures" $point
  figure "mmd --help" --help
}


# Hangs: a model that hangs beyond 5 deg, this build only.
echo
BUILD="$B" tools/bench-hang.sh
