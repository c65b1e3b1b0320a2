//! The glTF writer's morph extras (target normals, weight animation): read back with the
//! independent `gltf` crate, checked by the Khronos validator when it is installed, and
//! refused when inconsistent.

mod common;

use shapespace::gen::octahedron;
use shapespace::kernel::Point3;
use shapespace::mesh::io::{write_gltf_with, GltfMesh, Interpolation, WeightAnimation};
use shapespace::mesh::VertexData;
use std::path::{Path, PathBuf};

/// An octahedron with unit normals, two displacement targets and their normal changes.
struct Fixture {
    mesh: shapespace::mesh::Mesh,
    normals: VertexData<Point3>,
    targets: Vec<VertexData<Point3>>,
    target_normals: Vec<VertexData<Point3>>,
}

fn fixture() -> Fixture {
    let mesh = octahedron();
    let normals = mesh.positions.map(|p| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    });
    let targets = vec![
        mesh.positions.map(|p| [0.5 * p[0], 0.0, 0.0]),
        mesh.positions.map(|p| [0.0, 0.25 * p[1], -0.125]),
    ];
    let target_normals = vec![
        mesh.positions.map(|p| [0.0, 0.125 * p[2], 0.0]),
        mesh.positions.map(|p| [-0.25 * p[0], 0.0, 0.5]),
    ];
    Fixture {
        mesh,
        normals,
        targets,
        target_normals,
    }
}

fn animation(interpolation: Interpolation) -> WeightAnimation {
    WeightAnimation {
        name: "wave".into(),
        times: vec![0.0, 0.5, 1.25],
        weights: vec![0.0, 1.0, 0.75, -0.5, 1.0, 0.0],
        interpolation,
    }
}

fn gltf_mesh<'a>(f: &'a Fixture, names: &'a [&'a str], anim: Option<&'a WeightAnimation>) -> GltfMesh<'a> {
    GltfMesh {
        topology: &f.mesh.topology,
        positions: &f.mesh.positions,
        normals: Some(&f.normals),
        targets: &f.targets,
        target_names: names,
        target_normals: &f.target_normals,
        animation: anim,
    }
}

fn as_f32(data: &VertexData<Point3>) -> Vec<[f32; 3]> {
    data.values().iter().map(|p| p.map(|x| x as f32)).collect()
}

#[test]
fn target_normals_and_weight_animation_read_back_with_the_gltf_crate() {
    let d = tempfile::tempdir().expect("temp dir");
    let f = fixture();
    for interpolation in [Interpolation::Linear, Interpolation::Step] {
        let anim = animation(interpolation);
        let path = d.path().join("m.glb");
        write_gltf_with(&path, &gltf_mesh(&f, &["a", "b"], Some(&anim))).expect("write glb");
        let bytes = std::fs::read(&path).expect("read glb");
        let g = gltf::Gltf::from_slice(&bytes).expect("the gltf crate parses the file");
        let blob = g.blob.clone().expect("a GLB has a BIN chunk");
        let buffers = |b: gltf::Buffer<'_>| (b.index() == 0).then_some(blob.as_slice());

        let mesh = g.meshes().next().expect("one mesh");
        let prim = mesh.primitives().next().expect("one primitive");
        let reader = prim.reader(buffers);
        let normals: Vec<[f32; 3]> = reader.read_normals().expect("base normals").collect();
        assert_eq!(normals, as_f32(&f.normals));
        let morphs: Vec<_> = reader.read_morph_targets().collect();
        assert_eq!(morphs.len(), 2);
        for (k, (pos, nor, tan)) in morphs.into_iter().enumerate() {
            assert_eq!(
                pos.expect("target positions").collect::<Vec<_>>(),
                as_f32(&f.targets[k])
            );
            assert_eq!(
                nor.expect("target normals").collect::<Vec<_>>(),
                as_f32(&f.target_normals[k])
            );
            assert!(tan.is_none());
        }

        let anims: Vec<_> = g.animations().collect();
        assert_eq!(anims.len(), 1);
        assert_eq!(anims[0].name(), Some("wave"));
        let channels: Vec<_> = anims[0].channels().collect();
        assert_eq!(channels.len(), 1);
        let ch = &channels[0];
        assert_eq!(ch.target().node().index(), 0);
        assert_eq!(ch.target().node().mesh().map(|m| m.index()), Some(0));
        assert_eq!(
            ch.target().property(),
            gltf::animation::Property::MorphTargetWeights
        );
        let expected = match interpolation {
            Interpolation::Linear => gltf::animation::Interpolation::Linear,
            Interpolation::Step => gltf::animation::Interpolation::Step,
        };
        assert_eq!(ch.sampler().interpolation(), expected);
        let r = ch.reader(buffers);
        let times: Vec<f32> = r.read_inputs().expect("key times").collect();
        assert_eq!(times, anim.times);
        let weights: Vec<f32> = match r.read_outputs().expect("weights") {
            gltf::animation::util::ReadOutputs::MorphTargetWeights(w) => w.into_f32().collect(),
            _ => panic!("the channel's outputs are not morph weights"),
        };
        assert_eq!(weights, anim.weights);
        // The time accessor carries its range, as the specification requires.
        let input = ch.sampler().input();
        assert_eq!(input.min(), Some(serde_json::json!([0.0])));
        assert_eq!(input.max(), Some(serde_json::json!([1.25])));
    }
}

#[test]
fn files_without_the_extras_have_no_animation_and_no_target_normals() {
    let d = tempfile::tempdir().expect("temp dir");
    let f = fixture();
    let path = d.path().join("plain.gltf");
    let mesh = GltfMesh {
        target_normals: &[],
        animation: None,
        ..gltf_mesh(&f, &[], None)
    };
    write_gltf_with(&path, &mesh).expect("write gltf");
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).expect("read")).expect("JSON document");
    assert!(doc.get("animations").is_none());
    let targets = doc["meshes"][0]["primitives"][0]["targets"]
        .as_array()
        .expect("targets");
    assert_eq!(targets.len(), 2);
    for t in targets {
        assert_eq!(
            t.as_object().expect("object").keys().collect::<Vec<_>>(),
            ["POSITION"]
        );
    }
    // Base indices, POSITION, NORMAL, and one POSITION per target: nothing else.
    assert_eq!(doc["accessors"].as_array().expect("accessors").len(), 5);
}

#[test]
fn inconsistent_extras_are_refused_and_leave_no_file() {
    let d = tempfile::tempdir().expect("temp dir");
    let f = fixture();
    let path = d.path().join("bad.glb");
    let refuse = |mesh: &GltfMesh<'_>, needle: &str| {
        let err = write_gltf_with(&path, mesh).expect_err("inconsistent input is refused");
        assert!(
            err.to_string().contains(needle),
            "{err} should contain {needle:?}"
        );
    };
    refuse(
        &GltfMesh {
            normals: None,
            ..gltf_mesh(&f, &[], None)
        },
        "morph target normals need base normals",
    );
    refuse(
        &GltfMesh {
            target_normals: &f.target_normals[..1],
            ..gltf_mesh(&f, &[], None)
        },
        "1 target normals for 2 targets",
    );
    let short = VertexData::from_vec(vec![[0.0; 3]; 2]);
    let bad_normals = [f.target_normals[0].clone(), short];
    refuse(
        &GltfMesh {
            target_normals: &bad_normals,
            ..gltf_mesh(&f, &[], None)
        },
        "morph target normal 1 has 2 values",
    );
    let mut a = animation(Interpolation::Linear);
    a.times = vec![0.0, 0.5, 0.5];
    refuse(
        &gltf_mesh(&f, &[], Some(&a)),
        "key times 1 and 2 (0.5 and 0.5) are not strictly increasing",
    );
    a.times = vec![-1.0, 0.5, 1.0];
    refuse(&gltf_mesh(&f, &[], Some(&a)), "key time 0 is -1");
    a.times = vec![0.0, f32::NAN, 1.0];
    refuse(&gltf_mesh(&f, &[], Some(&a)), "key time 1 is NaN");
    let mut a = animation(Interpolation::Step);
    a.weights.pop();
    refuse(
        &gltf_mesh(&f, &[], Some(&a)),
        "5 weights for 3 key times × 2 targets",
    );
    let mut a = animation(Interpolation::Step);
    a.weights[3] = f32::INFINITY;
    refuse(&gltf_mesh(&f, &[], Some(&a)), "weight 1 of key 1 is inf");
    let mut a = animation(Interpolation::Step);
    a.times.clear();
    a.weights.clear();
    refuse(&gltf_mesh(&f, &[], Some(&a)), "no key times");
    let a = animation(Interpolation::Step);
    refuse(
        &GltfMesh {
            targets: &[],
            target_normals: &[],
            ..gltf_mesh(&f, &[], Some(&a))
        },
        "a weight animation needs morph targets",
    );
    assert_eq!(std::fs::read_dir(d.path()).expect("list").count(), 0);
}

#[test]
fn khronos_validator_reports_no_errors_and_no_warnings() {
    let d = tempfile::tempdir().expect("temp dir");
    let f = fixture();
    let linear = animation(Interpolation::Linear);
    let step = animation(Interpolation::Step);
    let mut files = Vec::new();
    let mut write = |name: &str, mesh: GltfMesh<'_>| {
        let path = d.path().join(name);
        write_gltf_with(&path, &mesh).expect("write");
        files.push(path);
    };
    write("full.glb", gltf_mesh(&f, &["a", "b"], Some(&linear)));
    write("full.gltf", gltf_mesh(&f, &[], Some(&step)));
    write(
        "no-target-normals.glb",
        GltfMesh {
            target_normals: &[],
            ..gltf_mesh(&f, &["a", "b"], Some(&step))
        },
    );
    write(
        "plain.glb",
        GltfMesh {
            targets: &[],
            target_normals: &[],
            normals: None,
            ..gltf_mesh(&f, &[], None)
        },
    );
    if let Some((report, clean)) = common::khronos_validate(&files) {
        println!("{report}");
        assert!(clean, "the validator found errors or warnings:\n{report}");
        assert_eq!(
            report.matches("errors=0 warnings=0").count(),
            files.len(),
            "{report}"
        );
    }
}

// ------------------------------------------------------------ animations as glTF

use shapespace::anim::curve::{blend, write_curve_gltf, Keys};
use shapespace::anim::gltf::{export_gltf, read_gltf};
use shapespace::mesh::{ShapeSet, Topology};
use std::sync::Arc;

/// A wavy 9 × 7 grid animated over `frames` frames by three independent motions.
fn waving(frames: usize) -> ShapeSet {
    let (w, h) = (9usize, 7usize);
    let mut tris = Vec::new();
    for j in 0..h - 1 {
        for i in 0..w - 1 {
            let a = (j * w + i) as u32;
            tris.push([a, a + 1, a + w as u32 + 1]);
            tris.push([a, a + w as u32 + 1, a + w as u32]);
        }
    }
    let topo = Topology::from_triangles(w * h, &tris).expect("grid");
    let geoms = (0..frames)
        .map(|t| {
            let s = t as f64 * 0.3;
            VertexData::from_vec(
                (0..w * h)
                    .map(|k| {
                        let (x, y) = ((k % w) as f64, (k / w) as f64);
                        [
                            x + 0.2 * (s + y).sin(),
                            y,
                            0.5 * (x * 0.6 + s).sin() + 0.1 * (y * s).cos(),
                        ]
                    })
                    .collect(),
            )
        })
        .collect();
    ShapeSet::unnamed(Arc::new(topo), geoms).expect("set")
}

/// Largest coordinate difference between two sequences of the same shape.
fn max_diff(a: &[VertexData<Point3>], b: &[VertexData<Point3>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(f, g)| f.values().iter().zip(g.values()))
        .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn exported_animation_reads_back_as_its_frames_and_validates() {
    let d = tempfile::tempdir().expect("temp dir");
    let set = waving(25);
    let path = d.path().join("wave.glb");
    let k = export_gltf(&path, &set, 25, 24.0, "wave").expect("export");
    assert!((3..=25).contains(&k), "{k} targets");
    let back = read_gltf(&path).expect("read back");
    assert_eq!(back.len(), set.len());
    assert_eq!(back.topology().triangles(), set.topology().triangles());
    // All bases: the keys reproduce the frames up to f32 rounding (coordinates below 10).
    let err = max_diff(set.geometries(), back.geometries());
    assert!(err < 1e-4, "all bases: max difference {err}");
    // Fewer bases: a coarser animation, not the same one.
    let path2 = d.path().join("wave2.gltf");
    export_gltf(&path2, &set, 2, 24.0, "wave").expect("export 2");
    let coarse = read_gltf(&path2).expect("read back 2");
    assert!(max_diff(set.geometries(), coarse.geometries()) > 10.0 * err);
    if let Some((report, clean)) = common::khronos_validate(&[path, path2]) {
        assert!(clean, "{report}");
    }
}

#[test]
fn catmull_rom_keys_interpolate_stay_affine_and_reproduce_lines() {
    let keys = Keys::new(
        vec![0.0, 1.0, 1.5, 3.0],
        vec![
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![0.5, 0.5, 0.0],
        ],
        3,
    )
    .expect("keys");
    for (t, w) in keys.times.iter().zip(&keys.weights) {
        assert_eq!(&keys.at(*t), w);
    }
    for i in 0..=300 {
        let w = keys.at(i as f64 / 100.0);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12, "t={i}: {w:?}");
    }
    // Keys on a line (evenly spaced in time): the curve is that line.
    let line = Keys::new(
        vec![0.0, 1.0, 2.0, 3.0],
        (0..4)
            .map(|i| vec![1.0 - 0.25 * i as f64, 0.25 * i as f64])
            .collect(),
        2,
    )
    .expect("line");
    for i in 0..=30 {
        let t = i as f64 / 10.0;
        let w = line.at(t);
        assert!((w[1] - 0.25 * t).abs() < 1e-12, "t={t}: {w:?}");
    }
    assert!(Keys::new(vec![0.0, 0.0], vec![vec![1.0], vec![1.0]], 1).is_err());
    assert!(Keys::new(vec![0.0], vec![vec![0.5, 0.4]], 2).is_err());
}

#[test]
fn a_curve_through_the_face_poses_plays_as_glb_and_validates() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/anim/face-poses");
    let dir = if dir.exists() {
        dir
    } else {
        PathBuf::from("/work/shared/data/anim/face-poses")
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("face-poses")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    paths.sort();
    assert_eq!(paths.len(), 9);
    let poses = shapespace::anim::read_frames(&paths).expect("one connectivity");
    let d = tempfile::tempdir().expect("temp dir");
    // Neutral → each expression in turn → back, one second apart, plus a blend of two.
    let mut csv = String::from("time,w1,w2,w3,w4,w5,w6,w7,w8,w9\n");
    let mut rows: Vec<Vec<f64>> = vec![];
    for e in 0..9 {
        let mut w = vec![0.0; 9];
        w[e] = 1.0;
        rows.push(w);
    }
    let mut mix = vec![0.0; 9];
    mix[2] = 0.5;
    mix[5] = 0.5;
    rows.push(mix);
    rows.push(rows[0].clone());
    for (i, w) in rows.iter().enumerate() {
        csv += &format!(
            "{},{}\n",
            i,
            w.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")
        );
    }
    let keys_path = d.path().join("keys.csv");
    std::fs::write(&keys_path, csv).expect("write keys");
    let keys = Keys::read_csv(&keys_path, 9).expect("keys");
    let out = d.path().join("faces.glb");
    let samples = write_curve_gltf(&out, &poses, &keys, 10.0, "faces").expect("curve");
    assert_eq!(samples, 101);
    let back = read_gltf(&out).expect("read back");
    assert_eq!(back.len(), samples);
    for (i, t) in [0usize, 10, 35, 90, 100]
        .into_iter()
        .map(|i| (i, i as f64 / 10.0))
    {
        let expected = blend(&poses, &keys.at(t));
        let err = max_diff(std::slice::from_ref(&expected), &back.geometries()[i..=i]);
        assert!(err < 1e-5, "sample {i}: {err}");
    }
    if let Some((report, clean)) = common::khronos_validate(&[out]) {
        assert!(clean, "{report}");
    }
}
