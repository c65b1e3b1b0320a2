//! glTF 2.0 for animations: export a sequence as morph targets with a weight animation,
//! and read a glTF with morph targets back as a sequence (with the `gltf` crate).
//!
//! Export is a PCA of shapes (whatever the stream's layout): the mean shape is the base
//! mesh, the first k bases (σ_j·w_j, displacements) are the morph targets, and the
//! per-frame coefficients are the weights, one key per frame at the given frame rate,
//! interpolated linearly. With all bases the keys reproduce the frames up to f32 rounding.
//! Normals: the base mesh's area-weighted vertex normals, and per target the change of
//! those normals from the base to base + target.
//!
//! Reading takes the first mesh's first primitive: with a weight animation, one frame per
//! key time (base + Σ weight·target); without one, the base and then base + each target.

use std::path::Path;
use std::sync::Arc;

use super::error::AnimError;
use super::pca::{DataMatrix, Decomposition, Layout};
use crate::kernel::Point3;
use crate::mesh::io::{write_gltf_with, GltfMesh, Interpolation, WeightAnimation};
use crate::mesh::{ShapeSet, Topology, VertexData};

/// Whether `path` names a glTF file (`.glb` or `.gltf`, any case).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf"))
}

/// Area-weighted unit vertex normals of `positions` on `topology` (`[0, 0, 1]` where
/// the faces around a vertex cancel).
pub fn vertex_normals(topology: &Topology, positions: &[Point3]) -> Vec<Point3> {
    let mut n = vec![[0.0f64; 3]; positions.len()];
    for t in topology.triangles() {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let x = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        for i in t {
            for k in 0..3 {
                n[i as usize][k] += x[k];
            }
        }
    }
    n.into_iter()
        .map(|x| {
            let m = x.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            if m == 0.0 || !m.is_finite() {
                return [0.0, 0.0, 1.0];
            }
            let s = x.map(|c| c / m);
            let l = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
            s.map(|c| c / l)
        })
        .collect()
}

/// Writes `set` as glTF (`.glb` binary, else embedded `.gltf`): the mean shape with the
/// first `k` shape bases as morph targets and a linear weight animation at `fps` frames
/// per second. Returns the number of targets written.
///
/// # Errors
/// [`AnimError::Svd`], [`AnimError::Parameter`] for a non-positive frame rate,
/// [`AnimError::Write`].
pub fn export_gltf(path: &Path, set: &ShapeSet, k: usize, fps: f64, name: &str) -> Result<usize, AnimError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(AnimError::Parameter(format!("frame rate {fps} is not positive")));
    }
    let data = DataMatrix::new(set, Layout::Shapes, false);
    let dec = Decomposition::new(&data)?;
    let k = (0..k.min(dec.len()))
        .take_while(|&j| dec.singular[j] > 0.0)
        .count();
    let v = set.vertex_count();
    let shape = |values: &[f64], scale: f64| -> VertexData<Point3> {
        VertexData::from_vec(
            (0..v)
                .map(|i| std::array::from_fn(|c| scale * values[3 * i + c]))
                .collect(),
        )
    };
    let mean = shape(&dec.mean, 1.0);
    let targets: Vec<VertexData<Point3>> = (0..k).map(|j| shape(&dec.bases[j], dec.singular[j])).collect();
    let topology = set.topology();
    let normals = VertexData::from_vec(vertex_normals(topology, mean.values()));
    let target_normals: Vec<VertexData<Point3>> = targets
        .iter()
        .map(|t| {
            let moved: Vec<Point3> = mean
                .values()
                .iter()
                .zip(t.values())
                .map(|(p, d)| std::array::from_fn(|c| p[c] + d[c]))
                .collect();
            let n1 = vertex_normals(topology, &moved);
            VertexData::from_vec(
                n1.iter()
                    .zip(normals.values())
                    .map(|(a, b)| std::array::from_fn(|c| a[c] - b[c]))
                    .collect(),
            )
        })
        .collect();
    let frames = set.len();
    let animation = (k > 0).then(|| WeightAnimation {
        name: name.to_string(),
        times: (0..frames).map(|t| (t as f64 / fps) as f32).collect(),
        weights: (0..frames)
            .flat_map(|t| dec.coefficients[..k].iter().map(move |u| u[t] as f32))
            .collect(),
        interpolation: Interpolation::Linear,
    });
    let names: Vec<String> = (1..=k).map(|j| format!("basis {j}")).collect();
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    write_gltf_with(
        path,
        &GltfMesh {
            topology,
            positions: &mean,
            normals: Some(&normals),
            targets: &targets,
            target_names: &name_refs,
            target_normals: &target_normals,
            animation: animation.as_ref(),
        },
    )?;
    Ok(k)
}

/// Decodes standard base64 (with or without padding); None on a bad character.
fn unbase64(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    };
    let text = text.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    for chunk in text.chunks(4) {
        let mut n = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            n |= u32::from(value(c)?) << (18 - 6 * i);
        }
        let bytes = n.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Some(out)
}

/// Reads the glTF at `path` as a sequence (see the module documentation).
///
/// # Errors
/// [`AnimError::Io`]; [`AnimError::Gltf`] for a file the `gltf` crate refuses, one
/// without a triangle mesh, with an external or unreadable buffer, or with non-finite
/// values; [`AnimError::Mesh`] for invalid connectivity.
pub fn read_gltf(path: &Path) -> Result<ShapeSet, AnimError> {
    let err = |m: String| AnimError::Gltf {
        path: path.to_path_buf(),
        message: m,
    };
    let bytes = std::fs::read(path).map_err(|source| AnimError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let doc = gltf::Gltf::from_slice(&bytes).map_err(|e| err(e.to_string()))?;
    let mut buffers = Vec::new();
    for b in doc.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => doc.blob.clone().ok_or_else(|| err("no binary chunk".into()))?,
            gltf::buffer::Source::Uri(uri) => {
                let b64 = uri
                    .strip_prefix("data:")
                    .and_then(|r| r.split_once(";base64,"))
                    .map(|(_, d)| d)
                    .ok_or_else(|| err(format!("buffer {}: only embedded data URIs are read", b.index())))?;
                unbase64(b64).ok_or_else(|| err(format!("buffer {}: bad base64", b.index())))?
            }
        };
        if data.len() < b.length() {
            return Err(err(format!(
                "buffer {} is shorter than its byteLength",
                b.index()
            )));
        }
        buffers.push(data);
    }
    let get = |b: gltf::Buffer<'_>| buffers.get(b.index()).map(Vec::as_slice);
    let mesh = doc.meshes().next().ok_or_else(|| err("no mesh".into()))?;
    let prim = mesh
        .primitives()
        .next()
        .ok_or_else(|| err("mesh has no primitive".into()))?;
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Err(err("the primitive is not a triangle list".into()));
    }
    let reader = prim.reader(get);
    let base: Vec<[f32; 3]> = reader
        .read_positions()
        .ok_or_else(|| err("no POSITION".into()))?
        .collect();
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..base.len() as u32).collect(),
    };
    if indices.len() % 3 != 0 {
        return Err(err(format!("{} indices are not whole triangles", indices.len())));
    }
    let tris: Vec<[u32; 3]> = indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let topology = Topology::from_triangles(base.len(), &tris).map_err(AnimError::Mesh)?;
    let mut targets = Vec::new();
    for (k, (pos, _, _)) in reader.read_morph_targets().enumerate() {
        let t: Vec<[f32; 3]> = pos
            .ok_or_else(|| err(format!("morph target {k} has no POSITION")))?
            .collect();
        if t.len() != base.len() {
            return Err(err(format!(
                "morph target {k} has {} values for {} vertices",
                t.len(),
                base.len()
            )));
        }
        targets.push(t);
    }
    let frame = |w: &[f32]| -> Vec<Point3> {
        (0..base.len())
            .map(|i| {
                std::array::from_fn(|c| {
                    f64::from(base[i][c])
                        + targets
                            .iter()
                            .zip(w)
                            .map(|(t, &wk)| f64::from(wk) * f64::from(t[i][c]))
                            .sum::<f64>()
                })
            })
            .collect()
    };
    let keys = weight_keys(&doc, &mesh, get, targets.len()).map_err(err)?;
    let frames: Vec<Vec<Point3>> = match keys {
        Some(rows) => rows.iter().map(|w| frame(w)).collect(),
        None => std::iter::once(frame(&[]))
            .chain((0..targets.len()).map(|k| {
                let mut w = vec![0.0; targets.len()];
                w[k] = 1.0;
                frame(&w)
            }))
            .collect(),
    };
    super::sequence::from_frames(Arc::new(topology), frames)
}

/// The rows of weights of the first animation channel that drives `mesh`'s weights, if
/// any.
fn weight_keys<'a>(
    doc: &'a gltf::Gltf,
    mesh: &gltf::Mesh<'_>,
    get: impl Clone + Fn(gltf::Buffer<'a>) -> Option<&'a [u8]>,
    targets: usize,
) -> Result<Option<Vec<Vec<f32>>>, String> {
    for anim in doc.animations() {
        for ch in anim.channels() {
            let drives = ch.target().property() == gltf::animation::Property::MorphTargetWeights
                && ch
                    .target()
                    .node()
                    .mesh()
                    .is_some_and(|m| m.index() == mesh.index());
            if !drives || targets == 0 {
                continue;
            }
            let r = ch.reader(get.clone());
            let times: Vec<f32> = r.read_inputs().ok_or("animation without key times")?.collect();
            let weights: Vec<f32> = match r.read_outputs() {
                Some(gltf::animation::util::ReadOutputs::MorphTargetWeights(w)) => w.into_f32().collect(),
                _ => return Err("animation weights unreadable".into()),
            };
            let per_key = if ch.sampler().interpolation() == gltf::animation::Interpolation::CubicSpline {
                3 * targets
            } else {
                targets
            };
            if weights.len() != times.len() * per_key {
                return Err(format!(
                    "{} weights for {} keys × {per_key}",
                    weights.len(),
                    times.len()
                ));
            }
            let offset = if per_key == targets { 0 } else { targets };
            return Ok(Some(
                weights
                    .chunks_exact(per_key)
                    .map(|row| row[offset..offset + targets].to_vec())
                    .collect(),
            ));
        }
    }
    Ok(None)
}
