//! The glTF writer's morph extras (target normals, weight animation): read back with the
//! independent `gltf` crate, checked by the Khronos validator when it is installed, and
//! refused when inconsistent.

mod common;

use shapespace::gen::octahedron;
use shapespace::kernel::Point3;
use shapespace::mesh::io::{write_gltf_with, GltfMesh, Interpolation, WeightAnimation};
use shapespace::mesh::VertexData;
use std::path::{Path, PathBuf};
use std::process::Command;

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
