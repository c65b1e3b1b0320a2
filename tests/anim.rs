//! Animation decomposition, the `.ssa` stream and its coder, checked against closed forms
//! (rank-2 animations, Eckart–Young, rigid motions) and independent error bounds.

use std::sync::Arc;

use shapespace::anim::coder::{decode_ints, encode_ints};
use shapespace::anim::normalize::{normalize, Affine};
use shapespace::anim::pca::{DataMatrix, Decomposition, Layout};
use shapespace::anim::quantize::{mean_step, QuantBasis, Quantized};
use shapespace::anim::stream::{read, read_prefix, write};
use shapespace::anim::{compress, decompress, read_frames, Analysis, Options, Quality};
use shapespace::kernel::Point3;
use shapespace::mesh::{ShapeSet, Topology, VertexData};

/// A `w × h` grid of triangles (vertex `(i, j)` at index `j·w + i`).
fn grid(w: usize, h: usize) -> (Topology, Vec<Point3>) {
    let mut tris = Vec::new();
    for j in 0..h - 1 {
        for i in 0..w - 1 {
            let a = (j * w + i) as u32;
            let (b, c, d) = (a + 1, a + w as u32, a + w as u32 + 1);
            tris.push([a, b, d]);
            tris.push([a, d, c]);
        }
    }
    let pos = (0..w * h)
        .map(|k| [(k % w) as f64, (k / w) as f64, 0.0])
        .collect();
    (Topology::from_triangles(w * h, &tris).expect("grid"), pos)
}

/// Frames p + a(t)·D1 + b(t)·D2 with orthogonal fields and zero-mean orthogonal signals.
fn rank2(frames: usize) -> (ShapeSet, f64, f64) {
    let (topo, pos) = grid(12, 9);
    let n = pos.len();
    let d1: Vec<Point3> = pos.iter().map(|p| [0.0, 0.0, (p[0] * 0.5).sin()]).collect();
    let d2: Vec<Point3> = pos.iter().map(|p| [0.3 * (p[1] * 0.7).cos(), 0.0, 0.0]).collect();
    let a = |t: usize| (2.0 * std::f64::consts::PI * t as f64 / frames as f64).sin();
    let b = |t: usize| 0.5 * (4.0 * std::f64::consts::PI * t as f64 / frames as f64).cos();
    let geoms = (0..frames)
        .map(|t| {
            VertexData::from_vec(
                (0..n)
                    .map(|i| std::array::from_fn(|c| pos[i][c] + a(t) * d1[i][c] + b(t) * d2[i][c]))
                    .collect(),
            )
        })
        .collect();
    let norm = |v: &[Point3]| {
        v.iter()
            .map(|p| p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
            .sum::<f64>()
            .sqrt()
    };
    let sa = (0..frames).map(|t| a(t) * a(t)).sum::<f64>().sqrt();
    let sb = (0..frames).map(|t| b(t) * b(t)).sum::<f64>().sqrt();
    let set = ShapeSet::unnamed(Arc::new(topo), geoms).expect("set");
    (set, norm(&d1) * sa, norm(&d2) * sb)
}

/// KG error computed here from its definition, independently of the crate's metrics.
fn kg(a: &ShapeSet, b: &ShapeSet) -> f64 {
    let mut num = 0.0;
    let mut den = 0.0;
    for (f, g) in a.geometries().iter().zip(b.geometries()) {
        let n = f.len() as f64;
        let c: [f64; 3] = std::array::from_fn(|k| f.values().iter().map(|p| p[k]).sum::<f64>() / n);
        for (p, q) in f.values().iter().zip(g.values()) {
            for k in 0..3 {
                num += (p[k] - q[k]).powi(2);
                den += (p[k] - c[k]).powi(2);
            }
        }
    }
    100.0 * (num / den).sqrt()
}

#[test]
fn a_rank_two_animation_has_the_closed_form_singular_values_in_shape_layout() {
    let (set, s1, s2) = rank2(40);
    let data = DataMatrix::new(&set, Layout::Shapes, false);
    let dec = Decomposition::new(&data).expect("svd");
    // D1 ⊥ D2 (different coordinates), a ⊥ b and both zero-mean over a period.
    let (big, small) = if s1 > s2 { (s1, s2) } else { (s2, s1) };
    assert!(
        (dec.singular[0] - big).abs() < 1e-9 * big,
        "{} vs {big}",
        dec.singular[0]
    );
    assert!(
        (dec.singular[1] - small).abs() < 1e-9 * big,
        "{} vs {small}",
        dec.singular[1]
    );
    assert!(
        dec.singular[2] < 1e-9 * big,
        "third singular value {}",
        dec.singular[2]
    );
    let rebuilt = dec.reconstruct(2);
    let err = rebuilt
        .iter()
        .zip(&data.values)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-9, "rank-2 reconstruction off by {err}");
}

#[test]
fn reconstruction_error_follows_eckart_young_and_falls_with_k() {
    let (set, _, _) = rank2(30);
    // Add a non-low-rank wobble so that every k matters.
    let geoms: Vec<_> = set
        .geometries()
        .iter()
        .enumerate()
        .map(|(t, g)| {
            g.map(|p| {
                [
                    p[0],
                    p[1] + 0.01 * ((t * t) as f64 * 0.37 + p[0] * 1.3).sin(),
                    p[2],
                ]
            })
        })
        .collect();
    let set = ShapeSet::unnamed(set.topology_arc().clone(), geoms).expect("set");
    for layout in [Layout::Shapes, Layout::Trajectories] {
        let data = DataMatrix::new(&set, layout, false);
        let dec = Decomposition::new(&data).expect("svd");
        let mut previous = f64::INFINITY;
        for k in 0..=dec.len() {
            let r = dec.reconstruct(k);
            let e2: f64 = r.iter().zip(&data.values).map(|(a, b)| (a - b).powi(2)).sum();
            let tail: f64 = dec.singular[k..].iter().map(|s| s * s).sum();
            assert!(
                (e2 - tail).abs() <= 1e-9 * (1.0 + tail),
                "{layout:?} k={k}: {e2} vs {tail}"
            );
            assert!(e2 <= previous + 1e-12, "{layout:?}: error rose at k={k}");
            previous = e2;
        }
        assert!(previous < 1e-18, "{layout:?}: all bases leave {previous}");
    }
}

#[test]
fn normalization_removes_rigid_motion_and_scale_without_flipping_axes() {
    let (topo, pos) = grid(7, 4);
    let pos: Vec<Point3> = pos
        .iter()
        .map(|p| [p[0] * 1.7, p[1], 0.3 * p[0] * p[1] + 0.1 * p[0] * p[0]])
        .collect();
    // The same shape turned through a full circle about z, scaled and moved.
    let frames: Vec<VertexData<Point3>> = (0..36)
        .map(|t| {
            let a = t as f64 * std::f64::consts::PI / 18.0;
            let s = 1.0 + 0.5 * t as f64 / 36.0;
            VertexData::from_vec(
                pos.iter()
                    .map(|p| {
                        [
                            s * (a.cos() * p[0] - a.sin() * p[1]) + t as f64,
                            s * (a.sin() * p[0] + a.cos() * p[1]) - 2.0,
                            s * p[2] + 0.5 * t as f64,
                        ]
                    })
                    .collect(),
            )
        })
        .collect();
    let set = ShapeSet::unnamed(Arc::new(topo), frames).expect("set");
    let n = normalize(&set);
    for (t, g) in n.frames.iter().enumerate() {
        for (p, q) in g.values().iter().zip(n.frames[0].values()) {
            for c in 0..3 {
                assert!(
                    (p[c] - q[c]).abs() < 1e-9,
                    "frame {t}: normalized shape differs ({p:?} vs {q:?})"
                );
            }
        }
        for (y, x) in g.values().iter().zip(set.geometries()[t].values()) {
            let back = n.maps[t].apply(*y);
            for c in 0..3 {
                assert!((back[c] - x[c]).abs() < 1e-9, "frame {t}: map back misses");
            }
        }
    }
    // Unit variance along each axis.
    for c in 0..3 {
        let var: f64 = n.frames[5].values().iter().map(|p| p[c] * p[c]).sum::<f64>() / pos.len() as f64;
        assert!((var - 1.0).abs() < 1e-9, "axis {c} variance {var}");
    }
}

#[test]
fn full_stream_stays_within_the_quantization_bound() {
    let (set, _, _) = rank2(24);
    for layout in [Layout::Shapes, Layout::Trajectories] {
        let analysis = Analysis::new(&set, layout, false).expect("analysis");
        let dec = &analysis.decomposition;
        let step = analysis.step_for_bits(10);
        let q = analysis.quantize(step, None).expect("quantize");
        let (back, topo) = read(&write(&q, set.topology()), None).expect("decode");
        assert_eq!(topo.triangles(), set.topology().triangles());
        let played = back.model(usize::MAX).play();
        // Per value: mean error ≤ Δ/(2√n); per basis |Δ²(q_u q_w) − σ²uw|/σ ≤
        // Δ(|σu| + |σw|)/(2σ) + Δ²/(4σ); bases not kept are below Δ/2 in every value.
        let n = match layout {
            Layout::Shapes => set.len(),
            Layout::Trajectories => set.vertex_count(),
        } as f64;
        let data = DataMatrix::new(&set, layout, false);
        let d = data.dims();
        let mut bound = vec![step / (2.0 * n.sqrt()); data.values.len()];
        for j in 0..dec.len() {
            let s = dec.singular[j];
            if s == 0.0 {
                continue;
            }
            for i in 0..n as usize {
                for k in 0..d {
                    let (a, b) = (s * dec.coefficients[j][i], s * dec.bases[j][k]);
                    bound[i * d + k] +=
                        step * (a.abs() + b.abs()) / (2.0 * s) + step * step / (4.0 * s) + 1e-12;
                }
            }
        }
        let decoded = DataMatrix::new(&ShapeSet::unnamed(topo, played).expect("set"), layout, false);
        for (i, ((x, y), b)) in data.values.iter().zip(&decoded.values).zip(&bound).enumerate() {
            assert!(
                (x - y).abs() <= *b,
                "{layout:?} value {i}: error {} above bound {b}",
                (x - y).abs()
            );
        }
    }
}

#[test]
fn every_prefix_decodes_and_error_falls_with_each_basis() {
    let (set, _, _) = rank2(20);
    let geoms: Vec<_> = set
        .geometries()
        .iter()
        .enumerate()
        .map(|(t, g)| g.map(|p| [p[0] + 0.05 * ((t as f64) * 0.9 + p[1]).sin(), p[1], p[2]]))
        .collect();
    let set = ShapeSet::unnamed(set.topology_arc().clone(), geoms).expect("set");
    let c = compress(
        &set,
        &Options {
            quality: Quality::Bits(14),
            ..Options::default()
        },
    )
    .expect("compress");
    let full = decompress(&c.bytes, None).expect("full");
    assert!((kg(&set, &full) - c.kg_error).abs() < 1e-9 * (1.0 + c.kg_error));
    let total = c.quantized.bases.len();
    assert!(total >= 3, "{total} bases");
    let mut previous = f64::INFINITY;
    let mut seen = 0;
    for cut in 0..=c.bytes.len() {
        let prefix = &c.bytes[..cut];
        match read_prefix(prefix, None) {
            Ok(p) => {
                let k = p.quantized.bases.len();
                assert_eq!(p.announced, total);
                if k < total {
                    let e = p.stopped.expect("a short prefix says why it stopped");
                    assert!(
                        e.to_string().contains(&format!("BASE {}", k + 1)),
                        "cut {cut}: {e}"
                    );
                } else {
                    assert!(p.stopped.is_none());
                }
                if k >= seen {
                    let frames = p.quantized.model(k).play();
                    let e = kg(&set, &ShapeSet::unnamed(p.topology, frames).expect("set"));
                    if k > seen || seen == 0 {
                        assert!(e <= previous * (1.0 + 1e-12), "k={k}: KG {e} above {previous}");
                        previous = e;
                    }
                    seen = k;
                }
                if cut < c.bytes.len() {
                    let err = read(prefix, None).expect_err("a strict read refuses a truncated file");
                    assert!(err.to_string().starts_with("chunk "), "{err}");
                }
            }
            Err(e) => {
                let s = e.to_string();
                assert!(
                    ["chunk file", "chunk HEAD", "chunk MEAN"]
                        .iter()
                        .any(|c| s.starts_with(c)),
                    "cut {cut}: {s}"
                );
            }
        }
    }
    assert_eq!(seen, total);
}

#[test]
fn corrupt_bytes_are_refused_naming_their_chunk() {
    let (set, _, _) = rank2(16);
    let c = compress(&set, &Options::default()).expect("compress");
    // Walk the chunks and flip one payload byte of each.
    let mut at = 12;
    let mut index = 0;
    while at < c.bytes.len() {
        let len = u32::from_le_bytes(c.bytes[at + 4..at + 8].try_into().expect("4 bytes")) as usize;
        let tag = String::from_utf8_lossy(&c.bytes[at..at + 4]).into_owned();
        let name = if tag == "BASE" {
            index += 1;
            format!("BASE {index}")
        } else {
            tag
        };
        let mut bad = c.bytes.clone();
        bad[at + 8 + len / 2] ^= 0x10;
        let err = decompress(&bad, None).expect_err("corrupt file refused");
        assert_eq!(
            err.to_string(),
            format!("chunk {name} at byte {at}: checksum mismatch (corrupt)")
        );
        at += 12 + len;
    }
    let mut bad = c.bytes.clone();
    bad[0] = b'X';
    assert!(decompress(&bad, None)
        .expect_err("bad magic")
        .to_string()
        .contains("chunk file"));
    let mut bad = c.bytes.clone();
    bad[8] = 9;
    assert!(decompress(&bad, None)
        .expect_err("bad version")
        .to_string()
        .contains("version 9"));
    assert!(decompress(&[], None).is_err());
}

#[test]
fn frames_with_another_connectivity_are_named() {
    let d = tempfile::tempdir().expect("dir");
    let (topo, pos) = grid(4, 3);
    let tris = topo.triangles();
    let write = |name: &str, tris: &[[u32; 3]], n: usize| {
        let mut s = String::new();
        for p in &pos[..n] {
            s += &format!("v {} {} {}\n", p[0], p[1], p[2]);
        }
        for t in tris {
            s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        let path = d.path().join(name);
        std::fs::write(&path, s).expect("write");
        path
    };
    let a = write("a.obj", &tris, pos.len());
    let mut other = tris.clone();
    other[5] = [other[5][0], other[5][2], other[5][1]];
    other.swap(5, 6);
    let b = write("b.obj", &other, pos.len());
    let err = read_frames(&[a.clone(), a.clone(), b.clone()]).expect_err("mismatch");
    let s = err.to_string();
    assert!(s.starts_with("frame 2 (") && s.contains("b.obj"), "{s}");
    assert!(
        s.contains(&format!(
            "face 5 is {:?}, the first frame has {:?}",
            other[5], tris[5]
        )),
        "{s}"
    );
    let short = write("c.obj", &tris[..4], pos.len());
    let s = read_frames(&[a.clone(), short])
        .expect_err("fewer faces")
        .to_string();
    assert!(s.contains("face 4 is missing"), "{s}");
    let ok = read_frames(&[a.clone(), a]).expect("same connectivity");
    assert_eq!(ok.len(), 2);
    assert_eq!(ok.names(), ["a", "a"]);
    assert!(matches!(
        read_frames::<std::path::PathBuf>(&[]),
        Err(shapespace::anim::AnimError::NoFrames)
    ));
}

#[test]
fn kg_error_target_is_met_within_five_percent() {
    let (set, _, _) = rank2(30);
    let geoms: Vec<_> = set
        .geometries()
        .iter()
        .enumerate()
        .map(|(t, g)| g.map(|p| [p[0], p[1], p[2] + 0.02 * ((t as f64) * 1.3 + p[0] * p[1]).cos()]))
        .collect();
    let set = ShapeSet::unnamed(set.topology_arc().clone(), geoms).expect("set");
    for target in [2.0, 0.5, 0.1] {
        for layout in [Layout::Trajectories, Layout::Shapes] {
            let opts = Options {
                layout,
                quality: Quality::KgError(target),
                ..Options::default()
            };
            let c = compress(&set, &opts).expect("compress");
            let e = kg(&set, &decompress(&c.bytes, None).expect("decode"));
            assert!(
                e <= target && e >= 0.95 * target,
                "{layout:?} target {target}: {e}"
            );
        }
    }
}

#[test]
fn integers_round_trip_including_extremes() {
    let mut values: Vec<i64> = (-300..300).collect();
    values.extend([
        0,
        0,
        0,
        0,
        1 << 40,
        -(1 << 40),
        (1 << 61) + 12345,
        -(1 << 61),
        13,
        14,
        15,
        16,
    ]);
    values.extend(std::iter::repeat_n(0, 1000));
    let bytes = encode_ints(&values);
    assert_eq!(decode_ints(&bytes, values.len()).expect("decodes"), values);
    assert_eq!(
        decode_ints(&encode_ints(&[]), 0).expect("empty"),
        Vec::<i64>::new()
    );
}

#[test]
fn skewed_streams_cost_close_to_their_entropy() {
    // 10 000 values: 0 with probability 0.9, else ±1: entropy 0.569 bits per value
    // (0.469 for the zero flag plus 0.1 for the sign), so about 711 bytes.
    let mut state = 12345u64;
    let values: Vec<i64> = (0..10_000)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (state >> 33) as f64 / (1u64 << 31) as f64;
            if u < 0.9 {
                0
            } else if u < 0.95 {
                1
            } else {
                -1
            }
        })
        .collect();
    let bytes = encode_ints(&values).len();
    assert!(bytes < 780, "{bytes} bytes for an entropy of about 711");
    assert!(bytes > 640, "{bytes} bytes is below the entropy bound");
}

#[test]
fn garbage_and_short_coded_input_never_panics() {
    assert!(decode_ints(&[1, 2, 3], 5).is_err());
    assert!(decode_ints(&[0; 8], 1 << 40).is_err());
    for seed in 0..50u8 {
        let bytes: Vec<u8> = (0..40u8)
            .map(|i| i.wrapping_mul(seed).wrapping_add(seed))
            .collect();
        let _ = decode_ints(&bytes, 100);
    }
}

/// Recomputes every chunk's CRC-32 (as the fuzz target does), so that mutations reach
/// the payload parsers.
fn refix_checksums(bytes: &mut [u8]) {
    let mut at = 12;
    while at + 8 <= bytes.len() {
        let len = u32::from_le_bytes(bytes[at + 4..at + 8].try_into().expect("4 bytes")) as usize;
        let end = at + 8 + len;
        if end + 4 > bytes.len() {
            break;
        }
        let mut h = crc32fast::Hasher::new();
        h.update(&bytes[at..at + 4]);
        h.update(&bytes[at + 8..end]);
        bytes[end..end + 4].copy_from_slice(&h.finalize().to_le_bytes());
        at = end + 4;
    }
}

#[test]
fn mutated_payloads_with_valid_checksums_decode_or_fail_without_panicking() {
    let (set, _, _) = rank2(12);
    for layout in [Layout::Shapes, Layout::Trajectories] {
        let c = compress(
            &set,
            &Options {
                layout,
                normalized: layout == Layout::Shapes,
                ..Options::default()
            },
        )
        .expect("compress");
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let (mut ok, mut refused) = (0, 0);
        for _ in 0..3000 {
            let mut bytes = c.bytes.clone();
            for _ in 0..1 + next() % 4 {
                let i = 12 + (next() as usize) % (bytes.len() - 12);
                bytes[i] ^= 1 << (next() % 8);
            }
            refix_checksums(&mut bytes);
            match decompress(&bytes, None) {
                Ok(s) => {
                    assert!(!s.is_empty());
                    ok += 1;
                }
                Err(e) => {
                    assert!(e.to_string().starts_with("chunk "), "{e}");
                    refused += 1;
                }
            }
        }
        assert!(
            refused > 0 && ok + refused == 3000,
            "{layout:?}: {ok} decoded, {refused} refused"
        );
    }
}

/// `a · b` summed as the model documents: four partial sums of the j ≡ 0 … 3 (mod 4)
/// below the last multiple of 4, `(s₀ + s₁) + (s₂ + s₃)`, plus the sum of the rest.
fn reference_dot(a: &[f64], b: &[f64]) -> f64 {
    let whole = a.len() / 4 * 4;
    let mut s = [0.0f64; 4];
    for j in 0..whole {
        s[j % 4] += a[j] * b[j];
    }
    let rest: f64 = (whole..a.len()).map(|j| a[j] * b[j]).sum();
    (s[0] + s[1]) + (s[2] + s[3]) + rest
}

/// Frame `t` of `q` with `k` bases, synthesised value by value from the stored integers.
fn reference_frame(q: &Quantized, k: usize, t: usize) -> Vec<Point3> {
    let (f, v) = (q.frames, q.vertices);
    let n = match q.layout {
        Layout::Shapes => f,
        Layout::Trajectories => v,
    };
    let ms = mean_step(q.step, n);
    let bases = &q.bases[..k.min(q.bases.len())];
    (0..v)
        .map(|i| {
            let p: Point3 = std::array::from_fn(|c| {
                let (sample, dim) = match q.layout {
                    Layout::Shapes => (t, 3 * i + c),
                    Layout::Trajectories => (i, c * f + t),
                };
                let coef: Vec<f64> = bases
                    .iter()
                    .map(|b| q.step * q.step / b.sigma * b.u[sample] as f64)
                    .collect();
                let basis: Vec<f64> = bases.iter().map(|b| b.w[dim] as f64).collect();
                ms * q.mean[dim] as f64 + reference_dot(&coef, &basis)
            });
            q.maps.get(t).map_or(p, |m| m.apply(p))
        })
        .collect()
}

#[test]
fn decoded_frames_equal_a_value_by_value_synthesis_bit_for_bit() {
    let (topo, _) = grid(61, 67); // 4087 vertices: not a multiple of the blocks
    let topo = Arc::new(topo);
    let (f, v) = (9usize, topo.vertex_count());
    let mut state = 3u64;
    let mut next = move |m: i64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) as i64 % (2 * m + 1)) - m
    };
    for layout in [Layout::Shapes, Layout::Trajectories] {
        for normalized in [false, true] {
            let (n, d) = match layout {
                Layout::Shapes => (f, 3 * v),
                Layout::Trajectories => (v, 3 * f),
            };
            let maps = if normalized {
                (0..f)
                    .map(|_| Affine {
                        linear: std::array::from_fn(|_| std::array::from_fn(|_| next(1000) as f64 / 300.0)),
                        offset: std::array::from_fn(|_| next(1000) as f64 / 7.0),
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let q = Quantized {
                layout,
                frames: f,
                vertices: v,
                step: 0.37e-3,
                maps,
                mean: (0..d).map(|_| next(100_000)).collect(),
                bases: (0..f.min(d).min(9))
                    .map(|j| QuantBasis {
                        sigma: 1.7 / (j + 1) as f64,
                        u: (0..n).map(|_| next(5000 >> j)).collect(),
                        w: (0..d).map(|_| next(3000)).collect(),
                    })
                    .collect(),
            };
            for k in [0, 1, 3, 4, 5, 9] {
                let model = q.model(k);
                for t in [0, 4, f - 1] {
                    let want = reference_frame(&q, k, t);
                    let got = model.frame(t);
                    for (i, (a, b)) in got.values().iter().zip(&want).enumerate() {
                        assert!(
                            (0..3).all(|c| a[c].to_bits() == b[c].to_bits()),
                            "{layout:?} normalized {normalized} k {k} frame {t} vertex {i}: {a:?} ≠ {b:?}"
                        );
                    }
                }
            }
            // The whole decoder, from bytes.
            let set = decompress(&write(&q, &topo), None).expect("decode");
            for (t, g) in set.geometries().iter().enumerate() {
                let want = reference_frame(&q, usize::MAX, t);
                assert!(
                    g.values()
                        .iter()
                        .zip(&want)
                        .all(|(a, b)| (0..3).all(|c| a[c].to_bits() == b[c].to_bits())),
                    "{layout:?} normalized {normalized}: decompressed frame {t} differs"
                );
            }
        }
    }
}
