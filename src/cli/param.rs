//! `shapespace param --domain disk|sphere [--method …] [--axis x|y|z|a,b,c] [--spacing uniform|chord] MESH -o EMB.off [--stats]`:
//! embed a mesh on the unit disk or the unit sphere.
//!
//! The output has the mesh's faces and, per vertex, `(u, v, 0)` (disk) or a direction
//! (sphere). `--stats` prints one JSON line to stdout: `seconds` (whole command: read,
//! embed, check, write) and its parts `read_seconds`, `build_seconds` (topology; for the
//! disk the fill-reducing ordering is computed on another thread meanwhile and during the
//! assembly), `embed_seconds`, `write_seconds`; `factorization` (disk: which solver ran, see
//! [`crate::param::solve::Factorization`]); `flipped` (faces not positively oriented,
//! exact); `area_distortion` (the ratio `r_f`), `area_log_distortion` (`|ln r_f|`, the
//! symmetric measure: 0 = area preserving) and `angle_distortion` as `{min, mean, max}`
//! (see [`crate::param::distortion`]), `area_log_rms` (RMS of `ln r_f`) and `stretch_l2`
//! (the normalized L² stretch, 1 = isometric up to scale), computed while the output is
//! written; for `relax` the sweeps run, for `simplify` its report (collapses, insertions
//! that needed their neighbours relaxed), for `axis` the axis used.
//!
//! A mesh that is not star-shaped (around a kernel point for `star`, around the axis for
//! `axis`) is a well-formed input whose answer is no: exit 1, naming what the embedding
//! could not see from inside.

use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Instant;

use crate::cli::progress::Bar;
use crate::cli::{warn_dropped, CliError, ReadArgs};
use crate::kernel::Point3;
use crate::mesh::io::{
    save_in_input_numbering, save_positions, write::extension, write_off_with_faces, LoadError, OffFaces,
    Soup,
};
use crate::mesh::Mesh;
use crate::param::distortion::{disk_distortion, Distortion, Summary};
use crate::param::sphere::{
    embed_sphere, SimplifyReport, SphereError, SphereMap, SphereMethod, SphereOptions,
};
use crate::param::{
    parameterize_disk_triangles, DiskFromTriangles, DiskOptions, FlipPolicy, ParamError, PipelineError,
    Spacing, Weights,
};

/// Parameter domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Domain {
    /// The unit disk (meshes with one boundary loop).
    Disk,
    /// The unit sphere (closed genus-0 meshes).
    Sphere,
}

/// Embedding method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Disk: uniform weights (Tutte's barycentric embedding).
    Tutte,
    /// Disk: Floater's mean value weights.
    MeanValue,
    /// Disk: cotangent (harmonic) weights; may fold with obtuse angles.
    Cotan,
    /// Sphere: central projection from a kernel point.
    Star,
    /// Sphere: vertex star removed, Tutte disk, inverse stereographic map.
    Stereo,
    /// Sphere: stereo, then guarded relaxation.
    Relax,
    /// Sphere: cylindrical projection around an axis (see `--axis`).
    Axis,
    /// Sphere: edge collapses to a tetrahedron, vertices inserted back into their stars.
    Simplify,
}

/// Boundary spacing on the circle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SpacingArg {
    /// Equal angles.
    Uniform,
    /// Angles proportional to 3-D edge lengths.
    Chord,
}

/// What to do when cotangent weights fold triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OnFlip {
    /// Fail (exit 1) naming the folded faces.
    Error,
    /// Recompute with mean value weights.
    Fallback,
    /// Write the folded result anyway.
    Keep,
}

/// Arguments of `shapespace param`.
#[derive(Debug, clap::Args)]
pub struct ParamArgs {
    /// Parameter domain.
    #[arg(long, value_enum)]
    pub domain: Domain,
    /// Method (default: tutte for the disk, stereo for the sphere).
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// Boundary spacing (disk only).
    #[arg(long, value_enum, default_value = "chord")]
    pub spacing: SpacingArg,
    /// Policy for folded triangles (disk only).
    #[arg(long, value_enum, default_value = "error")]
    pub on_flip: OnFlip,
    /// Axis of `--method axis`: x, y, z or a direction `a,b,c` (default: the principal
    /// axis of the vertices).
    #[arg(long)]
    pub axis: Option<String>,
    /// Input mesh (.off, .obj, .ply).
    pub mesh: PathBuf,
    /// Output embedding (`.off`, `.obj` or `.ply` by extension; also `.gltf`/`.glb` when no
    /// vertex was dropped).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print one JSON line of statistics.
    #[arg(long = "json", visible_alias = "stats")]
    pub stats: bool,
    /// How the mesh is read. Vertices no face uses are dropped with a warning and written
    /// at the origin, so that vertex `i` of the output is vertex `i` of the input.
    #[command(flatten)]
    pub read: ReadArgs,
}

#[derive(serde::Serialize)]
struct Stats {
    domain: &'static str,
    method: &'static str,
    vertices: usize,
    faces: usize,
    seconds: f64,
    read_seconds: f64,
    build_seconds: f64,
    embed_seconds: f64,
    write_seconds: f64,
    factorization: Option<&'static str>,
    flipped: usize,
    area_distortion: Summary,
    area_log_distortion: Summary,
    angle_distortion: Summary,
    area_log_rms: f64,
    stretch_l2: f64,
    relax_sweeps: Option<usize>,
    simplify: Option<SimplifyReport>,
    axis: Option<Point3>,
}

/// The distortion figures of `--stats`.
struct Figures {
    area: Summary,
    area_log: Summary,
    angle: Summary,
    area_log_rms: f64,
    stretch: f64,
}

impl Figures {
    fn of(d: &Distortion) -> Figures {
        Figures {
            area: d.area_summary,
            area_log: d.area_log,
            angle: d.angle_summary,
            area_log_rms: d.area_log_rms,
            stretch: d.stretch,
        }
    }

    fn none() -> Figures {
        Figures {
            area: Summary::of([]),
            area_log: Summary::of([]),
            angle: Summary::of([]),
            area_log_rms: f64::NAN,
            stretch: f64::NAN,
        }
    }
}

/// Parses `--axis`: `x`, `y`, `z` or three comma-separated finite numbers, not all zero.
///
/// # Errors
/// A one-line message naming the text.
pub fn parse_axis(text: &str) -> Result<Point3, String> {
    let axis = match text.trim() {
        "x" | "X" => [1.0, 0.0, 0.0],
        "y" | "Y" => [0.0, 1.0, 0.0],
        "z" | "Z" => [0.0, 0.0, 1.0],
        other => {
            let parts: Vec<&str> = other.split(',').map(str::trim).collect();
            let numbers: Vec<f64> = parts.iter().filter_map(|p| p.parse::<f64>().ok()).collect();
            match numbers[..] {
                [a, b, c] if parts.len() == 3 => [a, b, c],
                _ => {
                    return Err(format!(
                        "--axis {text:?}: expected x, y, z or three numbers a,b,c"
                    ))
                }
            }
        }
    };
    if axis.iter().all(|x| x.is_finite()) && axis.iter().any(|&x| x != 0.0) {
        Ok(axis)
    } else {
        Err(format!("--axis {text:?}: the axis must be finite and non-zero"))
    }
}

/// The disk options of the arguments.
///
/// # Errors
/// [`CliError::input`] for a sphere method.
fn disk_options(args: &ParamArgs) -> Result<DiskOptions, CliError> {
    let weights = match args.method.unwrap_or(Method::Tutte) {
        Method::Tutte => Weights::Uniform,
        Method::MeanValue => Weights::MeanValue,
        Method::Cotan => Weights::Cotangent,
        other => {
            return Err(CliError::input(format!(
                "method {other:?} is a sphere method; the disk takes tutte, mean-value or cotan"
            )))
        }
    };
    Ok(DiskOptions {
        weights,
        spacing: match args.spacing {
            SpacingArg::Uniform => Spacing::Uniform,
            SpacingArg::Chord => Spacing::Chord,
        },
        on_flip: match args.on_flip {
            OnFlip::Error => FlipPolicy::Error,
            OnFlip::Fallback => FlipPolicy::FallBackToMeanValue,
            OnFlip::Keep => FlipPolicy::Keep,
        },
    })
}

/// Runs `shapespace param`.
///
/// # Errors
/// [`CliError::input`] (exit 2) for unreadable input, wrong topology (naming χ and the
/// boundary count), a method that does not fit the domain, or an unwritable output;
/// [`CliError::negative`] (exit 1) when the result is not an embedding and the policy says
/// to fail.
pub fn run(args: &ParamArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let axis = args
        .axis
        .as_deref()
        .map(parse_axis)
        .transpose()
        .map_err(CliError::input)?;
    if axis.is_some() && args.method != Some(Method::Axis) {
        return Err(CliError::input("--axis is for --method axis"));
    }
    let (mut soup, _) = args.read.read_soup(&args.mesh)?;
    // Unreferenced vertices would make the mesh not a manifold: drop them, and write the
    // output in the input's numbering.
    let remap = soup.drop_unreferenced_vertices();
    if let Some(remap) = &remap {
        warn_dropped(&args.mesh, remap);
    }
    let Soup { positions, triangles } = soup;
    let read_seconds = t0.elapsed().as_secs_f64();
    let mesh_error = |source| {
        CliError::input(LoadError::Mesh {
            path: args.mesh.clone(),
            source,
        })
    };
    let fail = |e: &dyn std::fmt::Display| CliError::input(format!("{}: {e}", args.mesh.display()));
    // The output's face section, when it was formatted while the disk's solver waited.
    let faces_early: OnceLock<OffFaces> = OnceLock::new();
    let (
        mesh,
        out,
        method,
        flipped,
        factorization,
        distortion,
        build_seconds,
        embed_seconds,
        relax_sweeps,
        map,
    ) = match args.domain {
        Domain::Disk => {
            let opts = disk_options(args)?;
            let done = parameterize_disk_triangles(positions, &triangles, &opts, |topology| {
                if extension(&args.output) == "off" {
                    faces_early.get_or_init(|| OffFaces::on_this_thread(topology));
                }
            })
            .map_err(|e| match e {
                PipelineError::Mesh(source) => mesh_error(source),
                PipelineError::Param(e @ ParamError::Flipped { .. }) => {
                    CliError::negative(format!("{}: {e}", args.mesh.display()))
                }
                PipelineError::Param(e) => fail(&e),
            })?;
            let DiskFromTriangles {
                mesh,
                param,
                build_seconds,
                embed_seconds,
            } = done;
            let out = param.uv.map(|p| [p[0], p[1], 0.0]);
            let uv = param.uv;
            let distortion: Box<dyn FnOnce(&Mesh) -> Figures + Send> =
                Box::new(move |mesh: &Mesh| Figures::of(&disk_distortion(mesh, &uv)));
            (
                mesh,
                out,
                param.weights_used.name(),
                param.flipped.len(),
                Some(param.factorization.name()),
                distortion,
                build_seconds,
                embed_seconds,
                None,
                None,
            )
        }
        Domain::Sphere => {
            let method = match args.method.unwrap_or(Method::Stereo) {
                    Method::Star => SphereMethod::Star,
                    Method::Stereo => SphereMethod::Stereo,
                    Method::Relax => SphereMethod::Relax,
                    Method::Axis => SphereMethod::Axis,
                    Method::Simplify => SphereMethod::Simplify,
                    other => {
                        return Err(CliError::input(format!(
                            "method {other:?} is a disk method; the sphere takes star, stereo, relax, axis or simplify"
                        )))
                    }
                };
            let t = Instant::now();
            let mesh = Mesh::from_triangles(positions, &triangles).map_err(mesh_error)?;
            let build_seconds = t.elapsed().as_secs_f64();
            let bar = Bar::new("relax", "sweeps");
            let mut progress = |done: usize, total: usize| bar.set(done, total);
            let t = Instant::now();
            let opts = SphereOptions {
                axis,
                ..SphereOptions::default()
            };
            let emb = embed_sphere(&mesh, method, &opts, &mut progress).map_err(|e| match e {
                SphereError::NotStarShaped { .. } | SphereError::NotStarShapedAroundAxis { .. } => {
                    CliError::negative(format!("{}: {e}", args.mesh.display()))
                }
                e => fail(&e),
            })?;
            bar.finish();
            let embed_seconds = t.elapsed().as_secs_f64();
            // The embedding is checked: no face is flipped.
            let flipped = 0;
            let figures = Figures::of(&emb.distortion);
            let distortion: Box<dyn FnOnce(&Mesh) -> Figures + Send> = Box::new(move |_: &Mesh| figures);
            let sweeps = emb.relax.map(|r| r.iterations);
            let out: crate::mesh::VertexData<Point3> = emb.embedding.into_mesh().positions;
            (
                mesh,
                out,
                method.name(),
                flipped,
                None,
                distortion,
                build_seconds,
                embed_seconds,
                sweeps,
                Some(emb.map),
            )
        }
    };
    // Measure the distortion (only for --stats) while the output is written.
    let t = Instant::now();
    let (written, figures) = rayon::join(
        || match (&remap, faces_early.get()) {
            (Some(remap), _) => {
                let input = remap.to_input_numbering(out.values(), [0.0; 3]);
                save_in_input_numbering(&args.output, &mesh.topology, &input, remap)
            }
            (None, Some(faces)) => write_off_with_faces(&args.output, faces, &out),
            (None, None) => save_positions(&args.output, &mesh.topology, &out),
        },
        || {
            if args.stats {
                distortion(&mesh)
            } else {
                Figures::none()
            }
        },
    );
    written.map_err(CliError::input)?;
    let write_seconds = t.elapsed().as_secs_f64();
    if args.stats {
        let stats = Stats {
            domain: match args.domain {
                Domain::Disk => "disk",
                Domain::Sphere => "sphere",
            },
            method,
            vertices: mesh.topology.vertex_count(),
            faces: mesh.topology.face_count(),
            seconds: t0.elapsed().as_secs_f64(),
            read_seconds,
            build_seconds,
            embed_seconds,
            write_seconds,
            factorization,
            flipped,
            area_distortion: figures.area,
            area_log_distortion: figures.area_log,
            angle_distortion: figures.angle,
            area_log_rms: figures.area_log_rms,
            stretch_l2: figures.stretch,
            relax_sweeps,
            simplify: match map {
                Some(SphereMap::Simplified { report }) => Some(report),
                _ => None,
            },
            axis: match map {
                Some(SphereMap::Cylindrical { axis, .. }) => Some(axis),
                _ => None,
            },
        };
        let line = serde_json::to_string(&stats).map_err(CliError::input)?;
        println!("{line}");
    }
    Ok(())
}
