#!/usr/bin/env bash
# Check shapespace against CGAL and OpenMesh on your own files.
#
#   tests/oracles/verify.sh info MESH...
#   tests/oracles/verify.sh param [--method tutte|mean-value|cotan] [--spacing uniform|chord] DISK.off...
#   tests/oracles/verify.sh overlay --domain plane|sphere A.off B.off [A.off B.off ...]
#
# MESH is OFF, OBJ or PLY; the CGAL drivers read OFF only (DISK a triangle mesh with one
# boundary loop; A and B embeddings, as `shapespace param` or `gen` write them).
# info:    OpenMesh's counts (om_stats) against `shapespace info --json`: vertices, edges,
#          faces, boundary loops, components, genus, closed, manifold. OpenMesh keeps polygon
#          faces whole where shapespace triangulates them; then each polygon of n corners
#          adds n - 3 faces and n - 3 edges, so the two differences must be equal, and the
#          other keys must agree.
# param:   CGAL's fixed-border parameterization (cgal_param) against `shapespace param
#          --domain disk` vertex by vertex: the largest coordinate difference on the unit
#          circle must be at most 1e-10 (the tolerance of tests/oracle_param.rs).
# overlay: CGAL's exact arrangement overlay (cgal_overlay) against `shapespace overlay`:
#          vertex, edge and face counts equal, and every CGAL vertex matched one to one by a
#          vertex of ours within 1e-12 of the inputs' extent (sphere: unit directions).
#
# One line per check: `pass KIND FILE: …` or `FAIL KIND FILE: …`; exit 1 if any check
# failed, 2 on bad usage. The oracles are built first if needed (tests/oracles/build.sh,
# which installs CGAL and OpenMesh with apt-get when they are missing, so run as root),
# and shapespace with `cargo build --release` unless SHAPESPACE_BIN names a binary.
# Needs python3 (standard library only) for the comparisons.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
usage() {
  sed -n '4,6p' "$0" | sed 's/^# *//' >&2
  exit 2
}
[ $# -ge 1 ] || usage
kind="$1"
shift
case "$kind" in info | param | overlay) ;; *) usage ;; esac

method=tutte
spacing=chord
domain=
inputs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --method) method="${2:?}"; shift 2 ;;
    --spacing) spacing="${2:?}"; shift 2 ;;
    --domain) domain="${2:?}"; shift 2 ;;
    -h | --help) usage ;;
    *) inputs+=("$1"); shift ;;
  esac
done
[ ${#inputs[@]} -gt 0 ] || usage
case "$method" in tutte | mean-value | cotan) ;; *) echo "verify.sh: --method $method: tutte, mean-value or cotan" >&2; exit 2 ;; esac
case "$spacing" in uniform | chord) ;; *) echo "verify.sh: --spacing $spacing: uniform or chord" >&2; exit 2 ;; esac
if [ "$kind" = overlay ]; then
  case "$domain" in plane | sphere) ;; *) echo "verify.sh: overlay needs --domain plane|sphere" >&2; exit 2 ;; esac
  [ $((${#inputs[@]} % 2)) -eq 0 ] || { echo "verify.sh: overlay takes pairs A B" >&2; exit 2; }
fi
for f in "${inputs[@]}"; do
  [ -r "$f" ] || { echo "verify.sh: $f: cannot read" >&2; exit 2; }
  case "$kind:$f" in
    info:* | *.off | *.OFF) ;;
    *) echo "verify.sh: $f: the CGAL drivers read OFF files only" >&2; exit 2 ;;
  esac
done

oracle_dir="${SHAPESPACE_ORACLE_DIR:-$here/bin}"
case "$kind" in info) oracle=om_stats ;; param) oracle=cgal_param ;; overlay) oracle=cgal_overlay ;; esac
[ -x "$oracle_dir/$oracle" ] || "$here/build.sh" >&2
[ -x "$oracle_dir/$oracle" ] || { echo "verify.sh: $oracle_dir/$oracle was not built" >&2; exit 1; }
if [ -n "${SHAPESPACE_BIN:-}" ]; then
  bin="$SHAPESPACE_BIN"
else
  (cd "$root" && cargo build --release --quiet) >&2
  bin="${CARGO_TARGET_DIR:-$root/target}/release/shapespace"
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failed=0
report() {
  echo "$1"
  case "$1" in pass*) ;; *) failed=1 ;; esac
}

# compare.py KIND ARGS...: prints one pass/FAIL line.
cat >"$tmp/compare.py" <<'PY'
import json, math, sys

def info(name, ours_path, theirs_path):
    ours, theirs = json.load(open(ours_path)), json.load(open(theirs_path))
    clipped = ours.pop("ear_clipped_faces", 0)
    extra_faces = ours["faces"] - theirs["faces"]
    extra_edges = ours["edges"] - theirs["edges"]
    same = [k for k in ("vertices", "boundary_loops", "components", "genus", "closed", "manifold")
            if ours.get(k) != theirs.get(k)]
    notes = []
    if extra_faces != extra_edges or extra_faces < 0:
        same.append("faces/edges")
    if extra_faces > 0:
        notes.append(f"{extra_faces} faces and edges added by triangulating polygons"
                     + (f" ({clipped} ear-clipped)" if clipped else ""))
    if same:
        diff = "; ".join(f"{k}: ours {ours.get(k)}, OpenMesh {theirs.get(k)}" for k in same
                         if k != "faces/edges")
        if "faces/edges" in same:
            diff += f"; faces ours {ours['faces']} OpenMesh {theirs['faces']}, edges ours {ours['edges']} OpenMesh {theirs['edges']}"
        print(f"FAIL info {name}: {diff.strip('; ')}")
    else:
        counts = ", ".join(f"{k} {ours[k]}" for k in ("vertices", "edges", "faces", "genus", "boundary_loops"))
        print(f"pass info {name}: {counts}" + (f" ({'; '.join(notes)})" if notes else ""))

def off_vertices(path):
    words = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            words.extend(line)
    assert words[0].endswith("OFF"), path
    nv = int(words[1])
    return [tuple(float(w) for w in words[4 + 3 * i: 7 + 3 * i]) for i in range(nv)]

def param(name, ours_path, theirs_path, tol):
    ours = off_vertices(ours_path)
    theirs = []
    with open(theirs_path) as f:
        for line in f:
            w = line.split()
            if len(w) == 4:
                theirs.append((float(w[0]), float(w[1])))
    if len(ours) != len(theirs):
        print(f"FAIL param {name}: {len(ours)} vertices, CGAL {len(theirs)}")
        return
    worst = max((max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(ours, theirs)), default=0.0)
    word = "pass" if worst <= tol else "FAIL"
    print(f"{word} param {name}: {len(ours)} vertices, largest difference {worst:.3g} (tolerance {tol:g})")

def overlay(name, domain, ours_json, ours_off, theirs_json, theirs_txt, extent):
    ours, theirs = json.load(open(ours_json)), json.load(open(theirs_json))
    counts = [(k, ours[k], theirs[k]) for k in ("vertices", "edges", "faces")]
    bad = [f"{k}: ours {a}, CGAL {b}" for k, a, b in counts if a != b]
    mine = off_vertices(ours_off)
    cgal = [tuple(float(x) for x in l.split()) for l in open(theirs_txt) if l.strip()]
    if domain == "sphere":
        unit = lambda p: tuple(c / math.sqrt(sum(x * x for x in p)) for c in p)
        mine, cgal = [unit(p) for p in mine], [unit(p) for p in cgal]
        extent = 1.0
    tol = 1e-12 * max(extent, 1e-300)
    cell = max(tol, 1e-9 * extent)
    key = lambda p: tuple(math.floor(c / cell) for c in p)
    grid = {}
    for i, p in enumerate(mine):
        grid.setdefault(key(p), []).append(i)
    used = [False] * len(mine)
    missing, worst = 0, 0.0
    for q in cgal:
        k = key(q)
        best = None
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for i in grid.get((k[0] + dx, k[1] + dy, k[2] + dz), ()):
                        d = max(abs(a - b) for a, b in zip(mine[i], q))
                        if not used[i] and d <= tol and (best is None or d < best[0]):
                            best = (d, i)
        if best is None:
            missing += 1
        else:
            used[best[1]] = True
            worst = max(worst, best[0])
    if missing:
        bad.append(f"{missing} of CGAL's {len(cgal)} vertices have no partner within {tol:.3g}")
    summary = ", ".join(f"{k} {a}" for k, a, _ in counts)
    if bad:
        print(f"FAIL overlay {name}: " + "; ".join(bad))
    else:
        print(f"pass overlay {name}: {summary}, largest position difference {worst:.3g}")

kind = sys.argv[1]
if kind == "info":
    info(*sys.argv[2:5])
elif kind == "param":
    param(sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]))
else:
    overlay(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6], sys.argv[7], float(sys.argv[8]))
PY

# The largest coordinate extent of two OFF files' vertices (for the overlay's tolerance).
extent() {
  python3 - "$@" <<'PY'
import sys
lo, hi = [float("inf")] * 3, [float("-inf")] * 3
for path in sys.argv[1:]:
    words = []
    for line in open(path):
        words.extend(line.split("#", 1)[0].split())
    nv = int(words[1])
    for i in range(nv):
        p = [float(w) for w in words[4 + 3 * i: 7 + 3 * i]]
        lo = [min(a, b) for a, b in zip(lo, p)]
        hi = [max(a, b) for a, b in zip(hi, p)]
print(max(b - a for a, b in zip(lo, hi)))
PY
}

case "$kind" in
  info)
    for f in "${inputs[@]}"; do
      if ! "$bin" info --json "$f" >"$tmp/ours.json" 2>"$tmp/err"; then
        report "FAIL info $f: shapespace: $(head -n 1 "$tmp/err")"
      elif ! "$oracle_dir/om_stats" "$f" >"$tmp/theirs.json" 2>"$tmp/err"; then
        report "FAIL info $f: OpenMesh could not read it: $(head -n 1 "$tmp/err")"
      else
        report "$(python3 "$tmp/compare.py" info "$f" "$tmp/ours.json" "$tmp/theirs.json")"
      fi
    done
    ;;
  param)
    for f in "${inputs[@]}"; do
      if ! "$bin" param --domain disk --method "$method" --spacing "$spacing" --on-flip keep "$f" \
        -o "$tmp/ours.off" >/dev/null 2>"$tmp/err"; then
        report "FAIL param $f: shapespace: $(head -n 1 "$tmp/err")"
      elif ! "$oracle_dir/cgal_param" "$f" "$method" "$spacing" >"$tmp/theirs.txt" 2>"$tmp/err"; then
        report "FAIL param $f: CGAL: $(head -n 1 "$tmp/err")"
      else
        report "$(python3 "$tmp/compare.py" param "$f ($method, $spacing)" "$tmp/ours.off" "$tmp/theirs.txt" 1e-10)"
      fi
    done
    ;;
  overlay)
    for ((i = 0; i < ${#inputs[@]}; i += 2)); do
      a="${inputs[i]}"
      b="${inputs[i + 1]}"
      name="$a + $b ($domain)"
      if ! "$bin" overlay --domain "$domain" "$a" "$b" -o "$tmp/ours.off" --stats >"$tmp/ours.json" 2>"$tmp/err"; then
        report "FAIL overlay $name: shapespace: $(head -n 1 "$tmp/err")"
      elif ! "$oracle_dir/cgal_overlay" --domain "$domain" "$a" "$b" --vertices "$tmp/theirs.txt" \
        >"$tmp/theirs.json" 2>"$tmp/err"; then
        report "FAIL overlay $name: CGAL: $(head -n 1 "$tmp/err")"
      else
        report "$(python3 "$tmp/compare.py" overlay "$name" "$domain" "$tmp/ours.json" "$tmp/ours.off" \
          "$tmp/theirs.json" "$tmp/theirs.txt" "$(extent "$a" "$b")")"
      fi
    done
    ;;
esac
exit "$failed"
