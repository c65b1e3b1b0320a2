//! Glyphs: tables, examples, maps (affine and radial basis), sheets and scenes.

mod common;

use shapespace::gen::{sphere, GenOptions};
use shapespace::glyph::{self, Examples, GlyphError, Kernel, Map, Normalization, SheetOptions, Table};
use shapespace::mesh::ShapeSet;

/// A deterministic n × d table whose values are spread irregularly (no three rows on a
/// line, no coincident rows): a low-discrepancy sequence scaled per column.
fn table(n: usize, d: usize) -> Table {
    let labels = (0..n).map(|i| format!("row{i}")).collect();
    let columns = (0..d).map(|c| format!("c{c}")).collect();
    let primes = [2.0f64, 3.0, 5.0, 7.0, 11.0, 13.0, 17.0, 19.0, 23.0, 29.0, 31.0];
    let mut values = Vec::with_capacity(n * d);
    for i in 0..n {
        for c in 0..d {
            let t = ((i as f64 + 1.0) * primes[c % primes.len()].sqrt()).fract();
            values.push((c as f64 + 1.0) * 10.0 * t + c as f64);
        }
    }
    Table::from_rows(labels, columns, values).expect("valid table")
}

/// Pseudo-random weights in [-1, 2], deterministic.
fn weight(j: usize, b: usize) -> f64 {
    (((j * 7 + b * 13 + 3) as f64 * 0.618_033_988_75).fract()) * 3.0 - 1.0
}

fn examples_of(table: &Table, rows: &[usize], m: usize, f: impl Fn(usize, &[f64]) -> Vec<f64>) -> Examples {
    let pairs = rows
        .iter()
        .map(|&r| (table.labels()[r].clone(), f(r, table.row(r).expect("row"))))
        .collect();
    Examples::new(table, m, pairs).expect("valid examples")
}

#[test]
fn rbf_maps_meet_their_examples() {
    // Both a full-rank case (k ≥ d + 1) and a few-examples-in-many-columns case
    // (k < d + 1: the affine part lives in the examples' hull).
    for (n, d, rows) in [
        (30, 3, vec![0, 4, 9, 13, 17, 22, 28]),
        (32, 11, vec![1, 5, 20, 31]),
        (10, 2, vec![3]),
    ] {
        let t = table(n, d);
        let m = 4;
        let ex = examples_of(&t, &rows, m, |r, _| (0..m).map(|b| weight(r, b)).collect());
        for kernel in [Kernel::ThinPlate, Kernel::Gaussian { width: 1.5 }] {
            for norm in [Normalization::ZScore, Normalization::MinMax, Normalization::None] {
                let map = Map::rbf_with(&t, &ex, kernel, norm).expect("regular system");
                for (&r, y) in ex.rows().iter().zip(ex.weights()) {
                    let w = map.weights(r);
                    for b in 0..m {
                        assert!(
                            (w[b] - y[b]).abs() <= 1e-9 * (1.0 + y[b].abs()),
                            "{kernel:?} {norm:?} d={d}: example {r} base {b}: {} vs {}",
                            w[b],
                            y[b]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn affine_map_reproduces_an_exactly_affine_relation() {
    let (n, d, m) = (40, 3, 4);
    let t = table(n, d);
    // w = A x + b, A and b fixed numbers.
    let a = [
        [0.5, -0.25, 0.125],
        [-1.0, 0.0, 2.0],
        [0.0, 0.75, -0.5],
        [0.3, 0.3, 0.3],
    ];
    let b = [1.0, -2.0, 0.5, 0.0];
    let relation = |x: &[f64]| -> Vec<f64> {
        (0..m)
            .map(|i| b[i] + (0..d).map(|c| a[i][c] * x[c]).sum::<f64>())
            .collect()
    };
    let rows = [2, 7, 11, 19, 30, 35];
    let ex = examples_of(&t, &rows, m, |_, x| relation(x));
    for norm in [Normalization::ZScore, Normalization::MinMax, Normalization::None] {
        let map = Map::affine_with(&t, &ex, norm).expect("affine map");
        assert_eq!(map.hull_dimension(), d);
        for r in 0..n {
            let want = relation(t.row(r).expect("row"));
            let got = map.weights(r);
            for i in 0..m {
                assert!(
                    (got[i] - want[i]).abs() <= 1e-9 * (1.0 + want[i].abs()),
                    "{norm:?} row {r} weight {i}: {} vs {}",
                    got[i],
                    want[i]
                );
            }
        }
        // A new point, given raw.
        let x = [3.0, -4.0, 12.5];
        let got = map.weights_at(&x).expect("three values");
        for (g, w) in got.iter().zip(relation(&x)) {
            assert!((g - w).abs() <= 1e-9 * (1.0 + w.abs()));
        }
    }
}

#[test]
fn affine_map_with_two_examples_projects_onto_their_line() {
    // Minimum norm: w(x) = ȳ + (y₂ − y₁) · ((x − x̄)·(x₂ − x₁)) / ‖x₂ − x₁‖² (raw units).
    let t = table(12, 3);
    let ex = examples_of(&t, &[2, 9], 2, |r, _| {
        if r == 2 {
            vec![1.0, 0.0]
        } else {
            vec![0.0, 1.0]
        }
    });
    let map = Map::affine_with(&t, &ex, Normalization::None).expect("affine map");
    assert_eq!(map.hull_dimension(), 1);
    let (x1, x2) = (t.row(2).expect("row"), t.row(9).expect("row"));
    let dx: Vec<f64> = (0..3).map(|c| x2[c] - x1[c]).collect();
    let dd: f64 = dx.iter().map(|v| v * v).sum();
    for r in 0..t.row_count() {
        let x = t.row(r).expect("row");
        let s: f64 = (0..3)
            .map(|c| (x[c] - 0.5 * (x1[c] + x2[c])) * dx[c])
            .sum::<f64>()
            / dd;
        let want = [0.5 - s, 0.5 + s];
        let got = map.weights(r);
        assert!(
            (got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12,
            "row {r}"
        );
    }
    // One example: the constant map.
    let one = examples_of(&t, &[4], 2, |_, _| vec![0.25, 0.75]);
    let map = Map::affine(&t, &one).expect("constant map");
    assert_eq!(map.hull_dimension(), 0);
    for r in 0..t.row_count() {
        assert_eq!(map.weights(r), vec![0.25, 0.75]);
    }
}

fn read(csv: &str) -> Result<Table, GlyphError> {
    Table::from_reader(csv.as_bytes())
}

#[test]
fn a_table_reads_labels_and_numeric_columns() {
    let t = read("id,name,x,y,comment\n1,alpha,1.5,2,fast\n2,beta,-3,4e1,slow\n").expect("valid");
    assert_eq!(t.label_column(), Some("name"));
    assert_eq!(t.columns(), ["id", "x", "y"]);
    assert_eq!(t.ignored_columns(), ["comment"]);
    assert_eq!(t.labels(), ["alpha", "beta"]);
    assert_eq!(t.row(1), Some(&[2.0, -3.0, 40.0][..]));
    // No text column: rows are numbered.
    let t = read("x,y\n1,2\n3,4\n").expect("valid");
    assert_eq!(t.labels(), ["1", "2"]);
    assert_eq!(t.label_column(), None);
}

#[test]
fn csv_errors_name_line_and_column() {
    let header = "name,mpg,hp\n";
    type Check = fn(&GlyphError) -> bool;
    let cases: [(&str, Check); 5] = [
        (
            "a,1,2\nb,,3\nc,4,5\n",
            |e| matches!(e, GlyphError::MissingValue { line: 3, column } if column == "mpg"),
        ),
        (
            "a,1,2\nb,2,3\nc,4,fast\n",
            |e| matches!(e, GlyphError::NotANumber { line: 4, column, value } if column == "hp" && value == "fast"),
        ),
        (
            "a,1,NaN\nb,2,3\n",
            |e| matches!(e, GlyphError::NotFinite { line: 2, column, .. } if column == "hp"),
        ),
        (
            "a,1,2\nb,inf,3\n",
            |e| matches!(e, GlyphError::NotFinite { line: 3, column, .. } if column == "mpg"),
        ),
        ("a,1,2\nb,2\n", |e| {
            matches!(
                e,
                GlyphError::FieldCount {
                    line: 3,
                    found: 2,
                    expected: 3
                }
            )
        }),
    ];
    for (body, check) in cases {
        let err = read(&(header.to_string() + body)).expect_err(body);
        assert!(check(&err), "{body:?}: {err:?}");
        let text = err.to_string();
        assert!(text.contains("line "), "{text}");
    }
    let err = read("name,x\na,1\nb,2\na,3\n").expect_err("duplicate");
    assert!(
        matches!(&err, GlyphError::DuplicateLabel { label, first: 2, second: 4 } if label == "a"),
        "{err:?}"
    );
    assert!(matches!(read("name,x\n"), Err(GlyphError::NoRows)));
    assert!(matches!(
        read("name,kind\na,b\n"),
        Err(GlyphError::NoNumericColumns)
    ));
    assert!(matches!(
        read("x,x\n1,2\n"),
        Err(GlyphError::DuplicateColumn { .. })
    ));
    // The message names the cell.
    let err = read("name,mpg,hp\na,1,2\nb,,3\n").expect_err("missing");
    assert_eq!(err.to_string(), "line 3, column 'mpg': missing value");
}

#[test]
fn selecting_columns() {
    let t = read("name,a,b,c\nx,1,2,3\ny,4,5,6\n").expect("valid");
    let s = t.select(&["c", "a"]).expect("known columns");
    assert_eq!(s.columns(), ["c", "a"]);
    assert_eq!(s.row(1), Some(&[6.0, 4.0][..]));
    assert!(matches!(t.select(&["d"]), Err(GlyphError::UnknownColumn { name, .. }) if name == "d"));
    assert!(matches!(t.select(&["name"]), Err(GlyphError::TextColumn { .. })));
}

#[test]
fn example_errors() {
    let t = read("name,x,y\na,0,0\nb,1,0\nc,0,1\n").expect("valid");
    let ex = |s: &str| Examples::from_reader(s.as_bytes(), &t, 2);
    let err = ex("label,w0,w1\na,1,0\nzz,0,1\n").expect_err("unknown label");
    assert!(
        matches!(&err, GlyphError::UnknownLabel { line: 3, label } if label == "zz"),
        "{err:?}"
    );
    assert!(err.to_string().contains("'zz'"));
    let err = ex("label,w0,w1,w2\na,1,0,0\n").expect_err("three weights for two bases");
    assert!(
        matches!(
            err,
            GlyphError::WeightCount {
                line: 1,
                found: 3,
                expected: 2
            }
        ),
        "{err:?}"
    );
    let err = ex("label,w0,w1\na,1,0\nb,1\n").expect_err("short row");
    assert!(
        matches!(
            err,
            GlyphError::WeightCount {
                line: 3,
                found: 1,
                expected: 2
            }
        ),
        "{err:?}"
    );
    let err = ex("label,w0,w1\na,1,x\n").expect_err("bad weight");
    assert!(
        matches!(&err, GlyphError::NotANumber { line: 2, column, .. } if column == "w1"),
        "{err:?}"
    );
    assert!(matches!(ex("label,w0,w1\n"), Err(GlyphError::NoExamples)));
    assert!(matches!(
        ex("label,w0,w1\na,1,0\na,0,1\n"),
        Err(GlyphError::DuplicateExample { line: 3, .. })
    ));
}

#[test]
fn coincident_examples_and_bad_widths_are_refused() {
    let t = read("name,x,y\na,0,0\nb,1,0\nc,1,0\nd,0,1\n").expect("valid");
    let ex = Examples::from_reader("l,w0,w1\na,1,0\nb,0,1\nc,1,1\n".as_bytes(), &t, 2).expect("valid");
    let err = Map::rbf(&t, &ex, Kernel::ThinPlate).expect_err("b and c coincide");
    assert!(
        matches!(&err, GlyphError::CoincidentExamples { first, second } if first == "b" && second == "c")
    );
    // The affine map averages them (least squares).
    let map = Map::affine(&t, &ex).expect("least squares");
    assert!((map.weights(1)[0] - 0.5).abs() < 1e-12);
    let ok = Examples::from_reader("l,w0,w1\na,1,0\nb,0,1\n".as_bytes(), &t, 2).expect("valid");
    for width in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            Map::rbf(&t, &ok, Kernel::Gaussian { width }),
            Err(GlyphError::BadWidth { .. })
        ));
    }
    // Two examples are met by the affine part alone (any width works); with four in the
    // plane a Gaussian so wide that Φ rounds to all ones leaves the radial part
    // undetermined: singular.
    assert!(Map::rbf(&t, &ok, Kernel::Gaussian { width: 1e9 }).is_ok());
    let square = read("name,x,y\na,0,0\nb,1,0\nc,0,1\nd,1,1\n").expect("valid");
    let four =
        Examples::from_reader("l,w0,w1\na,1,0\nb,0,1\nc,1,1\nd,0,0\n".as_bytes(), &square, 2).expect("valid");
    assert!(matches!(
        Map::rbf(&square, &four, Kernel::Gaussian { width: 1e9 }),
        Err(GlyphError::Singular { .. })
    ));
    let map = Map::rbf(&square, &four, Kernel::Gaussian { width: 1.0 }).expect("regular");
    assert!((map.weights(3)[0]).abs() < 1e-12 && (map.weights(2)[1] - 1.0).abs() < 1e-12);
}

/// Four bases on one topology: a sphere, stretched along x, squashed along y, and bumpy.
fn bases(n: usize) -> ShapeSet {
    let s = sphere(n, 7, &GenOptions::default()).expect("sphere");
    let p = s.positions.clone();
    let stretch = p.map(|q| [1.8 * q[0], q[1], q[2]]);
    let squash = p.map(|q| [q[0], 0.4 * q[1], q[2]]);
    let bumpy = p.map(|q| {
        let r = 1.0 + 0.25 * (4.0 * q[0]).sin() * (4.0 * q[2]).cos();
        [r * q[0], r * q[1], r * q[2]]
    });
    ShapeSet::new(
        s.topology,
        vec!["round".into(), "long".into(), "flat".into(), "bumpy".into()],
        vec![p, stretch, squash, bumpy],
    )
    .expect("one topology")
}

#[test]
fn synthesis_is_the_weighted_sum() {
    let shapes = bases(200);
    let w = [0.5, 0.25, -0.5, 0.75];
    let v = glyph::synthesize(&shapes, &w).expect("four weights");
    for i in 0..shapes.vertex_count() {
        for k in 0..3 {
            let want: f64 = (0..4).map(|b| w[b] * shapes.geometries()[b].values()[i][k]).sum();
            assert!((v.values()[i][k] - want).abs() < 1e-12);
        }
    }
    assert!(matches!(
        glyph::synthesize(&shapes, &[1.0]),
        Err(GlyphError::Dimension {
            found: 1,
            expected: 4
        })
    ));
}

#[test]
fn the_sheet_has_a_drawn_cell_per_row() {
    let shapes = bases(300);
    let n = 7;
    let weights: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut w = vec![0.0; 4];
            w[i % 4] = 1.0;
            w[(i + 1) % 4] += 0.1 * i as f64;
            w
        })
        .collect();
    let labels: Vec<String> = (0..n).map(|i| format!("item {i}")).collect();
    let mut options = SheetOptions::default();
    options.render.width = 64;
    options.render.height = 48;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("sheet.png");
    glyph::write_sheet(&path, &shapes, &weights, &labels, &options).expect("sheet");
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&path).expect("written"),
    ));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("decodes");
    // 7 glyphs: a 3 × 3 grid; cells 64 wide, 48 + 12 (label strip) high.
    let (cw, ch) = (64usize, 48 + 12);
    assert_eq!((info.width, info.height), (3 * 64, 3 * 60));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let px = |x: usize, y: usize| {
        let i = 3 * (y * info.width as usize + x);
        [buf[i], buf[i + 1], buf[i + 2]]
    };
    let background = options.render.background;
    for cell in 0..9 {
        let (x0, y0) = ((cell % 3) * cw, (cell / 3) * ch);
        let drawn = |ys: std::ops::Range<usize>| {
            ys.flat_map(|y| (x0..x0 + cw).map(move |x| (x, y)))
                .filter(|&(x, y)| px(x, y) != background)
                .count()
        };
        let glyph = drawn(y0..y0 + 48);
        let label = drawn(y0 + 48..y0 + ch);
        if cell < n {
            assert!(glyph > 100, "cell {cell}: {glyph} glyph pixels");
            assert!(label > 10, "cell {cell}: {label} label pixels");
        } else {
            assert_eq!(glyph + label, 0, "empty cell {cell}");
        }
    }
    // The "long" glyph (cell 1) is wider than the "flat" one (cell 2) is tall: one camera.
    let extent = |cell: usize, horizontal: bool| {
        let (x0, y0) = ((cell % 3) * cw, (cell / 3) * ch);
        let hits: Vec<usize> = (y0..y0 + 48)
            .flat_map(|y| (x0..x0 + cw).map(move |x| (x, y)))
            .filter(|&(x, y)| px(x, y) != background)
            .map(|(x, y)| if horizontal { x } else { y })
            .collect();
        hits.iter().max().expect("drawn") - hits.iter().min().expect("drawn")
    };
    assert!(
        extent(1, true) > extent(0, true),
        "stretched glyph wider than the round one"
    );
    assert!(
        extent(2, false) < extent(0, false),
        "squashed glyph lower than the round one"
    );
}

#[test]
fn the_scene_has_a_node_per_row() {
    let shapes = bases(150);
    let weights: Vec<Vec<f64>> = vec![
        vec![1.0, 0.0, 0.0, 0.0],
        vec![0.2, 0.3, 0.5, 0.0],
        vec![0.0, 0.0, 0.0, 1.5], // sums to 1.5: needs the scale target
        vec![-0.5, 1.0, 0.25, 0.25],
        vec![0.0, 1.0, 0.0, 0.0],
    ];
    let labels: Vec<String> = ["Mazda RX4", "b", "c", "d", "e"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let dir = tempfile::tempdir().expect("temp dir");
    let glb = dir.path().join("scene.glb");
    let gltf_path = dir.path().join("scene.gltf");
    glyph::write_scene(&glb, &shapes, &weights, &labels, 0).expect("scene");
    glyph::write_scene(&gltf_path, &shapes, &weights, &labels, 0).expect("scene");
    let bytes = std::fs::read(&glb).expect("written");
    let g = gltf::Gltf::from_slice(&bytes).expect("the gltf crate parses the file");
    let blob = g.blob.clone().expect("a GLB has a BIN chunk");
    let nodes: Vec<_> = g.nodes().collect();
    assert_eq!(nodes.len(), labels.len());
    assert_eq!(g.scenes().next().expect("a scene").nodes().count(), labels.len());
    let mesh = g.meshes().next().expect("one mesh");
    assert_eq!(g.meshes().count(), 1, "the bases are stored once");
    let prim = mesh.primitives().next().expect("one primitive");
    let reader = prim.reader(|b| (b.index() == 0).then_some(blob.as_slice()));
    let base: Vec<[f32; 3]> = reader.read_positions().expect("positions").collect();
    let targets: Vec<Vec<[f32; 3]>> = reader
        .read_morph_targets()
        .map(|(p, _, _)| p.expect("position displacements").collect())
        .collect();
    assert_eq!(targets.len(), 4);
    for (node, (label, w)) in nodes.iter().zip(labels.iter().zip(&weights)) {
        assert_eq!(node.name(), Some(label.as_str()));
        assert!(node.mesh().is_some());
        let u = node.weights().expect("per-node weights");
        // Shown shape: base + Σ u_k target_k, against Σ wᵢVᵢ computed here.
        for i in (0..base.len()).step_by(7) {
            for k in 0..3 {
                let shown: f64 =
                    base[i][k] as f64 + (0..4).map(|t| u[t] as f64 * targets[t][i][k] as f64).sum::<f64>();
                let want: f64 = (0..4).map(|b| w[b] * shapes.geometries()[b].values()[i][k]).sum();
                assert!(
                    (shown - want).abs() < 1e-5,
                    "{label} vertex {i} axis {k}: {shown} vs {want}"
                );
            }
        }
    }
    if let Some((report, clean)) = common::khronos_validate(&[glb, gltf_path]) {
        println!("{report}");
        assert!(clean, "the validator found errors or warnings:\n{report}");
    }
}
