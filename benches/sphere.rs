//! Sphere embedding time and distortion per method on every shared closed genus-0 mesh
//! (issue 4, item 8; `axis` and `simplify` from issue 21). `cargo bench --bench sphere` prints one table row per mesh and
//! method: wall time (one run, release), the map used, relaxation sweeps, exact validity,
//! the mean symmetric area distortion `mean |ln r_f|` (0 = area preserving; the number to
//! compare by), and area ratio / angle distortion (min / mean / max, see
//! `param::distortion`).
//!
//! `SHAPESPACE_BENCH_MESHES=a.off,b.obj` restricts the meshes by file name (e.g.
//! `horse.obj,armadillo.obj` for the sphere-method figures). The last column is the
//! normalized L² stretch (1 = isometric up to scale).

use std::path::PathBuf;
use std::time::Instant;

use shapespace::embed::check_sphere;
use shapespace::mesh::io;
use shapespace::param::sphere::{embed_sphere, SphereMap, SphereMethod, SphereOptions};
use shapespace::param::TopologySummary;

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

fn meshes() -> Vec<PathBuf> {
    // As the tests: `$SHAPESPACE_MESH_DIR`, else `../shared/data/meshes` beside the checkout.
    let dir = std::env::var_os("SHAPESPACE_MESH_DIR").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/meshes"),
        PathBuf::from,
    );
    let only: Option<Vec<String>> = std::env::var("SHAPESPACE_BENCH_MESHES")
        .ok()
        .map(|s| s.split(',').map(str::to_string).collect());
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("off" | "obj" | "ply")
        ) && only.as_ref().is_none_or(|o| o.iter().any(|x| x == name))
    });
    files.sort();
    files
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` runs this too: keep it quick then.
    if std::env::args().any(|a| a == "--test" || a == "--list") {
        return;
    }
    println!(
        "{:<18} {:>7} {:>8} {:>9} {:<22} {:>6} {:>5} {:>9}  {:<26} {:<26} {:>9}",
        "mesh",
        "faces",
        "method",
        "seconds",
        "map",
        "sweeps",
        "valid",
        "|ln r|",
        "area r min/mean/max",
        "angle min/mean/max",
        "stretch"
    );
    for path in meshes() {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("?")
            .to_string();
        let Ok(mesh) = io::load(&path) else {
            println!("{name:<18} unreadable");
            continue;
        };
        if !TopologySummary::of(&mesh.topology).is_sphere() {
            continue;
        }
        for method in [
            SphereMethod::Star,
            SphereMethod::Stereo,
            SphereMethod::Relax,
            SphereMethod::Axis,
            SphereMethod::Simplify,
        ] {
            let t = Instant::now();
            let r = embed_sphere(&mesh, method, &SphereOptions::default(), &mut |_, _| {});
            let secs = t.elapsed().as_secs_f64();
            match r {
                Ok(e) => {
                    let map = match e.map {
                        SphereMap::Central {
                            from_lp, mirrored, ..
                        } => {
                            format!(
                                "central{}{}",
                                if from_lp { "+lp" } else { "" },
                                if mirrored { "+mirror" } else { "" }
                            )
                        }
                        SphereMap::Stereographic { .. } => "stereographic".to_string(),
                        SphereMap::Gnomonic {
                            stereographic_defects,
                            ..
                        } => format!("gnomonic({stereographic_defects})"),
                        SphereMap::Cylindrical { mirrored, .. } => {
                            format!("cylindrical{}", if mirrored { "+mirror" } else { "" })
                        }
                        SphereMap::Simplified { report } => {
                            format!("simplified({} relaxed)", report.relaxed_insertions)
                        }
                    };
                    let valid = check_sphere(&mesh.topology, e.embedding.directions()).is_ok();
                    let (a, g) = (e.distortion.area_summary, e.distortion.angle_summary);
                    println!(
                        "{name:<18} {:>7} {:>8} {secs:>9.3} {map:<22} {:>6} {:>5} {:>9.3}  {:<26} {:<26} {:>9.3}",
                        mesh.topology.face_count(),
                        method.name(),
                        e.relax.map_or(0, |r| r.iterations),
                        valid,
                        e.distortion.area_log.mean,
                        format!("{:.3}/{:.3}/{:.1}", a.min, a.mean, a.max),
                        format!("{:.3}/{:.3}/{:.1}", g.min, g.mean, g.max),
                        e.distortion.stretch,
                    );
                }
                Err(err) => {
                    let msg = err.to_string();
                    let short: String = msg.chars().take(60).collect();
                    println!(
                        "{name:<18} {:>7} {:>8} {secs:>9.3} error: {short}",
                        mesh.topology.face_count(),
                        method.name()
                    );
                }
            }
        }
    }
}
