#!/usr/bin/env bash
# Long differential campaign: N generated pairs, shapespace overlay --stats vs CGAL.
#
#   tests/oracles/campaign.sh N [BASE_SEED]
#
# Each pair picks a domain (plane/sphere), a degenerate class (random, share-vertices,
# share-edges, snapped, snapped+share-edges, snapped+share-vertices, refinement,
# refinement-of-other, identical) and sizes (20 .. CAMPAIGN_MAX_N, default 3000, log-uniform)
# from BASE_SEED (default: the current time), builds the pair with `shapespace gen`, and
# compares vertices/edges/faces of `shapespace overlay --stats` with
# tests/oracles/bin/cgal_overlay. Mismatching pairs are kept in $CAMPAIGN_KEEP (default
# ./campaign-mismatches) with the commands that reproduce them. Exit status 1 if any pair
# mismatched or failed. (Rotations are covered by tests/oracle_overlay.rs only: the CLI
# has no rotate.)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
n="${1:?usage: campaign.sh N [BASE_SEED]}"
base="${2:-$(date +%s)}"
max_n="${CAMPAIGN_MAX_N:-3000}"
keep="${CAMPAIGN_KEEP:-$PWD/campaign-mismatches}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/work/target}"
bin="$CARGO_TARGET_DIR/release/shapespace"
oracle="$here/bin/cgal_overlay"
[ -x "$oracle" ] || "$here/build.sh"
if ! (cd "$root" && cargo build --release --quiet 2>"$CARGO_TARGET_DIR/campaign-build.log"); then
  [ -x "$bin" ] || { cat "$CARGO_TARGET_DIR/campaign-build.log" >&2; exit 1; }
  echo "campaign.sh: cargo build failed (see $CARGO_TARGET_DIR/campaign-build.log); using the existing $bin" >&2
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

classes=(random share-vertices share-edges snapped snapped+share-edges snapped+share-vertices
  refinement refinement-of-other identical)
# Deterministic pseudo-random integers from (base, i, slot): awk's srand/rand.
rnd() { awk -v s="$1" -v m="$2" 'BEGIN { srand(s); print int(rand() * m) }'; }
size() { awk -v s="$1" -v lo=20 -v hi="$max_n" 'BEGIN { srand(s); print int(exp(log(lo) + rand() * (log(hi) - log(lo)))) }'; }
field() { sed -n "s/.*\"$1\":\([0-9]*\).*/\1/p" <<<"$2"; }

mismatches=0
failures=0
for ((i = 0; i < n; i++)); do
  s=$((base * 1000 + i))
  domain=$([ "$(rnd "$s" 2)" = 0 ] && echo plane || echo sphere)
  class=${classes[$(rnd $((s + 1)) ${#classes[@]})]}
  n1=$(size $((s + 2)))
  n2=$(size $((s + 3)))
  k=$((4 << $(rnd $((s + 4)) 5)))  # grid 4 .. 64
  a="$tmp/a.off" b="$tmp/b.off" c="$tmp/c.off"
  cmds=()
  case "$class" in
    random) cmds=("gen $domain $n1 $s -o $a" "gen $domain $n2 $((s + 1)) -o $b") ;;
    share-vertices) cmds=("gen $domain $n1 $s -o $a" "gen $domain $n2 $((s + 1)) --share-vertices $a --fraction 0.5 -o $b") ;;
    share-edges) cmds=("gen $domain $n1 $s -o $a" "gen $domain $((n2 / 2)) $((s + 1)) --share-edges $a --fraction 0.5 -o $b") ;;
    snapped) cmds=("gen $domain $n1 $s --snap $k -o $a" "gen $domain $n2 $((s + 1)) --snap $k -o $b") ;;
    snapped+share-edges) cmds=("gen $domain $n1 $s --snap $k -o $a" "gen $domain $((n2 / 2)) $((s + 1)) --snap $k --share-edges $a --fraction 0.4 -o $b") ;;
    snapped+share-vertices) cmds=("gen $domain $n1 $s --snap $k -o $a" "gen $domain $n2 $((s + 1)) --snap $k --share-vertices $a --fraction 0.5 -o $b") ;;
    refinement) cmds=("gen $domain $((n1 / 2)) $s --snap $k -o $a" "gen $domain 0 0 --refine $a -o $b") ;;
    refinement-of-other) cmds=("gen $domain $n1 $s --snap $k -o $a" "gen $domain $((n2 / 3 + 4)) $((s + 1)) --snap $k -o $c" "gen $domain 0 0 --refine $c -o $b") ;;
    identical) cmds=("gen $domain $n1 $s -o $a" "gen $domain $n1 $s -o $b") ;;
  esac
  label="pair $i ($domain $class, n = $n1/$n2, seed $s)"
  ok=1
  for cmd in "${cmds[@]}"; do
    # shellcheck disable=SC2086
    if ! "$bin" $cmd 2>"$tmp/err"; then
      echo "$label: generator failed: shapespace $cmd: $(cat "$tmp/err")"
      ok=0
      break
    fi
  done
  if [ $ok = 0 ]; then
    failures=$((failures + 1))
    continue
  fi
  ours=$("$bin" overlay --domain "$domain" "$a" "$b" --stats 2>"$tmp/err") || ours="error: $(cat "$tmp/err")"
  theirs=$("$oracle" --domain "$domain" "$a" "$b" 2>"$tmp/err") || theirs="error: $(cat "$tmp/err")"
  vo="$(field vertices "$ours")/$(field edges "$ours")/$(field faces "$ours")"
  vc="$(field vertices "$theirs")/$(field edges "$theirs")/$(field faces "$theirs")"
  if [[ "$ours" == error:* || "$theirs" == error:* || "$vo" != "$vc" || "$vo" == "//" ]]; then
    mismatches=$((mismatches + 1))
    dest="$keep/$i-$domain-$class-$s"
    mkdir -p "$dest"
    cp "$a" "$b" "$dest/"
    printf '%s\n' "${cmds[@]/#/shapespace }" >"$dest/commands.txt"
    echo "$label: shapespace V/E/F $vo, CGAL $vc ($ours | $theirs) -> $dest"
  fi
  if (((i + 1) % 50 == 0)); then
    echo "campaign: $((i + 1))/$n pairs, $mismatches mismatches, $failures generator failures"
  fi
done
echo "campaign: $n pairs (base seed $base), $mismatches mismatches, $failures generator failures"
[ $mismatches = 0 ] && [ $failures = 0 ]
