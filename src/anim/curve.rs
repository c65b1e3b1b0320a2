//! Animations built from base shapes (thesis 7.1): a curve w(t) through the space of
//! affine combinations of n base shapes, Σ wᵢ(t)·sᵢ with Σ wᵢ = 1, through key weights
//! with Catmull–Rom interpolation between them.
//!
//! The curve is cubic Hermite between keys with the finite-difference tangents
//! mᵢ = (wᵢ₊₁ − wᵢ₋₁)/(tᵢ₊₁ − tᵢ₋₁) (one-sided at the ends), so keys may be unevenly
//! spaced. Since the Hermite basis sums to one and every tangent sums to zero, the played
//! weights stay affine. The same curve played on other base shapes of the same
//! connectivity transfers its motion to them ("swapping bases").
//!
//! Keys are read from CSV: one key per line, `time,w₁,…,wₙ` (seconds, increasing); an
//! optional first line of column names and lines starting with `#` are skipped.

use std::path::Path;

use super::error::AnimError;
use crate::kernel::Point3;
use crate::mesh::io::{write_gltf_with, GltfMesh, Interpolation, WeightAnimation};
use crate::mesh::{ShapeSet, VertexData};

/// Key weights at increasing times.
#[derive(Clone, Debug, PartialEq)]
pub struct Keys {
    /// Key times, strictly increasing.
    pub times: Vec<f64>,
    /// One weight row per key, each of the same length n, summing to 1.
    pub weights: Vec<Vec<f64>>,
}

impl Keys {
    /// Checks times (finite, strictly increasing, at least one) and weights (one row of
    /// `n` finite weights per key, summing to 1 within 10⁻⁶).
    ///
    /// # Errors
    /// [`AnimError::Parameter`] naming the key.
    pub fn new(times: Vec<f64>, weights: Vec<Vec<f64>>, n: usize) -> Result<Keys, AnimError> {
        let bad = |m: String| Err(AnimError::Parameter(m));
        if times.is_empty() || times.len() != weights.len() {
            return bad(format!(
                "{} key times for {} weight rows",
                times.len(),
                weights.len()
            ));
        }
        for (i, (t, w)) in times.iter().zip(&weights).enumerate() {
            if !t.is_finite() || (i > 0 && *t <= times[i - 1]) {
                return bad(format!(
                    "key {}: time {t} is not finite and after the previous key",
                    i + 1
                ));
            }
            if w.len() != n {
                return bad(format!("key {}: {} weights for {n} base shapes", i + 1, w.len()));
            }
            let sum: f64 = w.iter().sum();
            if w.iter().any(|x| !x.is_finite()) || (sum - 1.0).abs() > 1e-6 {
                return bad(format!("key {}: weights sum to {sum}, not 1", i + 1));
            }
        }
        Ok(Keys { times, weights })
    }

    /// Reads keys for `n` base shapes from the CSV file at `path`.
    ///
    /// # Errors
    /// [`AnimError::Io`]; [`AnimError::Parameter`] naming the line.
    pub fn read_csv(path: &Path, n: usize) -> Result<Keys, AnimError> {
        let text = std::fs::read_to_string(path).map_err(|source| AnimError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let (mut times, mut weights) = (Vec::new(), Vec::new());
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Result<Vec<f64>, _> = line.split(',').map(|f| f.trim().parse::<f64>()).collect();
            match fields {
                Ok(f) if !f.is_empty() => {
                    times.push(f[0]);
                    weights.push(f[1..].to_vec());
                }
                _ if times.is_empty() && i == 0 => continue, // column names
                _ => {
                    return Err(AnimError::Parameter(format!(
                        "{} line {}: not comma-separated numbers",
                        path.display(),
                        i + 1
                    )))
                }
            }
        }
        Keys::new(times, weights, n)
    }

    /// The weights at time `t` (clamped to the key range).
    pub fn at(&self, t: f64) -> Vec<f64> {
        let (ts, ws) = (&self.times, &self.weights);
        let last = ts.len() - 1;
        if last == 0 || t <= ts[0] {
            return ws[0].clone();
        }
        if t >= ts[last] {
            return ws[last].clone();
        }
        let i = ts.partition_point(|&k| k <= t) - 1;
        let tangent = |k: usize| -> Vec<f64> {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(last));
            ws[b]
                .iter()
                .zip(&ws[a])
                .map(|(x, y)| (x - y) / (ts[b] - ts[a]))
                .collect()
        };
        let (m0, m1) = (tangent(i), tangent(i + 1));
        let h = ts[i + 1] - ts[i];
        let s = (t - ts[i]) / h;
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        (0..ws[i].len())
            .map(|c| h00 * ws[i][c] + h10 * h * m0[c] + h01 * ws[i + 1][c] + h11 * h * m1[c])
            .collect()
    }
}

/// The shape Σ wᵢ·sᵢ of `bases` for weights `w`.
pub fn blend(bases: &ShapeSet, w: &[f64]) -> VertexData<Point3> {
    let mut out = vec![[0.0; 3]; bases.vertex_count()];
    for (g, &wi) in bases.geometries().iter().zip(w) {
        for (o, p) in out.iter_mut().zip(g.values()) {
            for c in 0..3 {
                o[c] += wi * p[c];
            }
        }
    }
    VertexData::from_vec(out)
}

/// Writes the curve `keys` through `bases` as glTF: the first base shape is the mesh,
/// the others minus it are the morph targets, and the weights w₂ … wₙ are sampled at
/// `fps` from the first to the last key time (linear between samples). Returns the
/// number of samples.
///
/// # Errors
/// [`AnimError::Parameter`] for fewer than two base shapes, keys of another width or a
/// non-positive frame rate; [`AnimError::Write`].
pub fn write_curve_gltf(
    path: &Path,
    bases: &ShapeSet,
    keys: &Keys,
    fps: f64,
    name: &str,
) -> Result<usize, AnimError> {
    let n = bases.len();
    if n < 2 {
        return Err(AnimError::Parameter(
            "a curve needs at least two base shapes".into(),
        ));
    }
    if keys.weights[0].len() != n {
        return Err(AnimError::Parameter(format!(
            "{} weights per key for {n} base shapes",
            keys.weights[0].len()
        )));
    }
    if !(fps.is_finite() && fps > 0.0) {
        return Err(AnimError::Parameter(format!("frame rate {fps} is not positive")));
    }
    let (t0, t1) = (keys.times[0], keys.times[keys.times.len() - 1]);
    let samples = ((t1 - t0) * fps).floor() as usize + 1;
    let times: Vec<f64> = (0..samples).map(|i| t0 + i as f64 / fps).collect();
    let weights: Vec<f32> = times
        .iter()
        .flat_map(|&t| keys.at(t).into_iter().skip(1).map(|w| w as f32))
        .collect();
    let s0 = &bases.geometries()[0];
    let targets: Vec<VertexData<Point3>> = bases.geometries()[1..]
        .iter()
        .map(|g| {
            VertexData::from_vec(
                g.values()
                    .iter()
                    .zip(s0.values())
                    .map(|(p, q)| std::array::from_fn(|c| p[c] - q[c]))
                    .collect(),
            )
        })
        .collect();
    let topology = bases.topology();
    let normals = VertexData::from_vec(super::gltf::vertex_normals(topology, s0.values()));
    let target_normals: Vec<VertexData<Point3>> = bases.geometries()[1..]
        .iter()
        .map(|g| {
            let n1 = super::gltf::vertex_normals(topology, g.values());
            VertexData::from_vec(
                n1.iter()
                    .zip(normals.values())
                    .map(|(a, b)| std::array::from_fn(|c| a[c] - b[c]))
                    .collect(),
            )
        })
        .collect();
    let names: Vec<&str> = bases.names()[1..].iter().map(String::as_str).collect();
    let animation = WeightAnimation {
        name: name.to_string(),
        times: times.iter().map(|&t| (t - t0) as f32).collect(),
        weights,
        interpolation: Interpolation::Linear,
    };
    write_gltf_with(
        path,
        &GltfMesh {
            topology,
            positions: s0,
            normals: Some(&normals),
            targets: &targets,
            target_names: &names,
            target_normals: &target_normals,
            animation: Some(&animation),
        },
    )?;
    Ok(samples)
}
