//! `render` against independent sources: the silhouette of convex shapes from a
//! projection computed here with nalgebra's look-at, the z-buffer on two stacked
//! triangles, the strip's layout, determinism, bad input, and the sign map against exact
//! rational arithmetic.

mod common;

use nalgebra::{Isometry3, Point3 as NPoint, Vector3};
use rug::Rational;
use shapespace::kernel::Point3;
use shapespace::mesh::{io, Mesh, MeshError, Topology, VertexData};
use shapespace::render::camera::{UP, VIEW_FROM};
use shapespace::render::signmap::{grid_point, naive_orient2d, predicate_map, LINE};
use shapespace::render::{fit_camera, mesh_png, render, strip, strip_png, Image, RenderError, RenderOptions};

fn asset(name: &str) -> Mesh {
    io::load(common::repo_root().join("tests/assets").join(name)).expect("asset")
}

fn plain(width: u32, height: u32) -> RenderOptions {
    RenderOptions {
        width,
        height,
        supersample: 1,
        outline: false,
        labels: false,
        ..RenderOptions::default()
    }
}

/// Convex hull (counterclockwise, y up) by the monotone chain.
fn hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    let cross =
        |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut h: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h.pop();
    }
    h
}

/// Signed distance of q from the convex polygon's boundary (positive inside).
fn inside_by(poly: &[[f64; 2]], q: [f64; 2]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            (dx * (q[1] - a[1]) - dy * (q[0] - a[0])) / dx.hypot(dy)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn convex_shapes_have_their_projected_silhouette() {
    for name in ["tetrahedron.off", "cube_tri.off", "octahedron.off"] {
        let m = asset(name);
        let options = plain(120, 90);
        let camera = fit_camera(std::slice::from_ref(&m.positions), &options).expect("camera");
        let image = render(&m.topology, &m.positions, &camera, &options).expect("render");
        // Our own view transform: eye on the VIEW_FROM side of the box centre.
        let c = camera.centre;
        let eye = NPoint::new(c[0] + VIEW_FROM[0], c[1] + VIEW_FROM[1], c[2] + VIEW_FROM[2]);
        let view = Isometry3::look_at_rh(
            &eye,
            &NPoint::new(c[0], c[1], c[2]),
            &Vector3::new(UP[0], UP[1], UP[2]),
        );
        let pixel = |p: Point3| {
            let v = view.transform_point(&NPoint::new(p[0], p[1], p[2]));
            // y up here, for the hull's orientation; image rows run down.
            [60.0 + camera.scale * v.x, camera.scale * v.y]
        };
        let projected: Vec<[f64; 2]> = m.positions.values().iter().map(|&p| pixel(p)).collect();
        // The fit: every vertex within the margin, and the box touches it on one side.
        for p in &projected {
            assert!(p[0] >= 6.0 - 1e-9 && p[0] <= 114.0 + 1e-9, "{name}: {p:?}");
            assert!(p[1].abs() <= 40.5 + 1e-9, "{name}: {p:?}");
        }
        let poly = hull(projected);
        let (mut inside, mut outside) = (0, 0);
        for y in 0..90u32 {
            for x in 0..120u32 {
                let q = [x as f64 + 0.5, 45.0 - (y as f64 + 0.5)];
                let d = inside_by(&poly, q);
                let px = image.get(x, y).expect("pixel");
                if d > 1.0 {
                    assert_ne!(px, options.background, "{name}: ({x}, {y}) inside by {d}");
                    inside += 1;
                } else if d < -1.0 {
                    assert_eq!(px, options.background, "{name}: ({x}, {y}) outside by {}", -d);
                    outside += 1;
                }
            }
        }
        assert!(inside > 1000 && outside > 1000, "{name}: {inside} / {outside}");
    }
}

/// Two triangles facing the viewer: a small one near (front side towards the viewer),
/// a big one far behind it (wound the other way, so its back faces the viewer).
fn stacked(near_first: bool) -> (Topology, VertexData<Point3>) {
    let camera = view_basis();
    let (r, u, f) = (camera.right, camera.up, camera.forward);
    let at = |x: f64, y: f64, z: f64| [0, 1, 2].map(|i| x * r[i] + y * u[i] + z * f[i]);
    let near = [at(-1.0, -1.0, -1.0), at(1.0, -1.0, -1.0), at(0.0, 1.0, -1.0)];
    let far = [at(-3.0, -3.0, 1.0), at(0.0, 3.0, 1.0), at(3.0, -3.0, 1.0)];
    let (first, second) = if near_first { (near, far) } else { (far, near) };
    let positions = VertexData::from_vec(first.into_iter().chain(second).collect());
    let topology = Topology::from_triangles(6, &[[0, 1, 2], [3, 4, 5]]).expect("two triangles");
    (topology, positions)
}

/// Any camera: its basis depends only on the fixed view.
fn view_basis() -> shapespace::render::Camera {
    fit_camera(&[VertexData::from_vec(vec![[0.0; 3], [1.0; 3]])], &plain(10, 10)).expect("camera")
}

#[test]
fn the_near_triangle_occludes_the_far_one() {
    let options = plain(60, 60);
    let mut images = Vec::new();
    for near_first in [true, false] {
        let (t, p) = stacked(near_first);
        let camera = fit_camera(std::slice::from_ref(&p), &options).expect("camera");
        images.push(render(&t, &p, &camera, &options).expect("render"));
    }
    assert_eq!(images[0], images[1], "the drawing order does not matter");
    let image = &images[0];
    let (t, p) = stacked(true);
    let _ = t;
    let camera = fit_camera(std::slice::from_ref(&p), &options).expect("camera");
    let b = view_basis();
    let at = |x: f64, y: f64, z: f64| {
        let w = [0, 1, 2].map(|i| x * b.right[i] + y * b.up[i] + z * b.forward[i]);
        let [px, py, _] = camera.project(w);
        image.get(px as u32, py as u32).expect("pixel")
    };
    // Where both overlap, the near triangle's front (blue-grey) is seen; below it, only
    // the far triangle's back (orange).
    let centre = at(0.0, 0.0, 0.0);
    assert!(centre[2] > centre[0], "front colour expected, got {centre:?}");
    let low = at(0.0, -2.5, 1.0);
    assert!(low[0] > low[2], "back colour expected, got {low:?}");
}

#[test]
fn back_faces_show_an_inward_mesh() {
    let m = asset("tetrahedron.off");
    let inward = Mesh {
        topology: m.topology.reversed_components(&[true]),
        positions: m.positions.clone(),
    };
    let options = plain(50, 50);
    for (mesh, front) in [(&m, true), (&inward, false)] {
        let camera = fit_camera(std::slice::from_ref(&mesh.positions), &options).expect("camera");
        let image = render(&mesh.topology, &mesh.positions, &camera, &options).expect("render");
        let hist = image.pixels.iter().filter(|p| **p != options.background);
        let (blue, orange) = hist.fold(
            (0, 0),
            |(b, o), p| if p[2] > p[0] { (b + 1, o) } else { (b, o + 1) },
        );
        assert!(
            if front {
                blue > 0 && orange == 0
            } else {
                orange > 0 && blue == 0
            },
            "{blue} {orange}"
        );
    }
}

fn decode(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("open"));
    let mut reader = png::Decoder::new(file).read_info().expect("png");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("frame");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn strip_layout_one_camera_and_determinism() {
    let m = asset("octahedron.off");
    let grown = m.positions.map(|p| p.map(|x| 1.5 * x));
    let frames = vec![m.positions.clone(), grown, m.positions.clone()];
    let dir = tempfile::tempdir().expect("dir");
    let options = RenderOptions {
        width: 40,
        height: 30,
        ..RenderOptions::default()
    };
    let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
    strip_png(&a, &m.topology, &frames, &options).expect("strip");
    strip_png(&b, &m.topology, &frames, &options).expect("strip");
    let (w, h, bytes) = decode(&a);
    assert_eq!((w, h), (3 * 40, 30));
    assert_eq!(
        std::fs::read(&a).expect("a"),
        std::fs::read(&b).expect("b"),
        "deterministic"
    );
    assert_eq!(bytes.len(), 3 * 40 * 30 * 3);
    // One camera: without labels, equal frames draw equal pictures, and the grown one
    // covers more pixels.
    let unlabelled = RenderOptions {
        labels: false,
        ..options.clone()
    };
    let image = strip(&m.topology, &frames, &unlabelled).expect("strip");
    let frame = |k: u32| -> Vec<[u8; 3]> {
        (0..30)
            .flat_map(|y| (0..40).map(move |x| (x, y)))
            .map(|(x, y)| image.get(40 * k + x, y).expect("px"))
            .collect()
    };
    assert_eq!(frame(0), frame(2));
    let covered = |f: &[[u8; 3]]| f.iter().filter(|&&p| p != options.background).count();
    assert!(covered(&frame(1)) > covered(&frame(0)));
    // Labels change only pixels of the labelled image.
    let labelled = strip(&m.topology, &frames, &options).expect("strip");
    assert_ne!(labelled, image);
    // mesh_png writes one frame.
    let c = dir.path().join("c.png");
    mesh_png(&c, &m.topology, &m.positions, &options).expect("png");
    assert_eq!(decode(&c).0, 40);
}

#[test]
fn degenerate_and_bad_input() {
    let m = asset("tetrahedron.off");
    let options = RenderOptions {
        width: 32,
        height: 32,
        ..RenderOptions::default()
    };
    // All points equal: nothing has area, the image is background.
    let same = VertexData::from_vec(vec![[1.0, 2.0, 3.0]; m.topology.vertex_count()]);
    let image = strip(
        &m.topology,
        &[same],
        &RenderOptions {
            labels: false,
            ..options.clone()
        },
    )
    .expect("render");
    assert!(image.pixels.iter().all(|&p| p == options.background));
    // A flat tetrahedron (all corners in z = 0): zero-volume, faces seen edge-on or flat.
    let flat = m.positions.map(|p| [p[0], p[1], 0.0]);
    strip(&m.topology, &[flat], &options).expect("flat renders");
    // Huge and tiny coordinates give the same picture as unit ones.
    let unit = strip(&m.topology, std::slice::from_ref(&m.positions), &options).expect("unit");
    for s in [0.5f64.powi(1000), 2f64.powi(1000)] {
        let scaled = m.positions.map(|p| p.map(|x| x * s));
        assert_eq!(
            strip(&m.topology, &[scaled], &options).expect("scaled"),
            unit,
            "scale {s}"
        );
    }
    // NaN: a typed error, and no file.
    let dir = tempfile::tempdir().expect("dir");
    let target = dir.path().join("x.png");
    let mut nan = m.positions.clone();
    nan.values_mut()[1][2] = f64::NAN;
    let err = mesh_png(&target, &m.topology, &nan, &options).expect_err("NaN");
    assert!(
        matches!(err, RenderError::Mesh(MeshError::NonFiniteCoordinate { .. })),
        "{err:?}"
    );
    assert!(!target.exists());
    assert!(
        std::fs::read_dir(dir.path()).expect("dir").next().is_none(),
        "no temporary file left"
    );
    assert!(matches!(
        strip(&m.topology, &[], &options),
        Err(RenderError::NoFrames)
    ));
    let wrong = VertexData::from_vec(vec![[0.0; 3]; 3]);
    assert!(matches!(
        strip(&m.topology, &[wrong], &options),
        Err(RenderError::Mesh(MeshError::VertexCountMismatch { .. }))
    ));
    for bad in [
        RenderOptions {
            width: 0,
            ..options.clone()
        },
        RenderOptions {
            supersample: 9,
            ..options.clone()
        },
    ] {
        assert!(matches!(
            strip(&m.topology, std::slice::from_ref(&m.positions), &bad),
            Err(RenderError::BadSize { .. })
        ));
    }
    // A missing directory: a write error, nothing created.
    let err = mesh_png(
        dir.path().join("no/such/dir.png"),
        &m.topology,
        &m.positions,
        &options,
    )
    .expect_err("dir");
    assert!(matches!(err, RenderError::Write(_)), "{err:?}");
    let _ = Image::filled(1, 1, [0; 3]);
}

#[test]
fn sign_map_exact_half_agrees_with_rationals() {
    let size = 64;
    let (image, wrong) = predicate_map(size);
    assert_eq!((image.width, image.height), (2 * size + 8, size));
    assert!(wrong > 0, "the naive predicate errs near the degeneracy");
    let exact_sign = |p: [f64; 2]| {
        let r = |x: f64| Rational::from_f64(x).expect("finite");
        let (q, s) = (LINE[0], LINE[1]);
        let det = (r(q[0]) - r(p[0])) * (r(s[1]) - r(p[1])) - (r(q[1]) - r(p[1])) * (r(s[0]) - r(p[0]));
        det.cmp0()
    };
    let mut naive_wrong = 0;
    for j in 0..size {
        for i in 0..size {
            let p = grid_point(i, j, size);
            let want = exact_sign(p);
            let colour = image.get(size + 8 + i, j).expect("px");
            let expected = match want {
                std::cmp::Ordering::Greater => [66, 110, 230],
                std::cmp::Ordering::Equal => [250, 220, 60],
                std::cmp::Ordering::Less => [220, 60, 50],
            };
            assert_eq!(colour, expected, "({i}, {j})");
            naive_wrong += usize::from(naive_orient2d(p, LINE[0], LINE[1]) as i32 != want as i32);
        }
    }
    assert_eq!(naive_wrong, wrong);
}
