//! Writes seed corpora for the fuzz targets that read bytes (`fuzz/campaign.sh` runs it):
//! small cut-outs of real meshes as OBJ, OFF and PLY files, and `.ssa` / `.ssp` streams
//! made from them, so that a campaign starts from files that reach deep into each reader.
//!
//! ```sh
//! cargo run --release --example fuzz_seeds -- ../shared/data/meshes OUT_DIR
//! ```
//! Writes `OUT_DIR/{read_obj,read_off,read_ply,anim_decode,space_decode}/`. A cut-out is a
//! breadth-first patch of faces around one face of a mesh (4, 16 and 48 faces), so each
//! seed is a few hundred bytes to a few kilobytes.

use std::collections::VecDeque;
use std::fs;
use std::path::{Path, PathBuf};

use shapespace::anim::{compress, Options};
use shapespace::mesh::io::write::{write_obj_to, write_off_to, write_ply_to};
use shapespace::mesh::FaceId;
use shapespace::space::{Origin, Space};
use shapespace::{load, Mesh, Point3, ShapeSet, VertexData};

/// Faces per cut-out: a few triangles, a small disk, a larger patch.
const PATCH_FACES: [usize; 3] = [4, 16, 48];

fn main() {
    if let Err(e) = run() {
        eprintln!("fuzz_seeds: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [meshes, out] = args.as_slice() else {
        return Err("usage: fuzz_seeds MESH_DIR OUT_DIR".into());
    };
    let out = PathBuf::from(out);
    let targets = ["read_obj", "read_off", "read_ply", "anim_decode", "space_decode"];
    for t in targets {
        fs::create_dir_all(out.join(t))?;
    }
    let mut paths: Vec<PathBuf> = fs::read_dir(meshes)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("obj" | "off" | "ply")
            )
        })
        .collect();
    paths.sort();
    let mut written = 0;
    for path in &paths {
        let Ok(mesh) = load(path) else {
            eprintln!("fuzz_seeds: skipping {} (does not load)", path.display());
            continue;
        };
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
        for &k in &PATCH_FACES {
            let Some(patch) = cut_out(&mesh, k) else { continue };
            let name = format!("{stem}-{k}");
            written += write_seeds(&out, &name, &patch)?;
        }
    }
    println!("fuzz_seeds: {written} seed files in {}", out.display());
    Ok(())
}

/// The first `k` faces reached breadth-first from face 0 across shared edges, as a mesh
/// of its own (`None` if the patch is not a manifold surface).
fn cut_out(mesh: &Mesh, k: usize) -> Option<Mesh> {
    let t = &mesh.topology;
    let mut seen = vec![false; t.face_count()];
    let mut picked = Vec::with_capacity(k);
    let mut queue = VecDeque::from([FaceId(0)]);
    seen[0] = true;
    while let Some(f) = queue.pop_front() {
        picked.push(f);
        if picked.len() == k {
            break;
        }
        for h in t.face_halfedges(f) {
            let g = t.face(h.twin());
            if !g.is_none() && !std::mem::replace(&mut seen[g.index()], true) {
                queue.push_back(g);
            }
        }
    }
    let sub = t.submesh(&picked).ok()?;
    let positions = sub.vertices.pull_back(&mesh.positions)?;
    Some(Mesh {
        topology: sub.topology,
        positions,
    })
}

/// Writes the patch as OBJ, OFF, binary and ASCII PLY, and as a 4-frame animation and a
/// 2-base space; returns the number of files.
fn write_seeds(out: &Path, name: &str, patch: &Mesh) -> Result<usize, Box<dyn std::error::Error>> {
    let (t, p) = (&patch.topology, &patch.positions);
    let mut bytes = Vec::new();
    write_obj_to(&mut bytes, t, p)?;
    fs::write(out.join("read_obj").join(format!("{name}.obj")), &bytes)?;
    bytes.clear();
    write_off_to(&mut bytes, t, p)?;
    fs::write(out.join("read_off").join(format!("{name}.off")), &bytes)?;
    bytes.clear();
    write_ply_to(&mut bytes, t, p)?;
    fs::write(out.join("read_ply").join(format!("{name}-binary.ply")), &bytes)?;
    fs::write(
        out.join("read_ply").join(format!("{name}-ascii.ply")),
        ascii_ply(patch),
    )?;

    // Frames: the patch scaled and shifted a little, so the PCA has more than one basis.
    let frames: Vec<VertexData<Point3>> = (0..4)
        .map(|i| {
            let s = 1.0 + 0.1 * f64::from(i);
            VertexData::from_vec(
                p.values()
                    .iter()
                    .map(|q| [q[0] * s, q[1] + 0.01 * f64::from(i), q[2]])
                    .collect(),
            )
        })
        .collect();
    let names = (1..=frames.len()).map(|i| format!("{i:04}")).collect();
    let set = ShapeSet::new(t.clone(), names, frames)?;
    let ssa = compress(&set, &Options::default())?;
    fs::write(out.join("anim_decode").join(format!("{name}.ssa")), &ssa.bytes)?;
    let two = ShapeSet::new(
        t.clone(),
        vec!["a".into(), "b".into()],
        set.geometries()[..2].to_vec(),
    )?;
    let ssp = Space::new(two, Origin::SameConnectivity).to_bytes()?;
    fs::write(out.join("space_decode").join(format!("{name}.ssp")), ssp)?;
    Ok(6)
}

/// The patch as an ASCII PLY (the library writes binary only).
fn ascii_ply(patch: &Mesh) -> String {
    let t = &patch.topology;
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        t.vertex_count(),
        t.face_count()
    );
    for q in patch.positions.values() {
        s += &format!("{} {} {}\n", q[0], q[1], q[2]);
    }
    for f in t.faces() {
        let corners: Vec<String> = t.face_vertices(f).map(|v| v.index().to_string()).collect();
        s += &format!("{} {}\n", corners.len(), corners.join(" "));
    }
    s
}
