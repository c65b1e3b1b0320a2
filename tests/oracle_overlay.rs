//! Differential test of `shapespace::overlay` against CGAL's exact arrangement overlay
//! (`tests/oracles/bin/cgal_overlay`, built by `tests/oracles/build.sh`).
//!
//! Pairs come from `shapespace::gen` in every degenerate class — independent random
//! meshes, shared vertices, shared edges, snapped to a coarse grid, snapped and sharing,
//! a mesh and its refinement, a mesh and another mesh's refinement, identical meshes, a
//! mesh and its rotation — in the plane and on the sphere; in the plane also inputs side
//! by side, touching along a side or at one corner, and one nested inside a triangle of
//! the other (faces with holes). For each pair the vertex, edge
//! and face counts must equal CGAL's exactly (CGAL's meridian/pole split vertices removed;
//! plane faces include the unbounded face), and the vertex positions must match CGAL's
//! one-to-one within 1e-12.
//!
//! All pairs of one domain go to one driver process (a list file), and the two domains run
//! concurrently. `SHAPESPACE_OVERLAY_SEEDS` (default 26 seeds per class and domain: 624
//! pairs) scales the run.

mod common;

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use shapespace::gen::{self, GenError, GenOptions, Relation};
use shapespace::kernel::Point3;
use shapespace::mesh::io::write_off;
use shapespace::mesh::Mesh;

/// Position tolerance against CGAL's (exact, then rounded) vertex coordinates.
const TOL: f64 = 1e-12;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Domain {
    Plane,
    Sphere,
}

impl Domain {
    fn name(self) -> &'static str {
        match self {
            Domain::Plane => "plane",
            Domain::Sphere => "sphere",
        }
    }
}

const CLASSES: [&str; 14] = [
    "random",
    "share-vertices",
    "share-edges",
    "snapped",
    "snapped+share-edges",
    "snapped+share-vertices",
    "refinement",
    "refinement-of-other",
    "identical",
    "rotation",
    // Plane only: inputs that meet along their boundaries or not at all.
    "side-by-side",
    "touching-side",
    "touching-corner",
    "nested",
];

/// Classes without a counterpart on the sphere (where both inputs cover everything).
const PLANE_ONLY: [&str; 4] = ["side-by-side", "touching-side", "touching-corner", "nested"];

fn generate(d: Domain, n: usize, seed: u64, opts: &GenOptions<'_>) -> Result<Mesh, GenError> {
    match d {
        Domain::Plane => gen::plane(n, seed, opts),
        Domain::Sphere => gen::sphere(n, seed, opts),
    }
}

fn refine(d: Domain, m: &Mesh) -> Result<Mesh, GenError> {
    match d {
        Domain::Plane => gen::refine_plane(m),
        Domain::Sphere => gen::refine_sphere(m),
    }
}

/// The pair of class `class` for `seed`: sizes 20–200 vertices per mesh, varying with the
/// seed; grids 4–32 cells per unit (powers of two, so refinements are exact).
fn make_pair(d: Domain, class: usize, seed: u64) -> Result<(Mesh, Mesh), GenError> {
    let n1 = 20 + (seed as usize * 37 + class * 11) % 181;
    let n2 = 20 + (seed as usize * 53 + class * 7 + 90) % 181;
    let s = seed * 1000 + class as u64;
    let k = [4u32, 8, 16, 32][(seed % 4) as usize];
    let snapped = GenOptions {
        snap: Some(k),
        relation: Relation::None,
    };
    let plain = GenOptions::default();
    let with = |snap, relation| GenOptions { snap, relation };
    Ok(match CLASSES[class] {
        "random" => (generate(d, n1, s, &plain)?, generate(d, n2, s + 1, &plain)?),
        "share-vertices" => {
            let a = generate(d, n1, s, &plain)?;
            let rel = Relation::ShareVertices {
                other: &a,
                fraction: 0.5,
            };
            let b = generate(d, n2, s + 1, &with(None, rel))?;
            (a, b)
        }
        "share-edges" => {
            let a = generate(d, n1, s, &plain)?;
            let rel = Relation::ShareEdges {
                other: &a,
                fraction: 0.5,
            };
            let b = generate(d, n2 / 2, s + 1, &with(None, rel))?;
            (a, b)
        }
        "snapped" => (generate(d, n1, s, &snapped)?, generate(d, n2, s + 1, &snapped)?),
        "snapped+share-edges" => {
            let a = generate(d, n1, s, &snapped)?;
            let rel = Relation::ShareEdges {
                other: &a,
                fraction: 0.4,
            };
            let b = generate(d, n2 / 2, s + 1, &with(Some(k), rel))?;
            (a, b)
        }
        "snapped+share-vertices" => {
            let a = generate(d, n1, s, &snapped)?;
            let rel = Relation::ShareVertices {
                other: &a,
                fraction: 0.5,
            };
            let b = generate(d, n2, s + 1, &with(Some(k), rel))?;
            (a, b)
        }
        "refinement" => {
            let a = generate(d, n1 / 2, s, &snapped)?;
            let b = refine(d, &a)?;
            (a, b)
        }
        "refinement-of-other" => {
            let a = generate(d, n1, s, &snapped)?;
            let c = generate(d, n2 / 3, s + 1, &snapped)?;
            (a, refine(d, &c)?)
        }
        "identical" => {
            let a = generate(d, n1, s, &plain)?;
            (a.clone(), a)
        }
        // Both cover the unit square (corners included): shifted by whole units they
        // share no point, a side (overlapping collinear boundary edges), or one corner.
        "side-by-side" | "touching-side" | "touching-corner" => {
            let square = Mesh::from_triangles(
                vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
                &[[0, 1, 2], [0, 2, 3]],
            )
            .expect("unit square");
            let corners = with(
                None,
                Relation::ShareVertices {
                    other: &square,
                    fraction: 1.0,
                },
            );
            let a = generate(d, n1, s, &corners)?;
            let b = generate(d, n2, s + 1, &corners)?;
            let (dx, dy) = match CLASSES[class] {
                "side-by-side" => (2.0, 0.0),
                "touching-side" => (1.0, 0.0),
                _ => (1.0, 1.0),
            };
            (a, common::moved(&b, |p| [p[0] + dx, p[1] + dy, 0.0]))
        }
        "nested" => {
            // B shrunk into A's first triangle, so they do not touch.
            let a = generate(d, n1, s, &plain)?;
            let b = generate(d, n2, s + 1, &plain)?;
            let b = common::shrunk_into_first_triangle(&a, &b);
            (a, b)
        }
        _ => {
            let a = generate(d, n1, s, &plain)?;
            let b = match d {
                Domain::Plane => gen::rotate_plane(&a, s)?,
                Domain::Sphere => gen::rotate_sphere(&a, s)?,
            };
            (a, b)
        }
    })
}

/// CGAL's answer for one pair.
#[derive(Debug, Default, Clone)]
struct Cgal {
    vertices: usize,
    edges: usize,
    faces: usize,
    error: Option<String>,
}

struct Case {
    domain: Domain,
    class: usize,
    seed: u64,
    a: Mesh,
    b: Mesh,
    verts: PathBuf,
}

/// Runs the driver on a list of pairs; returns one answer per line of the list.
fn run_driver(oracle: &Path, d: Domain, list: &Path, count: usize) -> Vec<Cgal> {
    let out = Command::new(oracle)
        .args(["--domain", d.name(), "--list"])
        .arg(list)
        .output()
        .expect("run cgal_overlay");
    assert!(
        out.status.success(),
        "cgal_overlay failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut answers = vec![
        Cgal {
            error: Some("no answer".into()),
            ..Cgal::default()
        };
        count
    ];
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("driver JSON");
        let Some(i) = v["pair"].as_u64().map(|i| i as usize).filter(|&i| i < count) else {
            continue;
        };
        let get = |k: &str| v[k].as_u64().unwrap_or(u64::MAX) as usize;
        answers[i] = Cgal {
            vertices: get("vertices"),
            edges: get("edges"),
            faces: get("faces"),
            error: v["error"].as_str().map(str::to_owned),
        };
    }
    answers
}

fn read_points(path: &Path) -> Vec<Point3> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines()
        .filter_map(|l| {
            let c: Vec<f64> = l.split_whitespace().filter_map(|t| t.parse().ok()).collect();
            (c.len() == 3).then(|| [c[0], c[1], c[2]])
        })
        .collect()
}

/// Matches `ours` to `theirs` one-to-one within [`TOL`] (grid hashing with cells much
/// larger than the tolerance; each CGAL vertex takes the nearest unused one of ours).
/// Returns the number of CGAL vertices without a partner.
fn unmatched(ours: &[Point3], theirs: &[Point3]) -> usize {
    const CELL: f64 = 1e-9;
    let key = |p: Point3| p.map(|c| (c / CELL).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, &p) in ours.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let mut used = vec![false; ours.len()];
    let mut missing = 0;
    for &q in theirs {
        let k = key(q);
        let mut best: Option<(f64, usize)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for &i in grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]).into_iter().flatten() {
                        let p = ours[i];
                        let dist = (0..3).map(|j| (p[j] - q[j]).abs()).fold(0.0, f64::max);
                        if !used[i] && dist <= TOL && best.is_none_or(|(bd, _)| dist < bd) {
                            best = Some((dist, i));
                        }
                    }
                }
            }
        }
        match best {
            Some((_, i)) => used[i] = true,
            None => missing += 1,
        }
    }
    missing
}

#[test]
fn overlay_matches_cgal_on_every_degenerate_class() {
    let Some(oracle) = common::oracle("cgal_overlay") else {
        return;
    };
    let seeds: u64 = std::env::var("SHAPESPACE_OVERLAY_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(26);
    let dir = tempfile::tempdir().expect("tempdir");
    let mut cases: Vec<Case> = Vec::new();
    let mut gen_failures = Vec::new();
    for d in [Domain::Plane, Domain::Sphere] {
        for (class, name) in CLASSES.iter().enumerate() {
            if d == Domain::Sphere && PLANE_ONLY.contains(name) {
                continue;
            }
            for seed in 0..seeds {
                match make_pair(d, class, seed) {
                    Ok((a, b)) => {
                        let verts = dir.path().join(format!("{}-{class}-{seed}.v", d.name()));
                        cases.push(Case {
                            domain: d,
                            class,
                            seed,
                            a,
                            b,
                            verts,
                        });
                    }
                    Err(e) => gen_failures.push(format!("{} {name} seed {seed}: {e}", d.name())),
                }
            }
        }
    }
    // Rotation of a plane mesh may break a near-degenerate face (reported, never silently
    // used); everything else must generate.
    assert!(
        gen_failures.len() <= cases.len() / 100,
        "generator failures: {gen_failures:#?}"
    );

    // Write the files and one list per domain, then run both drivers concurrently.
    let mut lists: HashMap<&str, (PathBuf, Vec<usize>)> = HashMap::new();
    for (i, c) in cases.iter().enumerate() {
        let stem = dir
            .path()
            .join(format!("{}-{}-{}", c.domain.name(), c.class, c.seed));
        let (pa, pb) = (stem.with_extension("a.off"), stem.with_extension("b.off"));
        write_off(&pa, &c.a.topology, &c.a.positions).expect("write A");
        write_off(&pb, &c.b.topology, &c.b.positions).expect("write B");
        let entry = lists
            .entry(c.domain.name())
            .or_insert_with(|| (dir.path().join(format!("{}.list", c.domain.name())), Vec::new()));
        entry.1.push(i);
        let mut line = String::new();
        let _ = writeln!(line, "{} {} {}", pa.display(), pb.display(), c.verts.display());
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&entry.0)
            .expect("list");
        std::io::Write::write_all(&mut f, line.as_bytes()).expect("list");
    }
    let mut answers: Vec<Option<Cgal>> = vec![None; cases.len()];
    std::thread::scope(|scope| {
        let handles: Vec<_> = lists
            .iter()
            .map(|(name, (list, idx))| {
                let d = if *name == "plane" {
                    Domain::Plane
                } else {
                    Domain::Sphere
                };
                let oracle = &oracle;
                scope.spawn(move || (idx.clone(), run_driver(oracle, d, list, idx.len())))
            })
            .collect();
        for h in handles {
            let (idx, res) = h.join().expect("driver thread");
            for (i, r) in idx.into_iter().zip(res) {
                answers[i] = Some(r);
            }
        }
    });

    let mut failures = Vec::new();
    let mut per_class: HashMap<(&str, &str), (usize, usize)> = HashMap::new();
    for (c, ans) in cases.iter().zip(answers) {
        let label = format!("{} {} seed {}", c.domain.name(), CLASSES[c.class], c.seed);
        let tally = per_class.entry((c.domain.name(), CLASSES[c.class])).or_default();
        tally.0 += 1;
        let cgal = ans.unwrap_or_default();
        if let Some(e) = &cgal.error {
            failures.push(format!("{label}: CGAL failed: {e}"));
            tally.1 += 1;
            continue;
        }
        let ours = match c.domain {
            Domain::Plane => shapespace::overlay::overlay_plane(&c.a, &c.b),
            Domain::Sphere => shapespace::overlay::overlay_sphere(&c.a, &c.b),
        };
        let ours = match ours {
            Ok(o) => o,
            Err(e) => {
                failures.push(format!("{label}: overlay failed: {e}"));
                tally.1 += 1;
                continue;
            }
        };
        let s = ours.stats();
        if (s.vertices, s.edges, s.faces) != (cgal.vertices, cgal.edges, cgal.faces) {
            failures.push(format!(
                "{label}: V/E/F {}/{}/{} but CGAL {}/{}/{}",
                s.vertices, s.edges, s.faces, cgal.vertices, cgal.edges, cgal.faces
            ));
            tally.1 += 1;
            continue;
        }
        let theirs = read_points(&c.verts);
        let positions = ours.vertex_positions();
        let missing = unmatched(&positions, &theirs);
        if theirs.len() != cgal.vertices || positions.len() != cgal.vertices || missing > 0 {
            failures.push(format!(
                "{label}: {missing} of CGAL's {} vertices have no partner within {TOL} among our {}",
                theirs.len(),
                positions.len()
            ));
            tally.1 += 1;
        }
    }
    let mut summary: Vec<_> = per_class.into_iter().collect();
    summary.sort();
    for ((d, class), (n, bad)) in &summary {
        eprintln!("{d:>6} {class:<24} {n:>4} pairs, {bad} mismatches");
    }
    eprintln!("{} pairs compared with CGAL", cases.len());
    assert!(cases.len() >= 500 || seeds < 26, "too few pairs: {}", cases.len());
    assert!(
        failures.is_empty(),
        "{} of {} pairs differ from CGAL:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
