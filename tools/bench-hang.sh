#!/bin/sh
# bench-hang.sh -- hangs in seconds: a model that hangs wherever
# |beta| > 5 deg (tests/plugins/fault_hang.c), the paper grid at default
# settings (no --point-timeout), one run of this build.  Prints its wall
# time, the points inside 5 deg that converged and the statuses of those
# beyond.  The bound it is held to: 60 s, every point inside 5 deg.
set -eu
B=${BUILD:-build}
hang="$B/tests/plugins/fault_hang.so"
[ -f "$hang" ] || { echo "bench-hang: $hang is not built" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
t0=$(date +%s%N)
"$B/mmd" diagram --model "$hang" -q --no-plot --min-converged 0 -j 2 -o "$tmp/hang" >/dev/null 2>&1 || true
t1=$(date +%s%N)
awk -F, -v w="$(( (t1 - t0) / 1000000 ))" '
  NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "beta_deg") b = i; if ($i == "converged") c = i; if ($i == "status") s = i }; next }
  { x = $b < 0 ? -$b : $b
    if (x < 4.999) { n++; ok += $c } else if (x > 5.001) { m++; why[$s]++ } }
  END { printf "hang beyond 5 deg, paper grid, default point timeout: %.1f s wall; inside 5 deg %d/%d converged; beyond 5 deg (%d):", w / 1000, ok, n, m
        for (k in why) printf " %d %s", why[k], k; printf "\n" }' "$tmp/hang/mmd.csv"
