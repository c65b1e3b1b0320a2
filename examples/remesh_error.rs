//! The resampling error of `remesh` per refinement level: each shared base (bunny, spot,
//! cheburashka, fandisk, or the mesh files given as arguments) is embedded on the sphere,
//! aligned to the first automatically, sampled at levels 0..=6, and compared with its
//! original by the two-sided Hausdorff distance (vertex-sampled, `bvh`), relative to the
//! bounding-box diagonal. Then, at level 6, where the error sits: the original vertices
//! farthest from the sampled surface, against the dihedral angles of their edges.
//!
//! `cargo run --release --example remesh_error [-- MESH...]` (the shared folder is
//! `../shared/data/meshes` beside the checkout, or `$SHAPESPACE_MESH_DIR`).

use shapespace::bvh::{hausdorff, TriangleBvh};
use shapespace::kernel::{vec, Point3};
use shapespace::mesh::{io, Mesh};
use shapespace::remesh::{align_bases, sample_bases, Correspondence, Refinement, RemeshOptions};
use std::path::PathBuf;

#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut paths: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    if paths.is_empty() {
        let dir = std::env::var_os("SHAPESPACE_MESH_DIR").map_or_else(
            || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/meshes"),
            PathBuf::from,
        );
        paths = ["bunny.off", "spot.obj", "cheburashka.off", "fandisk.off"]
            .iter()
            .map(|n| dir.join(n))
            .collect();
    }
    let meshes: Vec<Mesh> = paths.iter().map(io::load).collect::<Result<_, _>>()?;
    let names: Vec<String> = paths
        .iter()
        .map(|p| {
            p.file_stem()
                .map_or("?".into(), |s| s.to_string_lossy().into_owned())
        })
        .collect();
    let mut aligned = align_bases(
        &meshes,
        &names,
        &Correspondence::Automatic,
        &RemeshOptions::default(),
        &mut |_, _, _, _| {},
    )?;
    for b in &aligned {
        let r = &b.report;
        println!(
            "{}: embed {:.2} s, align {:.2} s, {} splits, method {:?}",
            r.name,
            r.seconds[0],
            r.seconds[1],
            r.splits,
            r.alignment.map(|a| a.method)
        );
    }
    let originals: Vec<TriangleBvh> = meshes
        .iter()
        .map(|m| TriangleBvh::new(&m.topology, &m.positions))
        .collect::<Result<_, _>>()?;
    print!("{:>5} {:>7}", "level", "verts");
    for n in &names {
        print!(" {:>12}", n);
    }
    println!("   (relative two-sided Hausdorff, %)");
    let mut refinement = Refinement::icosahedron();
    let mut last = None;
    for level in 0..=6 {
        if level > 0 {
            refinement = refinement.refine();
        }
        let shapes = sample_bases(&mut aligned, &refinement, &mut |_, _, _, _| {})?;
        print!("{level:>5} {:>7}", refinement.topology().vertex_count());
        for (g, original) in shapes.geometries().iter().zip(&originals) {
            let sampled = TriangleBvh::new(shapes.topology(), g)?;
            print!(" {:>12.4}", 100.0 * hausdorff(&sampled, original)?.relative);
        }
        let walk: Vec<String> = aligned
            .iter()
            .map(|b| {
                format!(
                    "{:.1}",
                    b.report.walk.steps as f64 / b.report.walk.queries.max(1) as f64
                )
            })
            .collect();
        println!(
            "   steps/query {}, sample s {:.3}",
            walk.join(" "),
            aligned.iter().map(|b| b.report.seconds[2]).sum::<f64>()
        );
        last = Some(shapes);
    }
    let Some(shapes) = last else { return Ok(()) };
    println!("\nlevel 6: where the error is (original vertices by distance to the sampled surface)");
    for ((g, mesh), name) in shapes.geometries().iter().zip(&meshes).zip(&names) {
        let sampled = TriangleBvh::new(shapes.topology(), g)?;
        let t = &mesh.topology;
        let p = mesh.positions.values();
        let diag = {
            let (lo, hi) = TriangleBvh::new(t, &mesh.positions)?.bounding_box();
            vec::norm(vec::sub(hi, lo))
        };
        let normal = |f: shapespace::mesh::FaceId| {
            let [a, b, c] = t.triangle(f).map(|v| p[v.index()]);
            vec::normalize(vec::cross(vec::sub(b, a), vec::sub(c, a)))
        };
        // The largest dihedral angle (between face normals, degrees) at each vertex.
        let sharp: Vec<f64> = t
            .vertices()
            .map(|v| {
                t.outgoing(v)
                    .map(|h| {
                        let (f, g) = (t.face(h), t.face(h.twin()));
                        vec::dot(normal(f), normal(g))
                            .clamp(-1.0, 1.0)
                            .acos()
                            .to_degrees()
                    })
                    .fold(0.0f64, f64::max)
            })
            .collect();
        let mut d: Vec<(f64, usize)> = p
            .iter()
            .enumerate()
            .map(|(i, &q): (usize, &Point3)| {
                (
                    sampled.closest_point(q).map_or(f64::NAN, |c| c.distance) / diag,
                    i,
                )
            })
            .collect();
        d.sort_by(|a, b| b.0.total_cmp(&a.0));
        let top = (d.len() / 100).max(1);
        let over = |v: &[(f64, usize)], deg: f64| {
            v.iter().filter(|(_, i)| sharp[*i] > deg).count() as f64 / v.len() as f64
        };
        let median = |mut x: Vec<f64>| {
            x.sort_by(f64::total_cmp);
            x[x.len() / 2]
        };
        println!(
            "{name}: max {:.4} %, worst 1 % of vertices: median dihedral {:.1}° (all: {:.1}°), \
             share at a dihedral > 30°: {:.0} % (all: {:.0} %), worst vertex {} at {:.1}°",
            100.0 * d[0].0,
            median(d[..top].iter().map(|(_, i)| sharp[*i]).collect()),
            median(sharp.clone()),
            100.0 * over(&d[..top], 30.0),
            100.0 * over(&d, 30.0),
            d[0].1,
            sharp[d[0].1]
        );
    }
    Ok(())
}
