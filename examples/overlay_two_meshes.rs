//! Overlays two meshes of your own on the sphere with only the crate's root API: embeds
//! each closed genus-0 mesh on the unit sphere, overlays the two embeddings exactly and
//! writes the common mesh with the first input's geometry.
//!
//! ```sh
//! cargo run --release --example overlay_two_meshes -- A.off B.obj common.obj
//! ```
//! Without arguments it overlays two built-in shapes: an octahedron and a turned copy.

use shapespace::{embed_sphere, load, overlay_sphere_embeddings, save, Mesh, SphereMethod};

fn main() {
    if let Err(e) = run() {
        eprintln!("overlay_two_meshes: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (a, b, out) = match args.as_slice() {
        [a, b, out] => (load(a)?, load(b)?, out.clone()),
        [] => (octahedron(0.0)?, octahedron(0.5)?, "common.obj".to_string()),
        _ => return Err("usage: overlay_two_meshes [A B OUT]".into()),
    };
    // Each input on the sphere: the directions are checked to be an exact embedding.
    let ea = embed_sphere(&a, SphereMethod::Stereo, &Default::default(), &mut |_, _| {})?;
    let eb = embed_sphere(&b, SphereMethod::Stereo, &Default::default(), &mut |_, _| {})?;
    // Checked embeddings go to the overlay as they are, without a second check.
    let o = overlay_sphere_embeddings(&ea.embedding, &eb.embedding)?;
    let common = o.common_mesh()?;
    let crossings = o.provenance.values().iter().filter(|p| p.is_crossing()).count();
    println!(
        "overlay: {} vertices ({crossings} edge crossings), common mesh of {} triangles",
        o.stats.vertices,
        common.topology.face_count()
    );
    // The common mesh carries A's geometry through the provenance of its vertices.
    let geometry = common.geometry_a(&a.topology, &a.positions);
    save(
        &out,
        &Mesh {
            topology: common.topology.clone(),
            positions: geometry,
        },
    )?;
    println!("wrote {out}");
    Ok(())
}

/// The regular octahedron turned by `angle` radians about the axis (1, 2, 3).
fn octahedron(angle: f64) -> Result<Mesh, shapespace::MeshError> {
    let p: Vec<[f64; 3]> = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ]
    .into_iter()
    .map(|v| turn(v, [1.0, 2.0, 3.0], angle))
    .collect();
    let f = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    Mesh::from_triangles(p, &f)
}

/// `v` turned by `angle` about `axis` (Rodrigues' formula).
fn turn(v: [f64; 3], axis: [f64; 3], angle: f64) -> [f64; 3] {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let k = axis.map(|x| x / n);
    let (s, c) = angle.sin_cos();
    let kxv = [
        k[1] * v[2] - k[2] * v[1],
        k[2] * v[0] - k[0] * v[2],
        k[0] * v[1] - k[1] * v[0],
    ];
    let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    [0, 1, 2].map(|i| v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c))
}
