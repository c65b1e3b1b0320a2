#!/usr/bin/env bash
# shapespace vs CGAL on the same generated pairs, side by side in one run.
#
#   benches/vs_cgal.sh [--cgal-only | --shapespace-only] [--domain sphere|plane] [SIZES...]
#                                                    (default both domains, 1000 10000 100000)
#
# For each n and domain (sphere, plane) two random Delaunay triangulations of n vertices
# are generated with `shapespace gen D n SEED` (seeds 1 and 2). Then:
#   shapespace: the whole `shapespace overlay --domain D A B --stats` process (reading both
#               files included), wall time and peak RSS from /usr/bin/time -v;
#   CGAL:       tests/oracles/bin/cgal_overlay on the same files: build (both input
#               arrangements from the loaded meshes) + overlay, as the driver reports them
#               (file reading excluded), peak RSS from /usr/bin/time -v.
# ratio = CGAL seconds / shapespace seconds (wall). Because wall time is meaningless on a
# loaded machine, the CPU time (user + sys) of each whole process is printed too, with its
# own ratio (CGAL's includes its OFF reading, a small share). One run each.
# V/E/F of both are printed so a disagreement is visible next to the times.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
run_ours=1
run_cgal=1
sizes=()
domains=(sphere plane)
want_domain=0
for arg in "$@"; do
  if [ $want_domain = 1 ]; then domains=("$arg"); want_domain=0; continue; fi
  case "$arg" in
    --domain) want_domain=1 ;;
    --cgal-only) run_ours=0 ;;
    --shapespace-only) run_cgal=0 ;;
    -*) echo "usage: vs_cgal.sh [--cgal-only | --shapespace-only] [--domain sphere|plane] [SIZES...]" >&2; exit 2 ;;
    *) sizes+=("$arg") ;;
  esac
done
[ ${#sizes[@]} -gt 0 ] || sizes=(1000 10000 100000)
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/work/target}"
bin="$CARGO_TARGET_DIR/release/shapespace"
if ! (cd "$root" && cargo build --release --quiet 2>"$CARGO_TARGET_DIR/vs_cgal-build.log"); then
  [ -x "$bin" ] || { cat "$CARGO_TARGET_DIR/vs_cgal-build.log" >&2; exit 1; }
  echo "vs_cgal.sh: cargo build failed (see $CARGO_TARGET_DIR/vs_cgal-build.log); using the existing $bin" >&2
fi
oracle="$root/tests/oracles/bin/cgal_overlay"
if [ $run_cgal = 1 ] && [ ! -x "$oracle" ]; then "$root/tests/oracles/build.sh"; fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Runs a command under /usr/bin/time -v; sets WALL (s), CPU (user + sys, s), RSS (MiB),
# OUT (stdout).
timed() {
  local t0 t1
  t0=$(date +%s.%N)
  OUT=$(/usr/bin/time -v -o "$tmp/time" "$@" 2>"$tmp/err") || { echo "failed: $* : $(cat "$tmp/err")" >&2; OUT=""; }
  t1=$(date +%s.%N)
  WALL=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
  RSS=$(awk '/Maximum resident set size/ { printf "%.0f", $NF / 1024 }' "$tmp/time")
  CPU=$(awk '/User time|System time/ { t += $NF } END { printf "%.3f", t }' "$tmp/time")
}
num() { sed -n "s/.*\"$1\":\([0-9.e+-]*\).*/\1/p" <<<"$2"; }

fmt='%8s %7s %9s %9s %7s %9s %9s %7s %8s %8s %24s %24s\n'
# shellcheck disable=SC2059
printf "$fmt" n domain ss_wall cgal_wall ratio ss_cpu cgal_cpu ratio ss_MiB cgal_MiB "shapespace V/E/F" "CGAL V/E/F"
for n in "${sizes[@]}"; do
  for domain in "${domains[@]}"; do
    a="$tmp/$domain-$n-a.off" b="$tmp/$domain-$n-b.off"
    "$bin" gen "$domain" "$n" 1 -o "$a"
    "$bin" gen "$domain" "$n" 2 -o "$b"
    ss="-" ss_cpu="-" ss_rss="-" ss_vef="-" cg="-" cg_cpu="-" cg_rss="-" cg_vef="-" ratio="-" cratio="-"
    if [ $run_ours = 1 ]; then
      timed "$bin" overlay --domain "$domain" "$a" "$b" --stats
      if [ -n "$OUT" ]; then
        ss=$WALL ss_cpu=$CPU ss_rss=$RSS
        ss_vef="$(num vertices "$OUT")/$(num edges "$OUT")/$(num faces "$OUT")"
      fi
    fi
    if [ $run_cgal = 1 ]; then
      timed "$oracle" --domain "$domain" "$a" "$b"
      if [ -n "$OUT" ]; then
        cg=$(awk -v a="$(num build_seconds "$OUT")" -v b="$(num overlay_seconds "$OUT")" 'BEGIN { printf "%.3f", a + b }')
        cg_cpu=$CPU cg_rss=$RSS
        cg_vef="$(num vertices "$OUT")/$(num edges "$OUT")/$(num faces "$OUT")"
      fi
    fi
    if [ "$ss" != "-" ] && [ "$cg" != "-" ]; then
      ratio=$(awk -v a="$cg" -v b="$ss" 'BEGIN { if (b > 0) printf "%.1f", a / b; else print "inf" }')
      cratio=$(awk -v a="$cg_cpu" -v b="$ss_cpu" 'BEGIN { if (b > 0) printf "%.1f", a / b; else print "inf" }')
    fi
    # shellcheck disable=SC2059
    printf "$fmt" "$n" "$domain" "$ss" "$cg" "$ratio" "$ss_cpu" "$cg_cpu" "$cratio" "$ss_rss" "$cg_rss" "$ss_vef" "$cg_vef"
  done
done
