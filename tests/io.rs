//! Mesh file I/O: round trips through every writer, the shared meshes, every class of
//! malformed input with its specific error and line, fan triangulation, and the glTF
//! document structure.

mod common;

use common::with_isolated_vertex;

use shapespace::kernel::Point3;
use shapespace::mesh::io::{
    self, FacePolicy, Format, IoError, LoadError, Location, PolygonDefect, ReadOptions, Soup,
};
use shapespace::mesh::{Mesh, MeshError, Topology, VertexData};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A torus grid of `n × m` quads split into triangles, with coordinates that are not
/// short decimals (so text round trips are a real test of the number formatting).
fn torus(n: usize, m: usize) -> Mesh {
    let mut positions = Vec::with_capacity(n * m);
    for i in 0..n {
        for j in 0..m {
            let u = std::f64::consts::TAU * i as f64 / n as f64;
            let v = std::f64::consts::TAU * j as f64 / m as f64;
            positions.push([
                (2.0 + v.cos()) * u.cos(),
                (2.0 + v.cos()) * u.sin(),
                v.sin() * 1e-3,
            ]);
        }
    }
    let id = |i: usize, j: usize| ((i % n) * m + (j % m)) as u32;
    let mut tris = Vec::with_capacity(2 * n * m);
    for i in 0..n {
        for j in 0..m {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::from_triangles(positions, &tris).expect("torus is a valid mesh")
}

/// An open grid of `n × n` planar quads (z = 0) as a polygon topology.
fn quad_grid(n: usize) -> (Topology, VertexData<Point3>) {
    let k = n + 1;
    let positions: Vec<Point3> = (0..k * k)
        .map(|i| [(i % k) as f64 * 0.1, (i / k) as f64 * 0.3, 0.0])
        .collect();
    let mut offsets = vec![0];
    let mut corners = Vec::new();
    for r in 0..n {
        for c in 0..n {
            let v = (r * k + c) as u32;
            corners.extend_from_slice(&[v, v + 1, v + 1 + k as u32, v + k as u32]);
            offsets.push(corners.len());
        }
    }
    let topo = Topology::from_polygons(k * k, &offsets, &corners).expect("grid is a valid mesh");
    (topo, VertexData::from_vec(positions))
}

fn bits(p: &[Point3]) -> Vec<[u64; 3]> {
    p.iter().map(|q| q.map(f64::to_bits)).collect()
}

fn dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write test file");
    p
}

/// A PLY file of `mesh` in the given encoding ("ascii", "binary_big_endian",
/// "binary_little_endian"), written independently of the library's writer: float64
/// coordinates, `int` indices with a `uchar` count, and extra properties and an extra
/// element around them to exercise skipping.
fn ply_bytes(mesh: &Mesh, format: &str) -> Vec<u8> {
    let t = &mesh.topology;
    let mut out = Vec::new();
    write!(
        out,
        "ply\r\nformat {format} 1.0\ncomment test\nelement vertex {}\nproperty uchar flag\nproperty double z\n\
         property double x\nproperty float quality\nproperty double y\nelement face {}\n\
         property list uchar int vertex_indices\nproperty list uchar float texcoord\nelement material 2\n\
         property list ushort uchar name\nproperty int id\nend_header\n",
        t.vertex_count(),
        t.face_count()
    )
    .unwrap();
    let big = format == "binary_big_endian";
    let f64b = |x: f64| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    let i32b = |x: i32| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    let f32b = |x: f32| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    for p in mesh.positions.values() {
        if format == "ascii" {
            writeln!(out, "7 {:?} {:?} 0.5 {:?}", p[2], p[0], p[1]).unwrap();
        } else {
            out.push(7);
            out.extend_from_slice(&f64b(p[2]));
            out.extend_from_slice(&f64b(p[0]));
            out.extend_from_slice(&f32b(0.5));
            out.extend_from_slice(&f64b(p[1]));
        }
    }
    for f in t.faces() {
        let vs: Vec<u32> = t.face_vertices(f).map(|v| v.0).collect();
        if format == "ascii" {
            write!(out, "{}", vs.len()).unwrap();
            for v in &vs {
                write!(out, " {v}").unwrap();
            }
            writeln!(out, " 2 0.25 0.75").unwrap();
        } else {
            out.push(vs.len() as u8);
            for &v in &vs {
                out.extend_from_slice(&i32b(v as i32));
            }
            out.push(2);
            out.extend_from_slice(&f32b(0.25));
            out.extend_from_slice(&f32b(0.75));
        }
    }
    for id in 0..2 {
        if format == "ascii" {
            writeln!(out, "3 65 66 67 {id}").unwrap();
        } else {
            let n: u16 = 3;
            out.extend_from_slice(&if big { n.to_be_bytes() } else { n.to_le_bytes() });
            out.extend_from_slice(b"ABC");
            out.extend_from_slice(&i32b(id));
        }
    }
    out
}

fn parse_err(format: Format, text: &str) -> IoError {
    match io::from_bytes(format, text.as_bytes()) {
        Ok(s) => panic!(
            "expected an error for {text:?}, got {} triangles",
            s.triangles.len()
        ),
        Err(e) => e,
    }
}

#[track_caller]
fn assert_parse(format: Format, text: &str, want_line: usize, fragment: &str) {
    match parse_err(format, text) {
        IoError::Parse { line, message } => {
            assert_eq!(line, want_line, "line of {message:?} for {text:?}");
            assert!(
                message.contains(fragment),
                "message {message:?} lacks {fragment:?}"
            );
        }
        other => panic!("expected a parse error for {text:?}, got {other}"),
    }
}

// ---------------------------------------------------------------- round trips

#[test]
fn every_writer_round_trips_bit_identically() {
    let mesh = torus(12, 7);
    let d = dir();
    let want = bits(mesh.positions.values());
    let want_tris = mesh.topology.triangles();
    for name in ["t.off", "t.obj", "t.ply", "T.PLY", "t.OFF"] {
        let path = d.path().join(name);
        io::save(&path, &mesh).unwrap();
        let soup = io::read_soup(&path).unwrap();
        assert_eq!(bits(&soup.positions), want, "{name}");
        assert_eq!(soup.triangles, want_tris, "{name}");
        let back = io::load(&path).unwrap();
        assert_eq!(back.topology, mesh.topology, "{name}");
    }
}

#[test]
fn independently_written_ply_reads_in_every_encoding() {
    let mesh = torus(9, 5);
    let d = dir();
    let want = bits(mesh.positions.values());
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let path = write_file(d.path(), &format!("{format}.ply"), &ply_bytes(&mesh, format));
        let soup = io::read_soup(&path).unwrap();
        assert_eq!(bits(&soup.positions), want, "{format}");
        assert_eq!(soup.triangles, mesh.topology.triangles(), "{format}");
    }
}

#[test]
fn polygon_meshes_round_trip_as_fans() {
    let (topo, pos) = quad_grid(4);
    let d = dir();
    for name in ["q.off", "q.obj", "q.ply"] {
        let path = d.path().join(name);
        match name {
            "q.off" => io::write_off(&path, &topo, &pos),
            "q.obj" => io::write_obj(&path, &topo, &pos),
            _ => io::write_ply(&path, &topo, &pos),
        }
        .unwrap();
        let soup = io::read_soup(&path).unwrap();
        assert_eq!(bits(&soup.positions), bits(pos.values()), "{name}");
        let mut want = Vec::new();
        for f in topo.faces() {
            let c: Vec<u32> = topo.face_vertices(f).map(|v| v.0).collect();
            want.push([c[0], c[1], c[2]]);
            want.push([c[0], c[2], c[3]]);
        }
        assert_eq!(soup.triangles, want, "{name}");
        io::load(&path).unwrap();
    }
}

#[test]
fn special_values_round_trip_through_text() {
    // Negative zero, subnormals, extremes: the writer's notation must read back exactly.
    let values = [
        -0.0,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        0.1 + 0.2,
        -1e-300,
        123456789.0,
    ];
    let positions: Vec<Point3> = (0..4)
        .map(|i| [values[i], values[i + 1], values[i + 3]])
        .collect();
    let topo = Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]]).unwrap();
    let pos = VertexData::from_vec(positions.clone());
    let d = dir();
    for name in ["s.off", "s.obj", "s.ply"] {
        let path = d.path().join(name);
        match name {
            "s.off" => io::write_off(&path, &topo, &pos),
            "s.obj" => io::write_obj(&path, &topo, &pos),
            _ => io::write_ply(&path, &topo, &pos),
        }
        .unwrap();
        assert_eq!(
            bits(&io::read_soup(&path).unwrap().positions),
            bits(&positions),
            "{name}"
        );
    }
}

/// Faces formatted ahead of time (in parallel or on one thread) give the same file as
/// `write_off`, across several formatting chunks, and the count is still checked.
#[test]
fn preformatted_off_faces_write_the_same_bytes() {
    let mesh = torus(150, 130); // 39,000 faces: more than one chunk
    let d = dir();
    let (plain, early) = (d.path().join("plain.off"), d.path().join("early.off"));
    io::write_off(&plain, &mesh.topology, &mesh.positions).unwrap();
    let want = std::fs::read(&plain).unwrap();
    for faces in [
        io::OffFaces::new(&mesh.topology),
        io::OffFaces::on_this_thread(&mesh.topology),
    ] {
        io::write_off_with_faces(&early, &faces, &mesh.positions).unwrap();
        assert!(std::fs::read(&early).unwrap() == want, "same bytes as write_off");
        let short = VertexData::from_vec(vec![[0.0; 3]; 3]);
        let err = io::write_off_with_faces(d.path().join("x.off"), &faces, &short).unwrap_err();
        assert!(matches!(err, io::WriteError::Invalid { .. }), "{err}");
        assert!(!d.path().join("x.off").exists());
    }
}

#[test]
fn failed_write_leaves_no_file_and_keeps_the_old_one() {
    let mesh = torus(4, 3);
    let d = dir();
    let path = d.path().join("m.off");
    io::save(&path, &mesh).unwrap();
    let before = std::fs::read(&path).unwrap();
    // Wrong position count: refused before anything is written.
    let short = VertexData::from_vec(vec![[0.0; 3]; 3]);
    let err = io::write_off(&path, &mesh.topology, &short).unwrap_err();
    assert!(matches!(err, io::WriteError::Invalid { .. }), "{err}");
    // A non-finite f32 in glTF is found while encoding, also before the rename.
    let mut huge = mesh.positions.clone();
    huge.values_mut()[2][1] = 1e300;
    let gpath = d.path().join("m.glb");
    let err = io::write_gltf::<&str>(&gpath, &mesh.topology, &huge, &[], &[]).unwrap_err();
    assert!(err.to_string().contains("not a finite f32"), "{err}");
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let names: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(
        names,
        vec!["m.off".to_string()],
        "no temporary or partial file left"
    );
    // A directory that does not exist: an I/O error naming the path.
    let err = io::save(d.path().join("nope").join("m.obj"), &mesh).unwrap_err();
    assert!(
        matches!(err, io::WriteError::Io { .. }) && err.to_string().contains("nope"),
        "{err}"
    );
    let err = io::save(d.path().join("m.stl"), &mesh).unwrap_err();
    assert!(err.to_string().contains("unknown mesh format"), "{err}");
}

// ---------------------------------------------------------------- shared meshes

/// Vertex and face counts from `../shared/data/meshes/README.md`.
const SHARED: &[(&str, usize, usize)] = &[
    ("alligator.obj", 3208, 5981),
    ("armadillo.obj", 43243, 86482),
    ("bob_tri.obj", 5344, 10688),
    ("bumpy-cube.obj", 19970, 39936),
    ("bumpy.off", 1250, 2496),
    ("bunny.off", 3485, 6966),
    ("camelhead.off", 11381, 22704),
    ("cheburashka.off", 6669, 13334),
    ("cow.off", 2762, 5520),
    ("decimated-max.obj", 5272, 10540),
    ("fandisk.off", 7229, 14454),
    ("fertility.off", 4494, 9000),
    ("horse.obj", 48485, 96966),
    ("spot.obj", 2930, 5856),
];

#[test]
fn every_shared_mesh_loads_with_its_documented_counts() {
    let files = common::shared_meshes();
    if files.is_empty() {
        return;
    }
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into())
        .collect();
    for (name, _, _) in SHARED {
        assert!(
            names.iter().any(|n| n == name),
            "{name} missing from the shared meshes"
        );
    }
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy();
        let Some(&(_, v, f)) = SHARED.iter().find(|(n, _, _)| *n == name) else {
            panic!("{name} is not in the README table of this test");
        };
        let mesh = io::load(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(mesh.topology.vertex_count(), v, "{name} vertices");
        assert_eq!(mesh.topology.face_count(), f, "{name} faces");
    }
}

#[test]
fn animation_frames_share_one_face_list() {
    let dir = common::shared_meshes_dir()
        .join("..")
        .join("anim")
        .join("horse-gallop");
    let (Ok(a), Ok(b)) = (
        io::read_soup(dir.join("0001.obj")),
        io::read_soup(dir.join("0024.obj")),
    ) else {
        eprintln!("skipped: animation frames not found at {}", dir.display());
        return;
    };
    assert_eq!(a.positions.len(), 8431);
    assert_eq!(a.triangles.len(), 16843);
    assert_eq!(a.triangles, b.triangles);
    assert_ne!(bits(&a.positions), bits(&b.positions));
    io::load(dir.join("0001.obj")).unwrap();
}

// ---------------------------------------------------------------- format features

#[test]
fn off_variants_comments_and_crlf() {
    let text = "# leading comment\r\nCNOFF\r\n\r\n4 2 0 # counts\r\n\
                0 0 0  0 0 1  255 0 0\r\n1 0 0 0 0 1 0 255 0\r\n1 1 0 0 0 1 1 1 1\r\n0 1 0 0 0 1 9 9 9\r\n\
                3 0 1 2 200 10 10\r\n# between faces\r\n3 0 2 3\r\n";
    let s = io::from_bytes(Format::Off, text.as_bytes()).unwrap();
    assert_eq!(
        s.positions,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
    );
    assert_eq!(s.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    // Counts on the keyword line, STOFF, exponent notation.
    let s = io::from_bytes(
        Format::Off,
        b"STOFF 3 1 0\n1e0 0 0 0.5 0.5\n0 1E0 0 0 0\n0 0 -0 0 0\n3 0 1 2\n",
    )
    .unwrap();
    assert_eq!(s.positions[0], [1.0, 0.0, 0.0]);
    assert_eq!(s.positions[2][2].to_bits(), (-0.0f64).to_bits());
}

#[test]
fn obj_ignores_attributes_and_resolves_relative_indices() {
    let text = "mtllib x.mtl\no thing\ng group\ns 1\nusemtl red\n\
                v 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\nvt 0 0\nvt 1 0\nvn 0 0 1\nvp 0.5\n\
                f 1/1/1 2/2/1 3/1/1\nv 0 1 0\nf -4//1 -2//1 -1//1\nf 1/1 3/2 4/1 # v/vt\nl 1 2\n";
    let s = io::from_bytes(Format::Obj, text.as_bytes()).unwrap();
    assert_eq!(s.positions.len(), 4);
    assert_eq!(s.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
}

#[test]
fn quads_and_pentagons_are_fanned_in_file_order() {
    // A house: square 0 1 2 3 below, pentagon 3 2 4 5 6 above it (planar, convex).
    let text = "OFF\n7 3 0\n0 0 0\n2 0 0\n2 2 0\n0 2 0\n3 3 0\n1 4 0\n-1 3 0\n\
                4 0 1 2 3\n3 1 4 2\n5 3 2 4 5 6\n";
    let s = io::from_bytes(Format::Off, text.as_bytes()).unwrap();
    assert_eq!(
        s.triangles,
        vec![[0, 1, 2], [0, 2, 3], [1, 4, 2], [3, 2, 4], [3, 4, 5], [3, 5, 6]]
    );
    let mesh = Mesh::from_triangles(s.positions, &s.triangles).unwrap();
    assert_eq!(mesh.topology.face_count(), 6);
    // The same in OBJ, on a tilted plane (z = x + y), exercising the projection.
    let obj =
        "v 0 0 0\nv 2 0 2\nv 2 2 4\nv 0 2 2\nv 3 3 6\nv 1 4 5\nv -1 3 2\nf 1 2 3 4\nf 2 5 3\nf 4 3 5 6 7\n";
    let s = io::from_bytes(Format::Obj, obj.as_bytes()).unwrap();
    assert_eq!(
        s.triangles,
        vec![[0, 1, 2], [0, 2, 3], [1, 4, 2], [3, 2, 4], [3, 4, 5], [3, 5, 6]]
    );
}

#[test]
fn ply_faces_before_vertices_and_vertex_index_name() {
    let text = "ply\nformat ascii 1.0\nelement face 1\nproperty list uint short vertex_index\n\
                element vertex 4\nproperty float y\nproperty float x\nproperty float z\nend_header\n\
                4 0 1 2 3\n0 0 0\n0 1 0\n1 1 0\n1 0 0\n";
    let s = io::from_bytes(Format::Ply, text.as_bytes()).unwrap();
    assert_eq!(
        s.positions,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
    );
    assert_eq!(s.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    // A float property keeps float precision in ASCII, as in binary.
    let t =
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty double z\n\
             end_header\n0.1 0.1 0.1\n";
    let s = io::from_bytes(Format::Ply, t.as_bytes()).unwrap();
    assert_eq!(s.positions[0], [f64::from(0.1f32), f64::from(0.1f32), 0.1]);
}

#[test]
fn nan_coordinates_are_read_and_rejected_by_the_mesh_builder() {
    let d = dir();
    let p = write_file(
        d.path(),
        "n.off",
        b"OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 inf\n3 0 1 2\n",
    );
    let s = io::read_soup(&p).unwrap();
    assert!(s.positions[1][1].is_nan() && s.positions[2][2] == f64::INFINITY);
    match io::load(&p) {
        Err(LoadError::Mesh {
            source: MeshError::NonFiniteCoordinate { axis: 1, .. },
            ..
        }) => {}
        other => panic!("expected NonFiniteCoordinate, got {other:?}"),
    }
}

// ---------------------------------------------------------------- malformed input

#[test]
fn truncated_files_name_the_last_line() {
    assert_parse(
        Format::Off,
        "OFF\n3 1 0\n0 0 0\n1 0 0\n",
        4,
        "expected 3 vertices, found 2",
    );
    assert_parse(
        Format::Off,
        "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        6,
        "expected 2 faces, found 1",
    );
    assert_parse(Format::Off, "OFF\n", 1, "counts");
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n",
        4,
        "end_header",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n\
         end_header\n0 0 0\n",
        8,
        "expected 2 vertex records, found 1",
    );
}

#[test]
fn bad_numbers_name_their_line() {
    assert_parse(
        Format::Off,
        "OFF\n3 1 0\n0 0 0\n1 0x 0\n0 1 0\n3 0 1 2\n",
        4,
        "bad coordinate \"0x\"",
    );
    assert_parse(
        Format::Off,
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
        6,
        "bad vertex index \"-1\"",
    );
    assert_parse(Format::Off, "OFF\nthree 1 0\n", 2, "bad count");
    assert_parse(
        Format::Obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 zero\n",
        3,
        "bad coordinate \"zero\"",
    );
    assert_parse(
        Format::Obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3.5\n",
        4,
        "bad vertex index",
    );
    assert_parse(Format::Obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", 4, "index 0");
    assert_parse(
        Format::Obj,
        "v 0 0 0\nv 1 0 0\nf 1 2 -3\n",
        3,
        "before the first vertex",
    );
    assert_parse(
        Format::Obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n",
        4,
        "too large",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n\
         end_header\n0 1,5 0\n",
        8,
        "bad number \"1,5\"",
    );
}

#[test]
fn too_few_vertices_or_corners() {
    assert_parse(
        Format::Off,
        "OFF\n3 1 0\n0 0 0\n1 0\n",
        4,
        "expected 3 coordinates, found 2",
    );
    assert_parse(
        Format::Off,
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n",
        6,
        "declares 4 corners but lists 3",
    );
    assert_parse(
        Format::Off,
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
        6,
        "a face needs at least 3",
    );
    assert_parse(Format::Obj, "v 0 0\n", 1, "expected 3 coordinates, found 2");
    assert_parse(
        Format::Obj,
        "v 0 0 0\nv 1 0 0\n\nf 1 2\n",
        4,
        "a face needs at least 3",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n\
         end_header\n0 1\n",
        8,
        "missing the value of property \"z\"",
    );
}

#[test]
fn index_out_of_range_is_the_mesh_builders_error() {
    let d = dir();
    let p = write_file(d.path(), "o.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    match io::load(&p) {
        Err(
            e @ LoadError::Mesh {
                source: MeshError::IndexOutOfRange { index: 3, .. },
                ..
            },
        ) => assert!(e.to_string().contains("o.obj"), "{e}"),
        other => panic!("expected IndexOutOfRange, got {other:?}"),
    }
}

#[test]
fn wrong_headers() {
    assert_parse(Format::Off, "OFX\n3 1 0\n", 1, "expected the OFF keyword");
    assert_parse(Format::Off, "4OFF\n3 1 0\n", 1, "unsupported OFF variant");
    assert_parse(Format::Off, "OFF BINARY\n", 1, "binary OFF");
    assert_parse(Format::Off, "OFF\n3\n", 2, "found 1 numbers");
    assert_parse(
        Format::Ply,
        "PLY\nformat ascii 1.0\n",
        1,
        "first line must be 'ply'",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat binary_middle_endian 1.0\n",
        2,
        "unknown PLY format",
    );
    assert_parse(Format::Ply, "ply\nformat ascii 2.0\n", 2, "version");
    assert_parse(
        Format::Ply,
        "ply\nelement vertex 0\nend_header\n",
        3,
        "no 'format' line",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nproperty float x\n",
        3,
        "before any element",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nelemnt vertex 1\n",
        3,
        "unknown PLY header statement",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n",
        3,
        "no scalar property \"z\"",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int corners\nend_header\n",
        3,
        "no list property \"vertex_indices\"",
    );
    assert_parse(
        Format::Obj,
        "v 0 0 0\nvx 1 2\n",
        2,
        "unknown OBJ statement \"vx\"",
    );
    let d = dir();
    for name in ["m.stl", "m"] {
        let p = write_file(d.path(), name, b"solid\n");
        match io::load(&p) {
            Err(LoadError::Io {
                source: IoError::UnknownFormat { .. },
                ..
            }) => {}
            other => panic!("{name}: expected UnknownFormat, got {other:?}"),
        }
    }
}

#[test]
fn bad_ply_types() {
    let head = "ply\nformat ascii 1.0\nelement vertex 1\n";
    assert_parse(
        Format::Ply,
        &format!("{head}property real x\n"),
        4,
        "unknown PLY property type \"real\"",
    );
    assert_parse(
        Format::Ply,
        &format!("{head}property list float int x\n"),
        4,
        "not an integer type",
    );
    assert_parse(
        Format::Ply,
        &format!("{head}property list uchar big x\n"),
        4,
        "unknown PLY list item type",
    );
    assert_parse(
        Format::Ply,
        "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar float vertex_indices\n",
        4,
        "not an integer type",
    );
}

/// Reading with `--strict-faces`: only convex planar polygons.
const STRICT: ReadOptions = ReadOptions {
    faces: FacePolicy::Strict,
    drop_unreferenced_vertices: false,
};

fn parse_err_strict(format: Format, text: &str) -> IoError {
    parse_err_with(format, text.as_bytes(), &STRICT)
}

fn parse_err_with(format: Format, bytes: &[u8], options: &ReadOptions) -> IoError {
    match io::from_bytes_with(format, bytes, options) {
        Ok((s, _)) => panic!("expected an error, got {} triangles", s.triangles.len()),
        Err(e) => e,
    }
}

#[test]
fn strict_faces_refuse_non_convex_and_non_planar_polygons_with_face_and_line() {
    // Face 1 (line 10) is an arrow head: reflex at corner 2.
    let text = "OFF\n# c\n5 2 0\n0 0 0\n2 1 0\n0.5 1 0\n2 3 0\n9 9 9\n3 0 1 4\n4 0 1 2 3\n";
    match parse_err_strict(Format::Off, text) {
        IoError::Polygon {
            face: 1,
            at: Location::Line(10),
            corners: 4,
            defect: PolygonDefect::NonConvex,
        } => {}
        other => panic!("expected a non-convex polygon error, got {other}"),
    }
    // A quad with one corner lifted off the plane (OBJ, face 0 on line 5).
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0.001\nv 0 1 0\nf 1 2 3 4\n";
    let e = parse_err_strict(Format::Obj, obj);
    assert!(
        matches!(
            e,
            IoError::Polygon {
                face: 0,
                at: Location::Line(5),
                defect: PolygonDefect::NonPlanar,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("line 5: face 0 (4 corners) is non-planar"),
        "{e}"
    );
    // Binary PLY: located by the face record's byte offset.
    let mesh_text =
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
                     property float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
    let mut b = mesh_text.as_bytes().to_vec();
    let header = b.len() as u64;
    for p in [
        [0.0f32, 0.0, 0.0],
        [2.0, 1.0, 0.0],
        [0.5, 1.0, 0.0],
        [2.0, 3.0, 0.0],
    ] {
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    b.push(4);
    for i in 0u32..4 {
        b.extend_from_slice(&i.to_le_bytes());
    }
    match parse_err_with(Format::Ply, &b, &STRICT) {
        IoError::Polygon {
            face: 0,
            at: Location::Byte(off),
            ..
        } => assert_eq!(off, header + 48),
        other => panic!("expected a polygon error, got {other:?}"),
    }
    // By default the lifted quad is ear-clipped; the arrow head (its last edge crosses
    // the edge 1–2) is simple in no projection, which is the error then.
    let (soup, report) =
        io::from_bytes_with(Format::Obj, obj.as_bytes(), &ReadOptions::default()).expect("read");
    assert_eq!((report.ear_clipped_faces, soup.triangles.len()), (1, 2));
    assert!(matches!(
        parse_err(Format::Off, text),
        IoError::NotSimplePolygon {
            face: 1,
            at: Location::Line(10),
            corners: 4
        }
    ));
    match parse_err_with(Format::Ply, &b, &ReadOptions::default()) {
        IoError::NotSimplePolygon {
            face: 0,
            at: Location::Byte(off),
            ..
        } => assert_eq!(off, header + 48),
        other => panic!("expected a not-simple polygon error, got {other:?}"),
    }
}

/// Twice the area of a triangle of the plane z = 0 (exact for the small integers used).
fn doubled_area_xy(p: &[Point3], t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| p[i as usize]);
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

#[test]
fn l_shaped_hexagon_is_ear_clipped_into_four_triangles_of_its_area() {
    // An L: the 4 × 3 rectangle without its 3 × 2 upper right part, counter-clockwise,
    // each face listed from a different corner (the reflex corner first, last, …).
    let l = [[0, 0], [4, 0], [4, 1], [1, 1], [1, 3], [0, 3]];
    let area = 4.0 * 3.0 - 3.0 * 2.0;
    for start in 0..6 {
        let mut text = String::from("OFF\n6 1 0\n");
        for [x, y] in l {
            text += &format!("{x} {y} 0\n");
        }
        text += "6";
        for k in 0..6 {
            text += &format!(" {}", (start + k) % 6);
        }
        text += "\n";
        let (soup, report) =
            io::from_bytes_with(Format::Off, text.as_bytes(), &ReadOptions::default()).expect("L");
        assert_eq!(report.ear_clipped_faces, 1);
        assert_eq!(soup.triangles.len(), 4, "an n-gon has n - 2 triangles");
        let areas: Vec<f64> = soup
            .triangles
            .iter()
            .map(|&t| doubled_area_xy(&soup.positions, t))
            .collect();
        assert!(
            areas.iter().all(|&a| a > 0.0),
            "start {start}: every triangle counter-clockwise: {areas:?}"
        );
        assert_eq!(areas.iter().sum::<f64>(), 2.0 * area, "start {start}");
        // And it is a valid disk.
        Mesh::from_triangles(soup.positions, &soup.triangles).expect("a disk");
        assert!(matches!(
            parse_err_strict(Format::Off, &text),
            IoError::Polygon {
                defect: PolygonDefect::NonConvex | PolygonDefect::Degenerate,
                ..
            }
        ));
    }
    // The same L on the tilted plane z = x + 2y: the area scales by |(−1, −2, 1)| = √6.
    let mut text = String::from("OFF\n6 1 0\n");
    for [x, y] in l {
        text += &format!("{x} {y} {}\n", x + 2 * y);
    }
    text += "6 0 1 2 3 4 5\n";
    let soup = io::from_bytes(Format::Off, text.as_bytes()).expect("tilted L");
    let sum: f64 = soup
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| soup.positions[i as usize]);
            let (u, v) = (
                [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
                [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
            );
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
        })
        .sum();
    let want = area * 6f64.sqrt();
    assert!((sum - want).abs() <= 4.0 * f64::EPSILON * want, "{sum} vs {want}");
}

#[test]
fn convex_planar_polygons_keep_their_fan() {
    // A regular-ish convex pentagon on z = x + 2y and a square: the fan from corner 0,
    // exactly as before ear clipping existed.
    let text = "OFF\n9 2 0\n0 0 0\n2 0 2\n3 1 5\n1 3 7\n-1 1 1\n5 5 0\n6 5 0\n6 6 0\n5 6 0\n\
                5 0 1 2 3 4\n4 5 6 7 8\n";
    let (soup, report) =
        io::from_bytes_with(Format::Off, text.as_bytes(), &ReadOptions::default()).expect("read");
    assert_eq!(report.ear_clipped_faces, 0);
    assert_eq!(
        soup.triangles,
        vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [5, 6, 7], [5, 7, 8]]
    );
}

#[test]
fn non_planar_quad_torus_reads_as_a_closed_genus_one_surface() {
    // A torus of n × m quads whose meridians twist by a quarter step per ring, so no quad
    // is planar even in exact arithmetic.
    let (n, m) = (12usize, 8usize);
    let mut text = String::new();
    for i in 0..n {
        for j in 0..m {
            let u = std::f64::consts::TAU * i as f64 / n as f64;
            let v = std::f64::consts::TAU * (j as f64 + 0.25 * i as f64) / m as f64;
            let r = 2.0 + v.cos();
            text += &format!("v {} {} {}\n", r * u.cos(), r * u.sin(), v.sin());
        }
    }
    let id = |i: usize, j: usize| (i % n) * m + (j % m) + 1;
    for i in 0..n {
        for j in 0..m {
            // The seam ring i = n − 1 → 0 twists by n/4 whole steps: shift j to match.
            let shift = if i + 1 == n { n / 4 } else { 0 };
            text += &format!(
                "f {} {} {} {}\n",
                id(i, j),
                id(i + 1, j + shift),
                id(i + 1, j + 1 + shift),
                id(i, j + 1)
            );
        }
    }
    assert!(matches!(
        parse_err_strict(Format::Obj, &text),
        IoError::Polygon {
            face: 0,
            defect: PolygonDefect::NonPlanar,
            ..
        }
    ));
    let (soup, report) =
        io::from_bytes_with(Format::Obj, text.as_bytes(), &ReadOptions::default()).expect("torus");
    assert_eq!(report.ear_clipped_faces, n * m);
    let mesh = Mesh::from_triangles(soup.positions, &soup.triangles).expect("a closed manifold");
    // Closed form: V = nm, E = 3nm, F = 2nm, so χ = 0 and the genus is 1.
    let t = &mesh.topology;
    assert_eq!(
        (t.vertex_count(), t.edge_count(), t.face_count()),
        (n * m, 3 * n * m, 2 * n * m)
    );
    assert!(t.boundary_loops().is_empty());
}

#[test]
fn bow_tie_polygon_is_refused_in_every_projection() {
    // A planar bow-tie on z = x + 2y (no axis projection flattens it: all three cross).
    let text = "OFF\n5 2 0\n0 0 0\n1 1 3\n1 0 1\n0 1 2\n5 5 5\n3 0 2 4\n4 0 1 2 3\n";
    match parse_err(Format::Off, text) {
        IoError::NotSimplePolygon {
            face: 1,
            at: Location::Line(9),
            corners: 4,
        } => {}
        other => panic!("expected a not-simple polygon error, got {other}"),
    }
}

#[test]
fn binary_ply_errors_give_element_index_and_offset() {
    let mesh = torus(3, 3);
    let full = ply_bytes(&mesh, "binary_little_endian");
    let header = full.windows(11).position(|w| w == b"end_header\n").unwrap() as u64 + 11;
    // Truncated inside vertex 4 (records are 1 + 8 + 8 + 4 + 8 = 29 bytes).
    let cut = &full[..(header + 4 * 29 + 10) as usize];
    match io::from_bytes(Format::Ply, cut) {
        Err(IoError::Binary {
            element,
            index,
            offset,
            message,
        }) => {
            assert_eq!((element.as_str(), index, offset), ("vertex", 4, header + 4 * 29));
            assert!(message.contains("end of file"), "{message}");
        }
        other => panic!("expected a binary error, got {other:?}"),
    }
    // A negative index in face 2 (big endian; face records are 1 + 12 + 1 + 8 = 22 bytes).
    let mut be = ply_bytes(&mesh, "binary_big_endian");
    let header = be.windows(11).position(|w| w == b"end_header\n").unwrap() as u64 + 11;
    let faces = header + 9 * 29;
    let at = (faces + 2 * 22 + 1 + 4) as usize;
    be[at..at + 4].copy_from_slice(&(-5i32).to_be_bytes());
    match io::from_bytes(Format::Ply, &be) {
        Err(IoError::Binary {
            element,
            index: 2,
            offset,
            message,
        }) => {
            assert_eq!((element.as_str(), offset), ("face", at as u64));
            assert!(message.contains("-5"), "{message}");
        }
        other => panic!("expected a binary error, got {other:?}"),
    }
}

#[test]
fn lying_counts_fail_fast_without_huge_allocations() {
    // Billions announced, a few bytes present: each must fail at the end of input quickly.
    assert_parse(Format::Off, "OFF\n5000000000 1 0\n", 2, "at most");
    assert_parse(
        Format::Off,
        "OFF\n3999999999 3999999999 0\n0 0 0\n",
        3,
        "expected 3999999999 vertices, found 1",
    );
    let ply = "ply\nformat binary_little_endian 1.0\nelement vertex 3000000000\nproperty double x\n\
               property double y\nproperty double z\nend_header\n\0\0\0";
    assert!(matches!(
        io::from_bytes(Format::Ply, ply.as_bytes()),
        Err(IoError::Binary { index: 0, .. })
    ));
    // A face list announcing 4 billion indices.
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement face 1\n\
                  property list uint uint vertex_indices\nend_header\n"
        .to_vec();
    b.extend_from_slice(&u32::MAX.to_le_bytes());
    b.extend_from_slice(&[0; 12]);
    assert!(matches!(
        io::from_bytes(Format::Ply, &b),
        Err(IoError::Binary { .. })
    ));
    // A skipped element of zero-size records and a huge count is no work at all, and a
    // skipped fixed-size element whose byte count overflows is an error, not a wrap.
    let z = "ply\nformat binary_little_endian 1.0\nelement nothing 18446744073709551615\nend_header\n";
    assert_eq!(
        io::from_bytes(Format::Ply, z.as_bytes()).unwrap(),
        Soup::default()
    );
    let o = "ply\nformat binary_big_endian 1.0\nelement blob 18446744073709551615\nproperty double v\nend_header\n";
    assert!(matches!(
        io::from_bytes(Format::Ply, o.as_bytes()),
        Err(IoError::Binary { .. })
    ));
    // Readers without a size hint cap preallocation too.
    let r = io::read_off_from(&b"OFF\n3999999999 1 0\n"[..]);
    assert!(matches!(r, Err(IoError::Parse { line: 2, .. })));
}

// ---------------------------------------------------------------- glTF

/// Decodes standard base64 (test-side, independent of the writer's encoder).
fn unbase64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("bad base64 byte {c}"),
    };
    let mut out = Vec::new();
    for chunk in s.as_bytes().chunks(4) {
        let digits: Vec<u8> = chunk.iter().copied().filter(|&c| c != b'=').map(val).collect();
        let n = digits.iter().fold(0u32, |n, &d| (n << 6) | u32::from(d)) << (6 * (4 - digits.len()));
        out.extend_from_slice(&n.to_be_bytes()[1..digits.len()]);
    }
    out
}

fn f32s(bin: &[u8], view: &serde_json::Value) -> Vec<f32> {
    let off = view["byteOffset"].as_u64().unwrap() as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    bin[off..off + len]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Checks the document against the data that went in; returns nothing, panics on error.
fn check_gltf(
    doc: &serde_json::Value,
    bin: &[u8],
    mesh: &Mesh,
    targets: &[VertexData<Point3>],
    names: &[&str],
) {
    assert_eq!(doc["asset"]["version"], "2.0");
    assert_eq!(
        doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
        bin.len()
    );
    let views = doc["bufferViews"].as_array().unwrap();
    let accessors = doc["accessors"].as_array().unwrap();
    let mut end = 0;
    for v in views {
        let off = v["byteOffset"].as_u64().unwrap() as usize;
        assert_eq!(off, end, "views are packed in order");
        assert_eq!(off % 4, 0);
        end = off + v["byteLength"].as_u64().unwrap() as usize;
    }
    assert_eq!(end, bin.len());
    let prim = &doc["meshes"][0]["primitives"][0];
    assert_eq!(prim["mode"], 4);
    // Indices.
    let idx = &accessors[prim["indices"].as_u64().unwrap() as usize];
    let tris = mesh.topology.triangles();
    assert_eq!(idx["count"].as_u64().unwrap() as usize, 3 * tris.len());
    assert_eq!(idx["componentType"], 5125);
    let iv = &views[idx["bufferView"].as_u64().unwrap() as usize];
    assert_eq!(iv["byteLength"].as_u64().unwrap() as usize, 12 * tris.len());
    let got: Vec<u32> = f32s(bin, iv).iter().map(|x| x.to_bits()).collect();
    assert_eq!(got, tris.as_flattened());
    // POSITION accessors: base and every target, with exact min/max of the stored floats.
    let n = mesh.topology.vertex_count();
    let check_vec3 = |acc_index: &serde_json::Value, want: &VertexData<Point3>| {
        let acc = &accessors[acc_index.as_u64().unwrap() as usize];
        assert_eq!(acc["type"], "VEC3");
        assert_eq!(acc["componentType"], 5126);
        assert_eq!(acc["count"].as_u64().unwrap() as usize, n);
        let view = &views[acc["bufferView"].as_u64().unwrap() as usize];
        assert_eq!(view["byteLength"].as_u64().unwrap() as usize, 12 * n);
        let data = f32s(bin, view);
        let want: Vec<f32> = want.values().as_flattened().iter().map(|&x| x as f32).collect();
        assert_eq!(data, want);
        for axis in 0..3 {
            let col = data.iter().skip(axis).step_by(3);
            let lo = col.clone().fold(f32::INFINITY, |a, &b| a.min(b));
            let hi = col.fold(f32::NEG_INFINITY, |a, &b| a.max(b));
            assert_eq!(acc["min"][axis].as_f64().unwrap() as f32, lo);
            assert_eq!(acc["max"][axis].as_f64().unwrap() as f32, hi);
        }
    };
    check_vec3(&prim["attributes"]["POSITION"], &mesh.positions);
    let gt = prim["targets"].as_array().map_or(&[][..], |v| v.as_slice());
    assert_eq!(gt.len(), targets.len());
    for (t, want) in gt.iter().zip(targets) {
        check_vec3(&t["POSITION"], want);
    }
    if !targets.is_empty() {
        assert_eq!(
            doc["meshes"][0]["weights"].as_array().unwrap().len(),
            targets.len()
        );
    }
    let got_names: Vec<&str> = doc["meshes"][0]["extras"]["targetNames"]
        .as_array()
        .map(|a| a.iter().map(|v| v.as_str().unwrap()).collect())
        .unwrap_or_default();
    assert_eq!(got_names, names);
}

#[test]
fn gltf_and_glb_documents_are_consistent() {
    let mesh = torus(6, 4);
    let n = mesh.topology.vertex_count();
    let targets: Vec<VertexData<Point3>> = (0..3)
        .map(|k| {
            VertexData::from_vec(
                (0..n)
                    .map(|i| [0.01 * k as f64, -(i as f64) * 1e-3, 0.5])
                    .collect(),
            )
        })
        .collect();
    let names = ["pc1", "pc2", "pc3"];
    let d = dir();

    let path = d.path().join("m.gltf");
    io::write_gltf(&path, &mesh.topology, &mesh.positions, &targets, &names).unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let uri = doc["buffers"][0]["uri"].as_str().unwrap();
    let bin = unbase64(uri.strip_prefix("data:application/octet-stream;base64,").unwrap());
    check_gltf(&doc, &bin, &mesh, &targets, &names);

    let path = d.path().join("m.GLB");
    io::write_gltf(&path, &mesh.topology, &mesh.positions, &targets, &names).unwrap();
    let glb = std::fs::read(&path).unwrap();
    let u32_at = |i: usize| u32::from_le_bytes(glb[i..i + 4].try_into().unwrap()) as usize;
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32_at(4), 2);
    assert_eq!(u32_at(8), glb.len());
    let json_len = u32_at(12);
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    assert!(doc["buffers"][0].get("uri").is_none());
    let bin_at = 20 + json_len;
    assert_eq!(&glb[bin_at + 4..bin_at + 8], b"BIN\0");
    let bin = &glb[bin_at + 8..bin_at + 8 + u32_at(bin_at)];
    assert_eq!(bin_at + 8 + bin.len(), glb.len());
    check_gltf(&doc, bin, &mesh, &targets, &names);

    // Without targets, with normals.
    let normals = mesh.positions.map(|p| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    });
    let path = d.path().join("plain.gltf");
    let gm = io::GltfMesh {
        topology: &mesh.topology,
        positions: &mesh.positions,
        normals: Some(&normals),
        targets: &[],
        target_names: &[],
        target_normals: &[],
        animation: None,
    };
    io::write_gltf_with(&path, &gm).unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let uri = doc["buffers"][0]["uri"].as_str().unwrap();
    let bin = unbase64(uri.strip_prefix("data:application/octet-stream;base64,").unwrap());
    check_gltf(&doc, &bin, &mesh, &[], &[]);
    let normal = &doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"]
        .as_u64()
        .unwrap() as usize];
    assert_eq!(normal["count"].as_u64().unwrap() as usize, n);
}

#[test]
fn gltf_refuses_polygons_and_mismatched_targets() {
    let d = dir();
    let (topo, pos) = quad_grid(2);
    let err = io::write_gltf::<&str>(d.path().join("q.glb"), &topo, &pos, &[], &[]).unwrap_err();
    assert!(err.to_string().contains("triangle mesh"), "{err}");
    let mesh = torus(3, 3);
    let bad = VertexData::from_vec(vec![[0.0; 3]; 2]);
    let err = io::write_gltf(
        d.path().join("t.glb"),
        &mesh.topology,
        &mesh.positions,
        &[bad],
        &["x"],
    )
    .unwrap_err();
    assert!(err.to_string().contains("morph target 0 has 2 values"), "{err}");
    let ok = mesh.positions.clone();
    let err = io::write_gltf(
        d.path().join("t.glb"),
        &mesh.topology,
        &mesh.positions,
        &[ok],
        &["a", "b"],
    )
    .unwrap_err();
    assert!(err.to_string().contains("2 target names for 1 targets"), "{err}");
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
}

// ---------------------------------------------------------------- mutation smoke

/// A deterministic mutation smoke test in the ordinary test suite (the fuzz targets go
/// further): thousands of corrupted variants of valid files in every encoding must each
/// give `Ok` or a typed error, never a panic.
#[test]
fn corrupted_files_never_panic() {
    let mesh = torus(4, 3);
    let mut seeds: Vec<(Format, Vec<u8>)> = Vec::new();
    let (t, p) = (&mesh.topology, &mesh.positions);
    let mut off = Vec::new();
    io::write::write_off_to(&mut off, t, p).unwrap();
    seeds.push((Format::Off, off));
    let mut obj = Vec::new();
    io::write::write_obj_to(&mut obj, t, p).unwrap();
    seeds.push((Format::Obj, obj));
    let mut ply = Vec::new();
    io::write::write_ply_to(&mut ply, t, p).unwrap();
    seeds.push((Format::Ply, ply));
    for f in ["ascii", "binary_big_endian", "binary_little_endian"] {
        seeds.push((Format::Ply, ply_bytes(&mesh, f)));
    }
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut rand = move |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n.max(1) as u64) as usize
    };
    const NASTY: &[&[u8]] = &[
        b"-1",
        b"4294967295",
        b"99999999999999999999",
        b"nan",
        b"1e999",
        b"\n",
        b"#",
        b"/",
        b" ",
        b"\0\0\0\xff",
        b"list",
    ];
    let mut outcomes = [0usize; 2];
    for (format, seed) in &seeds {
        for _ in 0..4000 {
            let mut b = seed.clone();
            for _ in 0..1 + rand(4) {
                let at = rand(b.len());
                match rand(5) {
                    0 if b.is_empty() => {}
                    0 => b[at] = rand(256) as u8,
                    1 => b.truncate(at),
                    2 => {
                        let s = NASTY[rand(NASTY.len())];
                        b.splice(at..at, s.iter().copied());
                    }
                    3 => {
                        let end = (at + rand(16)).min(b.len());
                        b.drain(at..end);
                    }
                    _ => {
                        let end = (at + rand(64)).min(b.len());
                        let chunk = b[at..end].to_vec();
                        b.splice(at..at, chunk);
                    }
                }
            }
            let r = io::from_bytes(*format, &b);
            outcomes[usize::from(r.is_ok())] += 1;
        }
    }
    // Both outcomes occur, so the mutations neither always break nor never touch parsing.
    assert!(
        outcomes[0] > 1000 && outcomes[1] > 100,
        "errors/oks: {outcomes:?}"
    );
}

// ---------------------------------------------------------------- issue 22 readers

#[test]
fn a_face_listing_a_vertex_twice_is_refused_with_its_line() {
    // A quad and a triangle with a repeated corner; `info` used to report such a
    // tetrahedron as closed, and the polygon check skipped it.
    let tet = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
    let cases: [(Format, String, usize, u32); 5] = [
        (
            Format::Off,
            format!("OFF\n4 4 0\n{tet}3 0 2 1\n3 0 1 3\n3 1 2 3\n4 0 3 3 2\n"),
            10,
            3,
        ),
        (
            Format::Off,
            format!("OFF\n4 4 0\n{tet}3 0 2 1\n3 0 1 3\n3 1 1 3\n3 0 3 2\n"),
            9,
            1,
        ),
        (
            Format::Obj,
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 -1\n".to_string(),
            5,
            2,
        ),
        (
            Format::Obj,
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3 1\n".to_string(),
            5,
            0,
        ),
        (
            Format::Ply,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
             property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
             end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 2 2\n"
                .to_string(),
            13,
            2,
        ),
    ];
    for (format, text, want_line, want_vertex) in cases {
        match parse_err(format, &text) {
            IoError::RepeatedCorner { at, vertex, .. } => {
                assert_eq!(at, Location::Line(want_line), "{text:?}");
                assert_eq!(vertex, want_vertex, "{text:?}");
            }
            other => panic!("expected a repeated corner for {text:?}, got {other}"),
        }
    }
}

#[test]
fn an_obj_without_faces_is_refused() {
    assert_parse(Format::Obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\n", 3, "no faces");
    assert_parse(Format::Obj, "", 0, "no faces");
}

#[test]
fn off_face_lines_beyond_the_header_count_are_refused() {
    let tet = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
    assert_parse(Format::Off, &format!("{tet}3 0 3 2\n"), 11, "more face lines");
    assert_parse(
        Format::Off,
        &format!("{tet}\n# done\n3 0 1 2\n"),
        13,
        "header declares",
    );
    // Blank lines and comments after the faces are still fine.
    let soup = io::from_bytes(Format::Off, format!("{tet}\n  \n# end\n").as_bytes())
        .expect("trailing blank lines and comments");
    assert_eq!(soup.triangles.len(), 4);
}

/// Runs the `shapespace` binary; panics only if it cannot be started.
fn shapespace(args: &[&std::ffi::OsStr]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(args)
        .output()
        .expect("run shapespace")
}

/// Runs `shapespace` with `args` and demands exit code 0; returns stdout and stderr.
#[track_caller]
fn shapespace_ok(args: &[&std::ffi::OsStr]) -> (String, String) {
    let out = shapespace(args);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    (stdout, stderr)
}

/// The number of triangles an OFF file's polygon faces make (`Σ (n − 2)`), counted from
/// its text independently of the reader.
fn off_triangle_count(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).expect("read OFF");
    let mut lines = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    assert_eq!(lines.next(), Some("OFF"));
    let counts: Vec<usize> = lines
        .next()
        .expect("counts")
        .split_whitespace()
        .map(|t| t.parse().expect("count"))
        .collect();
    let faces: Vec<usize> = lines
        .skip(counts[0])
        .map(|l| {
            l.split_whitespace()
                .next()
                .expect("corner count")
                .parse::<usize>()
                .expect("n")
        })
        .collect();
    assert_eq!(faces.len(), counts[1]);
    faces.iter().map(|n| n - 2).sum()
}

/// The vertex count in an OFF header.
fn off_vertex_count(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).expect("read OFF");
    let line = text.lines().nth(1).expect("counts");
    line.split_whitespace().next().expect("V").parse().expect("V")
}

#[test]
fn info_reads_what_overlay_writes_on_the_sphere_and_in_the_plane() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |name: &str| dir.path().join(name);
    for (domain, n1, n2) in [("sphere", "40", "50"), ("plane", "40", "50")] {
        let (a, b, o) = (
            p(&format!("{domain}-a.off")),
            p(&format!("{domain}-b.off")),
            p(&format!("{domain}-o.off")),
        );
        shapespace_ok(&[
            "gen".as_ref(),
            domain.as_ref(),
            n1.as_ref(),
            "1".as_ref(),
            "-o".as_ref(),
            a.as_os_str(),
        ]);
        shapespace_ok(&[
            "gen".as_ref(),
            domain.as_ref(),
            n2.as_ref(),
            "2".as_ref(),
            "-o".as_ref(),
            b.as_os_str(),
        ]);
        let (stats, _) = shapespace_ok(&[
            "overlay".as_ref(),
            "--domain".as_ref(),
            domain.as_ref(),
            a.as_os_str(),
            b.as_os_str(),
            "-o".as_ref(),
            o.as_os_str(),
            "--stats".as_ref(),
        ]);
        let stats: serde_json::Value = serde_json::from_str(&stats).expect("stats JSON");
        let (json, warning) = shapespace_ok(&["info".as_ref(), o.as_os_str(), "--json".as_ref()]);
        let info: serde_json::Value = serde_json::from_str(&json).expect("info JSON");
        // Independent sources: the overlay's own counts and the file's face lines.
        assert_eq!(info["vertices"], stats["vertices"], "{domain}");
        assert_eq!(
            info["faces"].as_u64(),
            Some(off_triangle_count(&o) as u64),
            "{domain}"
        );
        assert_eq!(info["manifold"], true, "{domain}");
        assert_eq!(info["genus"], 0, "{domain}");
        assert_eq!(info["components"], 1, "{domain}");
        // The sphere's overlay is closed; the square's is a disk.
        let closed = domain == "sphere";
        assert_eq!(info["closed"], closed, "{domain}");
        assert_eq!(info["boundary_loops"], u64::from(!closed), "{domain}");
        let clipped = info["ear_clipped_faces"].as_u64().expect("ear_clipped_faces");
        assert!(
            clipped > 0,
            "{domain}: polygon faces that are not convex and planar"
        );
        assert!(warning.contains(&format!("{clipped} polygon faces")), "{warning}");
        // --strict-faces gives the old refusal: exit 2, one line.
        let strict = shapespace(&["info".as_ref(), o.as_os_str(), "--strict-faces".as_ref()]);
        assert_eq!(strict.status.code(), Some(2), "{domain}");
        assert!(strict.stdout.is_empty());
        assert_eq!(String::from_utf8_lossy(&strict.stderr).lines().count(), 1);
    }
}

#[test]
fn isolated_vertex_no_longer_blocks_param_and_keeps_the_input_numbering() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |name: &str| dir.path().join(name);
    let (clean, isolated) = (p("clean.off"), p("isolated.off"));
    shapespace_ok(&[
        "gen".as_ref(),
        "plane".as_ref(),
        "30".as_ref(),
        "3".as_ref(),
        "-o".as_ref(),
        clean.as_os_str(),
    ]);
    let k = 5;
    with_isolated_vertex(&clean, &isolated, k, "0.25 7 -3");
    for method in ["tutte", "mean-value"] {
        let (e_clean, e_isolated) = (
            p(&format!("{method}-clean.off")),
            p(&format!("{method}-isolated.off")),
        );
        shapespace_ok(&[
            "param".as_ref(),
            "--domain".as_ref(),
            "disk".as_ref(),
            "--method".as_ref(),
            method.as_ref(),
            clean.as_os_str(),
            "-o".as_ref(),
            e_clean.as_os_str(),
        ]);
        let (_, warning) = shapespace_ok(&[
            "param".as_ref(),
            "--domain".as_ref(),
            "disk".as_ref(),
            "--method".as_ref(),
            method.as_ref(),
            isolated.as_os_str(),
            "-o".as_ref(),
            e_isolated.as_os_str(),
        ]);
        assert!(
            warning.contains("dropped 1 vertex that no face uses (0-based 5)"),
            "{warning}"
        );
        // The output has the input's numbering: vertex k at the origin, and the clean
        // input's embedding, byte for byte, once vertex k is taken out again.
        assert_eq!(off_vertex_count(&e_isolated), off_vertex_count(&clean) + 1);
        let back = p(&format!("{method}-back.off"));
        let text = std::fs::read_to_string(&e_isolated).expect("read");
        let origin: Vec<f64> = text
            .lines()
            .nth(2 + k)
            .expect("vertex line")
            .split_whitespace()
            .map(|t| t.parse().expect("coordinate"))
            .collect();
        assert_eq!(origin, [0.0; 3], "vertex {k} is written at the origin");
        let mut lines: Vec<&str> = text.lines().collect();
        lines.remove(2 + k);
        let nv = off_vertex_count(&clean);
        let mut rebuilt = String::new();
        for (i, line) in lines.iter().enumerate() {
            if i == 1 {
                let mut counts = line.split_whitespace();
                let _ = counts.next();
                rebuilt += &format!("{nv} {}", counts.collect::<Vec<_>>().join(" "));
            } else if i >= 2 + nv {
                let mut toks = line.split_whitespace();
                rebuilt += toks.next().expect("n");
                for t in toks {
                    let i: usize = t.parse().expect("index");
                    rebuilt += &format!(" {}", if i > k { i - 1 } else { i });
                }
            } else {
                rebuilt += line;
            }
            rebuilt += "\n";
        }
        std::fs::write(&back, &rebuilt).expect("write");
        assert_eq!(
            rebuilt,
            std::fs::read_to_string(&e_clean).expect("read"),
            "{method}"
        );
        // And check-embedding, which drops the unused vertex too, decides it exactly.
        let (verdict, _) = shapespace_ok(&[
            "check-embedding".as_ref(),
            "--domain".as_ref(),
            "disk".as_ref(),
            e_isolated.as_os_str(),
        ]);
        assert_eq!(verdict.trim(), "valid embedding");
    }
}

#[test]
fn isolated_vertex_no_longer_blocks_overlay() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |name: &str| dir.path().join(name);
    for domain in ["plane", "sphere"] {
        let (a, b, a_iso) = (
            p(&format!("{domain}-a.off")),
            p(&format!("{domain}-b.off")),
            p(&format!("{domain}-ai.off")),
        );
        shapespace_ok(&[
            "gen".as_ref(),
            domain.as_ref(),
            "25".as_ref(),
            "4".as_ref(),
            "-o".as_ref(),
            a.as_os_str(),
        ]);
        shapespace_ok(&[
            "gen".as_ref(),
            domain.as_ref(),
            "35".as_ref(),
            "5".as_ref(),
            "-o".as_ref(),
            b.as_os_str(),
        ]);
        // An unused vertex first, and one inside the domain (where it would matter if used).
        with_isolated_vertex(&a, &a_iso, 0, "0.5 0.5 0");
        let (o_clean, o_iso) = (p(&format!("{domain}-o.off")), p(&format!("{domain}-oi.off")));
        let run = |a: &Path, o: &Path| {
            shapespace_ok(&[
                "overlay".as_ref(),
                "--domain".as_ref(),
                domain.as_ref(),
                a.as_os_str(),
                b.as_os_str(),
                "-o".as_ref(),
                o.as_os_str(),
            ])
        };
        run(&a, &o_clean);
        let (_, warning) = run(&a_iso, &o_iso);
        assert!(warning.contains("dropped 1 vertex"), "{warning}");
        // The overlay numbers its own vertices: the same file as without the unused vertex.
        assert_eq!(
            std::fs::read(&o_iso).expect("read"),
            std::fs::read(&o_clean).expect("read"),
            "{domain}"
        );
    }
}

/// Every command that reads mesh files takes `--strict-faces`: by default a non-convex
/// polygon face is ear-clipped with a warning naming the file, with the flag it is refused
/// in one line, exit 2, without output.
#[test]
fn strict_faces_reaches_every_command_that_reads_meshes() {
    let dir = dir();
    // A pyramid over a dart: the base quad's vertex 3 is reflex, so the fan from vertex 0
    // would leave the polygon and the base must be ear-clipped.
    let pyramid = |apex_height: f64| {
        format!(
            "OFF\n5 5 0\n0 0 0\n4 2 0\n0 4 0\n1 2 0\n1.5 2 {apex_height}\n4 0 3 2 1\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n"
        )
    };
    let (a, b) = (dir.path().join("a.off"), dir.path().join("b.off"));
    std::fs::write(&a, pyramid(3.0)).expect("write a");
    std::fs::write(&b, pyramid(2.0)).expect("write b");
    let space = dir.path().join("s.ssp");
    let p = |x: &Path| x.as_os_str().to_owned();
    let commands: Vec<(Vec<std::ffi::OsString>, std::path::PathBuf)> = vec![
        (
            vec![
                "space".into(),
                "build".into(),
                "--same-connectivity".into(),
                p(&a),
                p(&b),
                "-o".into(),
                p(&space),
            ],
            space.clone(),
        ),
        (
            vec![
                "anim".into(),
                "compress".into(),
                p(&a),
                p(&b),
                "--bases".into(),
                "1".into(),
                "-o".into(),
                dir.path().join("x.ssa").into(),
            ],
            dir.path().join("x.ssa"),
        ),
        (
            vec!["space".into(), "analyze".into(), p(&space), p(&b)],
            dir.path().join("none"),
        ),
    ];
    for (args, output) in commands {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
        let (_, warning) = shapespace_ok(&args);
        assert!(
            warning.contains("1 polygon face is not convex and planar"),
            "{args:?}: {warning}"
        );
        assert!(warning.contains("b.off"), "{args:?}: {warning}");
        if output.file_name() != Some("none".as_ref()) {
            assert!(output.exists(), "{args:?}");
            std::fs::remove_file(&output).expect("remove output");
        }
        let strict: Vec<&std::ffi::OsStr> = args.iter().copied().chain(["--strict-faces".as_ref()]).collect();
        let refused = shapespace(&strict);
        assert_eq!(refused.status.code(), Some(2), "{strict:?}");
        assert!(refused.stdout.is_empty(), "{strict:?}");
        assert_eq!(
            String::from_utf8_lossy(&refused.stderr).lines().count(),
            1,
            "{strict:?}"
        );
        if output.file_name() != Some("none".as_ref()) {
            assert!(!output.exists(), "{strict:?}: no partial output");
        }
        if output == space {
            // Build it again for `space analyze`.
            shapespace_ok(&args);
        }
    }
}

/// `save_polygons` writes any polygon soup, manifold or not, in the extension's format:
/// a bow tie (two triangles sharing only a corner) and a quad read back the same from
/// OFF, OBJ and PLY; a corner past the vertex list is refused and nothing is written.
#[test]
fn polygon_soups_are_written_in_every_format() {
    use shapespace::mesh::io::save_polygons;
    let d = dir();
    let positions: Vec<Point3> = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, 1e-300, 0.0],
        [2.0, 1.0, -0.0],
        [2.0, -1.0, 1e300],
        [3.0, 0.0, 0.0],
        [3.0, 1.0, 0.0],
    ];
    let faces = vec![vec![0, 1, 2], vec![1, 3, 4], vec![1, 5, 6, 3]];
    for ext in ["off", "obj", "ply"] {
        let path = d.path().join(format!("soup.{ext}"));
        save_polygons(&path, &positions, &faces).expect("write");
        let soup = io::read_soup(&path).expect("read back");
        let bits = |p: &[Point3]| p.iter().map(|q| q.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&soup.positions), bits(&positions), "{ext}");
        // The quad (planar and convex) reads back as the fan from its first corner.
        assert_eq!(
            soup.triangles,
            vec![[0, 1, 2], [1, 3, 4], [1, 5, 6], [1, 6, 3]],
            "{ext}"
        );
    }
    let off = std::fs::read_to_string(d.path().join("soup.off")).expect("read");
    assert_eq!(
        off.lines().nth(1),
        Some("7 3 9"),
        "vertices, faces and distinct edges"
    );
    let bad = d.path().join("bad.obj");
    assert!(save_polygons(&bad, &positions, &[vec![0, 1, 7]]).is_err());
    assert!(!bad.exists());
    assert!(save_polygons(d.path().join("soup.xyz"), &positions, &faces).is_err());
}
