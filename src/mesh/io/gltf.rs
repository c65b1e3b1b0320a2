//! glTF 2.0 writer: one triangle mesh with optional normals and morph targets.
//!
//! The container follows the extension: `.glb` writes the binary container (JSON chunk +
//! BIN chunk, the compact choice for large morph-target sets), anything else (`.gltf`)
//! writes JSON with the buffer embedded as a base64 `data:` URI, so one file is always
//! self-contained. glTF stores `FLOAT` (f32) attributes, so positions are rounded to f32
//! here (the only lossy writer; use OFF/OBJ/PLY for exact geometry).
//!
//! Layout: one buffer, one tightly packed buffer view per accessor: indices
//! (`UNSIGNED_INT`), `POSITION`, optional `NORMAL`, then one `POSITION` accessor per morph
//! target. Every `POSITION` accessor (base and targets) carries `min`/`max`, as the
//! specification requires. Target names go to `mesh.extras.targetNames` (the convention
//! Blender and three.js read), default weights to `mesh.weights` (all zero).
//!
//! Optional extras, appended after the above so that files without them are unchanged:
//! per-target `NORMAL` displacements (after each target's `POSITION` accessor), and one
//! animation of the node's morph weights (a `SCALAR` time accessor with `min`/`max`, then
//! a `SCALAR` weight accessor, `times × targets` values, in views without a `target`).
//!
//! [`write_gltf_instances`] writes the same mesh once and a scene of several nodes that
//! share it, each with its own name, translation and morph weights (glyph scenes).

use super::write::{atomically, WriteError};
use crate::kernel::Point3;
use crate::mesh::{Topology, VertexData};
use serde_json::{json, Value};
use std::path::Path;

/// A mesh to write as glTF.
#[derive(Clone, Copy, Debug)]
pub struct GltfMesh<'a> {
    /// Connectivity; must be a triangle mesh.
    pub topology: &'a Topology,
    /// Base (rest) positions.
    pub positions: &'a VertexData<Point3>,
    /// Optional unit normals, one per vertex.
    pub normals: Option<&'a VertexData<Point3>>,
    /// Morph targets as **displacements** from the base (glTF semantics: the rendered
    /// position is `base + Σ weight_k · target_k`), e.g. PCA basis vectors.
    pub targets: &'a [VertexData<Point3>],
    /// One name per target, or empty for unnamed targets.
    pub target_names: &'a [&'a str],
    /// Per-target NORMAL displacements (one per target), or empty for none. glTF has no
    /// target attribute without a base one, so these need [`GltfMesh::normals`].
    pub target_normals: &'a [VertexData<Point3>],
    /// An animation of the morph weights, or None.
    pub animation: Option<&'a WeightAnimation>,
}

/// Key-framed morph weights, written as one glTF animation of the mesh node's `weights`.
#[derive(Clone, Debug)]
pub struct WeightAnimation {
    /// Animation name.
    pub name: String,
    /// Key times in seconds, strictly increasing.
    pub times: Vec<f32>,
    /// One row of `targets.len()` weights per key time (row-major).
    pub weights: Vec<f32>,
    /// How weights move between keys.
    pub interpolation: Interpolation,
}

/// How an animated value moves between two key times (glTF sampler interpolation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Linear blend of the two keys.
    Linear,
    /// The earlier key's value holds until the next key.
    Step,
}

impl Interpolation {
    /// The glTF name of this interpolation.
    fn gltf_name(self) -> &'static str {
        match self {
            Interpolation::Linear => "LINEAR",
            Interpolation::Step => "STEP",
        }
    }
}

/// Writes `topology` with `base` positions and the displacement morph `targets` (named by
/// `names`, which is empty or has one name per target) as glTF 2.0; see [`GltfMesh`] and
/// the module documentation for the container chosen by the extension.
///
/// # Errors
/// [`WriteError::Invalid`] for a non-triangle topology, a count mismatch, or a value that
/// is not finite as f32; [`WriteError::Io`].
pub fn write_gltf<S: AsRef<str>>(
    path: impl AsRef<Path>,
    topology: &Topology,
    base: &VertexData<Point3>,
    targets: &[VertexData<Point3>],
    names: &[S],
) -> Result<(), WriteError> {
    let names: Vec<&str> = names.iter().map(AsRef::as_ref).collect();
    write_gltf_with(
        path,
        &GltfMesh {
            topology,
            positions: base,
            normals: None,
            targets,
            target_names: &names,
            target_normals: &[],
            animation: None,
        },
    )
}

/// Writes `mesh` as glTF 2.0 (`.glb`: binary container; otherwise embedded JSON).
///
/// # Errors
/// As [`write_gltf`].
pub fn write_gltf_with(path: impl AsRef<Path>, mesh: &GltfMesh<'_>) -> Result<(), WriteError> {
    let path = path.as_ref();
    let binary = is_binary(path);
    let (doc, bin) = encode(path, mesh, binary)?;
    write_container(path, &doc, &bin, binary)
}

/// One placement of the mesh in a scene written by [`write_gltf_instances`]: a named node
/// with its own translation and morph weights.
#[derive(Clone, Debug)]
pub struct GltfInstance<'a> {
    /// The node's name.
    pub name: &'a str,
    /// Where the node's origin goes.
    pub translation: [f32; 3],
    /// The node's morph-target weights, one per target of the mesh (overriding the
    /// mesh's default weights).
    pub weights: &'a [f32],
    /// Free data stored as the node's `extras` (e.g. the weights in another form).
    pub extras: Option<Value>,
}

/// Writes `mesh` once and a scene of `instances` that all refer to it, each with its own
/// name, translation and morph weights: many shapes of one shape space cost one copy of
/// the bases plus a few numbers per shape. Same containers as [`write_gltf_with`].
///
/// # Errors
/// As [`write_gltf`]; also [`WriteError::Invalid`] for no instances, a weight count
/// different from the target count, a non-finite weight or translation, or a mesh with
/// an animation (its channel targets a single node).
pub fn write_gltf_instances(
    path: impl AsRef<Path>,
    mesh: &GltfMesh<'_>,
    instances: &[GltfInstance<'_>],
) -> Result<(), WriteError> {
    let path = path.as_ref();
    if instances.is_empty() {
        return Err(WriteError::invalid(path, "a scene needs at least one instance"));
    }
    if mesh.animation.is_some() {
        return Err(WriteError::invalid(
            path,
            "instances cannot share a weight animation",
        ));
    }
    let targets = mesh.targets.len();
    let mut nodes = Vec::with_capacity(instances.len());
    for (i, instance) in instances.iter().enumerate() {
        if instance.weights.len() != targets {
            return Err(WriteError::invalid(
                path,
                format!(
                    "instance {i} ({}) has {} weights for {targets} targets",
                    instance.name,
                    instance.weights.len()
                ),
            ));
        }
        if instance
            .weights
            .iter()
            .chain(&instance.translation)
            .any(|x| !x.is_finite())
        {
            return Err(WriteError::invalid(
                path,
                format!(
                    "instance {i} ({}) has a non-finite weight or translation",
                    instance.name
                ),
            ));
        }
        let mut node = json!({"name": instance.name, "mesh": 0, "translation": instance.translation});
        if targets > 0 {
            node["weights"] = json!(instance.weights);
        }
        if let Some(extras) = &instance.extras {
            node["extras"] = extras.clone();
        }
        nodes.push(node);
    }
    let binary = is_binary(path);
    let (mut doc, bin) = encode(path, mesh, binary)?;
    doc["scenes"] = json!([{ "nodes": (0..instances.len()).collect::<Vec<_>>() }]);
    doc["nodes"] = Value::Array(nodes);
    write_container(path, &doc, &bin, binary)
}

/// Whether `path` asks for the binary container (`.glb`, any case).
fn is_binary(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"))
}

/// Writes the document (and, for `.glb`, the binary chunk) atomically.
fn write_container(path: &Path, doc: &Value, bin: &[u8], binary: bool) -> Result<(), WriteError> {
    let json = serde_json::to_vec(doc).map_err(|e| WriteError::invalid(path, e.to_string()))?;
    atomically(path, |w| {
        use std::io::Write;
        if binary {
            let json_pad = (4 - json.len() % 4) % 4;
            let bin_pad = (4 - bin.len() % 4) % 4;
            let json_len = (json.len() + json_pad) as u32;
            let bin_len = (bin.len() + bin_pad) as u32;
            let total = 12 + 8 + json_len + 8 + bin_len;
            w.write_all(&0x4654_6C67u32.to_le_bytes())?; // "glTF"
            w.write_all(&2u32.to_le_bytes())?;
            w.write_all(&total.to_le_bytes())?;
            w.write_all(&json_len.to_le_bytes())?;
            w.write_all(&0x4E4F_534Au32.to_le_bytes())?; // "JSON"
            w.write_all(&json)?;
            w.write_all(&b"   "[..json_pad])?;
            w.write_all(&bin_len.to_le_bytes())?;
            w.write_all(&0x004E_4942u32.to_le_bytes())?; // "BIN\0"
            w.write_all(bin)?;
            w.write_all(&[0u8; 3][..bin_pad])?;
        } else {
            w.write_all(&json)?;
        }
        Ok(())
    })
}

const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const TRIANGLES: u32 = 4;

/// Builds the JSON document and the binary buffer (embedded in the JSON unless `binary`).
fn encode(path: &Path, mesh: &GltfMesh<'_>, binary: bool) -> Result<(Value, Vec<u8>), WriteError> {
    let t = mesh.topology;
    let n = t.vertex_count();
    if !t.is_triangle_mesh() {
        return Err(WriteError::invalid(path, "glTF output needs a triangle mesh"));
    }
    let check = |what: &str, data: &VertexData<Point3>| {
        if data.len() == n {
            Ok(())
        } else {
            Err(WriteError::invalid(
                path,
                format!("{what} has {} values for {n} vertices", data.len()),
            ))
        }
    };
    check("positions", mesh.positions)?;
    if let Some(normals) = mesh.normals {
        check("normals", normals)?;
    }
    for (k, target) in mesh.targets.iter().enumerate() {
        check(&format!("morph target {k}"), target)?;
    }
    if !mesh.target_names.is_empty() && mesh.target_names.len() != mesh.targets.len() {
        return Err(WriteError::invalid(
            path,
            format!(
                "{} target names for {} targets",
                mesh.target_names.len(),
                mesh.targets.len()
            ),
        ));
    }
    if !mesh.target_normals.is_empty() {
        if mesh.target_normals.len() != mesh.targets.len() {
            return Err(WriteError::invalid(
                path,
                format!(
                    "{} target normals for {} targets",
                    mesh.target_normals.len(),
                    mesh.targets.len()
                ),
            ));
        }
        if mesh.normals.is_none() {
            return Err(WriteError::invalid(
                path,
                "morph target normals need base normals",
            ));
        }
        for (k, normal) in mesh.target_normals.iter().enumerate() {
            check(&format!("morph target normal {k}"), normal)?;
        }
    }
    if let Some(anim) = mesh.animation {
        check_animation(path, anim, mesh.targets.len())?;
    }

    let mut bin: Vec<u8> = Vec::new();
    let mut views: Vec<Value> = Vec::new();
    let mut accessors: Vec<Value> = Vec::new();

    // Indices.
    let tris = t.triangles();
    let start = bin.len();
    for c in tris.as_flattened() {
        bin.extend_from_slice(&c.to_le_bytes());
    }
    views.push(
        json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start,
                      "target": ELEMENT_ARRAY_BUFFER}),
    );
    accessors.push(
        json!({"bufferView": 0, "componentType": UNSIGNED_INT, "count": 3 * tris.len(),
                          "type": "SCALAR"}),
    );

    // One VEC3 float accessor; returns its index.
    let mut vec3 = |what: &str, data: &VertexData<Point3>, bounds: bool| -> Result<usize, WriteError> {
        let start = bin.len();
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for (v, p) in data.iter() {
            for axis in 0..3 {
                let x = p[axis] as f32;
                if !x.is_finite() {
                    return Err(WriteError::invalid(
                        path,
                        format!(
                            "{what}: vertex {v} has value {} on axis {axis}, not a finite f32",
                            p[axis]
                        ),
                    ));
                }
                lo[axis] = lo[axis].min(x);
                hi[axis] = hi[axis].max(x);
                bin.extend_from_slice(&x.to_le_bytes());
            }
        }
        views.push(
            json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start,
                          "target": ARRAY_BUFFER}),
        );
        let mut acc = json!({"bufferView": views.len() - 1, "componentType": FLOAT, "count": data.len(),
                             "type": "VEC3"});
        if bounds {
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        accessors.push(acc);
        Ok(accessors.len() - 1)
    };

    let position = vec3("positions", mesh.positions, true)?;
    let mut attributes = json!({ "POSITION": position });
    if let Some(normals) = mesh.normals {
        attributes["NORMAL"] = json!(vec3("normals", normals, false)?);
    }
    let mut targets = Vec::with_capacity(mesh.targets.len());
    for (k, target) in mesh.targets.iter().enumerate() {
        let mut attributes = json!({ "POSITION": vec3(&format!("morph target {k}"), target, true)? });
        if let Some(normal) = mesh.target_normals.get(k) {
            attributes["NORMAL"] = json!(vec3(&format!("morph target normal {k}"), normal, false)?);
        }
        targets.push(attributes);
    }
    let animation = mesh.animation.map(|anim| {
        // One SCALAR float accessor in a view without a target (animation data).
        let mut scalars = |values: &[f32], bounds: bool| -> usize {
            let start = bin.len();
            for x in values {
                bin.extend_from_slice(&x.to_le_bytes());
            }
            views.push(json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start}));
            let mut acc = json!({"bufferView": views.len() - 1, "componentType": FLOAT,
                                 "count": values.len(), "type": "SCALAR"});
            if bounds {
                acc["min"] = json!([values[0]]);
                acc["max"] = json!([values[values.len() - 1]]);
            }
            accessors.push(acc);
            accessors.len() - 1
        };
        let input = scalars(&anim.times, true);
        let output = scalars(&anim.weights, false);
        json!({
            "name": anim.name,
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}],
            "samplers": [{"input": input, "output": output,
                          "interpolation": anim.interpolation.gltf_name()}],
        })
    });

    let mut primitive = json!({"attributes": attributes, "indices": 0, "mode": TRIANGLES});
    let mut gmesh = json!({"primitives": []});
    if !targets.is_empty() {
        gmesh["weights"] = json!(vec![0.0f32; targets.len()]);
        primitive["targets"] = Value::Array(targets);
        if !mesh.target_names.is_empty() {
            gmesh["extras"] = json!({ "targetNames": mesh.target_names });
        }
    }
    gmesh["primitives"] = json!([primitive]);
    let mut buffer = json!({ "byteLength": bin.len() });
    if !binary {
        let mut uri = String::from("data:application/octet-stream;base64,");
        base64_into(&bin, &mut uri);
        buffer["uri"] = Value::String(uri);
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": "shapespace"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [gmesh],
        "buffers": [buffer],
        "bufferViews": views,
        "accessors": accessors,
    });
    if let Some(animation) = animation {
        doc["animations"] = json!([animation]);
    }
    Ok((doc, if binary { bin } else { Vec::new() }))
}

/// Checks `anim` against a mesh with `targets` morph targets: at least one target and one
/// key, finite non-negative strictly increasing times, one finite weight per key and target.
fn check_animation(path: &Path, anim: &WeightAnimation, targets: usize) -> Result<(), WriteError> {
    let invalid = |msg: String| {
        Err(WriteError::invalid(
            path,
            format!("animation {:?}: {msg}", anim.name),
        ))
    };
    if targets == 0 {
        return invalid("a weight animation needs morph targets".into());
    }
    if anim.times.is_empty() {
        return invalid("no key times".into());
    }
    if let Some((i, t)) = anim
        .times
        .iter()
        .enumerate()
        .find(|(_, t)| !t.is_finite() || **t < 0.0)
    {
        return invalid(format!("key time {i} is {t}, not a finite non-negative number"));
    }
    if let Some(i) = anim.times.windows(2).position(|w| w[0] >= w[1]) {
        return invalid(format!(
            "key times {i} and {} ({} and {}) are not strictly increasing",
            i + 1,
            anim.times[i],
            anim.times[i + 1]
        ));
    }
    if anim.weights.len() != anim.times.len() * targets {
        return invalid(format!(
            "{} weights for {} key times × {targets} targets",
            anim.weights.len(),
            anim.times.len()
        ));
    }
    if let Some(i) = anim.weights.iter().position(|w| !w.is_finite()) {
        return invalid(format!(
            "weight {} of key {} is {}, not finite",
            i % targets,
            i / targets,
            anim.weights[i]
        ));
    }
    Ok(())
}

/// Standard base64 (RFC 4648, with padding), appended to `out`.
fn base64_into(data: &[u8], out: &mut String) {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    out.reserve(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18u32, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> shift) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            let mut s = String::new();
            base64_into(input.as_bytes(), &mut s);
            assert_eq!(s, expected, "input {input:?}");
        }
    }
}
