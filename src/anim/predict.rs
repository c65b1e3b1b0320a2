//! Prediction of quantized vectors before entropy coding, over time or over the mesh.
//!
//! A vector is either a set of time series (segments of equal length, e.g. the x, y and z
//! parts of a trajectory basis, or the per-frame coefficients of shape bases) or a
//! per-vertex field with 1 or 3 components (per-vertex coefficients of trajectory bases,
//! shape bases). Time series are predicted from the previous value (order 1) or the
//! linear extrapolation of the previous two (order 2); fields from the rounded mean of the
//! neighbours already coded, visiting vertices breadth-first. The encoder tries the
//! predictors that fit the vector and keeps the one that codes shortest, so prediction
//! is used exactly where it pays.

use crate::mesh::{Topology, VertexId};

/// How a quantized vector is predicted (stored as one byte).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Predictor {
    /// No prediction.
    None = 0,
    /// Previous value in each time series.
    Order1 = 1,
    /// `2·x(t−1) − x(t−2)` in each time series.
    Order2 = 2,
    /// Mean of the already coded mesh neighbours.
    Mesh = 3,
}

impl Predictor {
    /// The predictor stored as `byte`, if any.
    pub fn from_byte(byte: u8) -> Option<Predictor> {
        [
            Predictor::None,
            Predictor::Order1,
            Predictor::Order2,
            Predictor::Mesh,
        ]
        .into_iter()
        .find(|p| *p as u8 == byte)
    }
}

/// The structure of a vector, which decides the predictors that apply.
#[derive(Clone, Copy, Debug)]
pub enum Structure<'a> {
    /// Consecutive time series of `len` values each.
    Series {
        /// Length of each series.
        len: usize,
    },
    /// `components` values per vertex, vertex-major, on the mesh of `order`.
    Field {
        /// Values per vertex.
        components: usize,
        /// The visiting order and earlier neighbours.
        order: &'a VertexOrder,
    },
}

impl Structure<'_> {
    /// The predictors worth trying for this structure.
    pub fn candidates(&self) -> &'static [Predictor] {
        match self {
            Structure::Series { .. } => &[Predictor::None, Predictor::Order1, Predictor::Order2],
            Structure::Field { .. } => &[Predictor::None, Predictor::Mesh],
        }
    }
}

/// A breadth-first order of the vertices (component by component, each from its lowest
/// vertex), with each vertex's neighbours that come before it. (A topology has no
/// isolated vertices, so every vertex has neighbours.)
#[derive(Clone, Debug)]
pub struct VertexOrder {
    /// Vertices in visiting order.
    pub order: Vec<u32>,
    /// `earlier[start[k]..start[k + 1]]`: neighbours of `order[k]` visited before it.
    start: Vec<usize>,
    earlier: Vec<u32>,
}

impl VertexOrder {
    /// The breadth-first order of `topology`'s vertices.
    pub fn new(topology: &Topology) -> VertexOrder {
        let n = topology.vertex_count();
        let mut rank = vec![u32::MAX; n];
        let mut order = Vec::with_capacity(n);
        for seed in 0..n {
            if rank[seed] != u32::MAX {
                continue;
            }
            rank[seed] = order.len() as u32;
            order.push(seed as u32);
            let mut head = order.len() - 1;
            while head < order.len() {
                let v = order[head] as usize;
                head += 1;
                for w in topology.neighbors(VertexId(v as u32)) {
                    let w = w.0 as usize;
                    if rank[w] == u32::MAX {
                        rank[w] = order.len() as u32;
                        order.push(w as u32);
                    }
                }
            }
        }
        let mut start = Vec::with_capacity(n + 1);
        let mut earlier = Vec::new();
        start.push(0);
        for (k, &v) in order.iter().enumerate() {
            for w in topology.neighbors(VertexId(v)) {
                if (rank[w.0 as usize] as usize) < k {
                    earlier.push(w.0);
                }
            }
            start.push(earlier.len());
        }
        VertexOrder {
            order,
            start,
            earlier,
        }
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }
}

/// Rounded mean of `values[w·c + comp]` over the earlier neighbours w of the k-th vertex.
fn mesh_prediction(values: &[i64], order: &VertexOrder, k: usize, c: usize, comp: usize) -> i64 {
    let nb = &order.earlier[order.start[k]..order.start[k + 1]];
    if nb.is_empty() {
        return 0;
    }
    let sum: i128 = nb
        .iter()
        .map(|&w| i128::from(values[w as usize * c + comp]))
        .sum();
    let n = nb.len() as i128;
    // Round half up: floor((2·sum + n) / (2·n)).
    ((2 * sum + n).div_euclid(2 * n)) as i64
}

/// The prediction of position `i` of a time series from the values before it.
fn series_prediction(values: &[i64], len: usize, i: usize, p: Predictor) -> i64 {
    let t = i % len.max(1);
    match (p, t) {
        (Predictor::Order1, 1..) => values[i - 1],
        (Predictor::Order2, 1) => values[i - 1],
        (Predictor::Order2, 2..) => values[i - 1].saturating_mul(2).saturating_sub(values[i - 2]),
        _ => 0,
    }
}

/// Residuals of `values` under `predictor` (coding order: for fields, visiting order).
pub fn residuals(values: &[i64], structure: Structure<'_>, predictor: Predictor) -> Vec<i64> {
    match (structure, predictor) {
        (_, Predictor::None) => values.to_vec(),
        (Structure::Series { len }, p) => (0..values.len())
            .map(|i| values[i].wrapping_sub(series_prediction(values, len, i, p)))
            .collect(),
        (Structure::Field { components: c, order }, _) => {
            let mut out = Vec::with_capacity(values.len());
            for (k, &v) in order.order.iter().enumerate() {
                for comp in 0..c {
                    let pred = mesh_prediction(values, order, k, c, comp);
                    out.push(values[v as usize * c + comp].wrapping_sub(pred));
                }
            }
            out
        }
    }
}

/// The values whose [`residuals`] are `res`.
///
/// # Errors
/// A message if a value leaves the range of 62-bit integers (corrupt input), or the
/// predictor does not apply to the structure.
pub fn restore(res: &[i64], structure: Structure<'_>, predictor: Predictor) -> Result<Vec<i64>, String> {
    const LIMIT: i64 = 1 << 62;
    let check = |x: Option<i64>| match x {
        Some(x) if (-LIMIT..LIMIT).contains(&x) => Ok(x),
        _ => Err("predicted value out of range".to_string()),
    };
    match (structure, predictor) {
        (_, Predictor::None) => Ok(res.to_vec()),
        (Structure::Series { .. }, Predictor::Mesh)
        | (Structure::Field { .. }, Predictor::Order1 | Predictor::Order2) => {
            Err(format!("predictor {predictor:?} does not apply to this vector"))
        }
        (Structure::Series { len }, p) => {
            let mut out = Vec::with_capacity(res.len());
            for (i, &r) in res.iter().enumerate() {
                let pred = series_prediction(&out, len, i, p);
                out.push(check(r.checked_add(pred))?);
            }
            Ok(out)
        }
        (Structure::Field { components: c, order }, _) => {
            if res.len() != order.len() * c {
                return Err(format!("{} values for {} vertices × {c}", res.len(), order.len()));
            }
            let mut out = vec![0i64; res.len()];
            for (k, &v) in order.order.iter().enumerate() {
                for comp in 0..c {
                    let pred = mesh_prediction(&out, order, k, c, comp);
                    out[v as usize * c + comp] = check(res[k * c + comp].checked_add(pred))?;
                }
            }
            Ok(out)
        }
    }
}
