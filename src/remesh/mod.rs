//! Many bases on one topology by recursive refinement of a base domain (thesis §3.7).
//!
//! The overlay of two embeddings ([`crate::overlay`]) gives a common mesh of two shapes;
//! for n shapes, repeated overlays grow the mesh with every input. The alternative here
//! fixes the connectivity first: a base domain on the sphere (the icosahedron) refined by
//! 1-to-4 splits to level ℓ ([`Refinement`]), and every base mesh, embedded on the sphere
//! and aligned to the first, is *sampled* at the refined vertices: exact point location
//! in its embedding ([`Locator`]), then barycentric interpolation of its 3-D positions
//! ([`sample`]). The result is one topology with n geometries, a [`ShapeSet`].
//!
//! The price is resampling: a refined vertex lands anywhere in a base face, so the
//! sampled shape cuts corners wherever the base bends between samples — at sharp edges
//! and where the embedding squeezes much of the surface into little of the sphere. The
//! error falls with the level (`examples/remesh_error.rs` prints it per level).
//!
//! [`refined_shapes`] is the driver: validate, turn inward bases outward, embed each base
//! ([`embed_sphere`]), align bases 1..n to base 0 (given features, or the automatic
//! principal-axes candidates of `crate::align::auto`, as the morph does), sample.

mod error;
mod locate;
mod refinement;
mod sample;

pub use error::RemeshError;
pub use locate::{Located, Locator, Position, WalkStats};
pub use refinement::{Refinement, MAX_LEVEL};
pub use sample::{interpolate, locate_refinement, sample, sample_with};

use std::time::Instant;

use crate::align::{self, AlignOptions, AlignReport, Candidate, FeaturePair, Split};
use crate::embed::SphereEmbedding;
use crate::kernel::Point3;
use crate::mesh::{Mesh, ShapeSet, TopologySummary, VertexData};
use crate::param::sphere::{embed_sphere, RelaxWeights, SphereMethod, SphereOptions};

/// How bases 1..n are made to correspond to base 0.
#[derive(Clone, Debug, PartialEq)]
pub enum Correspondence {
    /// For each base i ≥ 1 (in order), vertex pairs (`a` in base 0, `b` in base i) placed
    /// at the same direction by [`align::align_refining`].
    Features(Vec<Vec<FeaturePair>>),
    /// Principal axes and their extreme vertices ([`align::align_automatic`]).
    Automatic,
}

/// How [`refined_shapes`] embeds and aligns.
#[derive(Clone, Debug)]
pub struct RemeshOptions {
    /// Sphere embedding method for every base. Relaxation by default: the sampling density
    /// on a base is the refinement's (uniform on the sphere) divided by the embedding's
    /// area distortion, and the relaxation evens that out.
    pub method: SphereMethod,
    /// Sphere embedding options. The default relaxation is the stretch-weighted one run
    /// to convergence with over-relaxation 1.6 (up to 300 sweeps): it moves more area
    /// than the morph's default, which is what sampling needs (sampling each shared base
    /// alone at level 6, the error drops from 20.7 / 4.9 / 18.6 / 3.0 % to
    /// 13.2 / 2.7 / 3.6 / 1.4 % for bunny / spot / cheburashka / fandisk); the slivers it
    /// leaves do not matter here.
    pub sphere: SphereOptions,
    /// Feature alignment options.
    pub align: AlignOptions,
    /// Turn an inward-facing base outward (else it is an error): a mirrored embedding
    /// cannot be aligned with an outward one.
    pub fix_inward: bool,
}

impl Default for RemeshOptions {
    fn default() -> Self {
        let mut sphere = SphereOptions::default();
        sphere.relax.max_iterations = 300;
        sphere.relax.distortion_tolerance = 0.0;
        sphere.relax.weights = RelaxWeights::Stretch { over_relaxation: 1.6 };
        RemeshOptions {
            method: SphereMethod::Relax,
            sphere,
            align: AlignOptions::default(),
            fix_inward: true,
        }
    }
}

/// The stages of [`refined_shapes`], for progress reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Checking the bases.
    Validate,
    /// Building the refinement.
    Refine,
    /// Embedding a base on the sphere.
    Embed,
    /// Aligning a base's embedding to base 0's.
    Align,
    /// Locating the refined vertices in a base and interpolating.
    Sample,
}

/// A progress callback: the stage, the base it concerns (0 for stages about all), then
/// work done and total (0, 0 when unknown).
pub type Progress<'a> = &'a mut dyn FnMut(Stage, usize, usize, usize);

/// What happened to one base.
#[derive(Clone, Debug)]
pub struct BaseReport {
    /// The base's name.
    pub name: String,
    /// Turned outward first.
    pub reversed: bool,
    /// The alignment to base 0 (`None` for base 0).
    pub alignment: Option<AlignReport>,
    /// The automatic candidate used (automatic correspondence only).
    pub candidate: Option<Candidate>,
    /// Automatic candidate attempts that failed before it.
    pub candidates_failed: usize,
    /// Edges split by the alignment where a feature was crowded (the base's shape is
    /// unchanged: midpoints).
    pub splits: usize,
    /// Point-location counts of the sampling.
    pub walk: WalkStats,
    /// Seconds embedding, aligning and sampling this base.
    pub seconds: [f64; 3],
}

/// What [`refined_shapes`] did.
#[derive(Clone, Debug)]
pub struct Report {
    /// The refinement level.
    pub level: usize,
    /// Vertices of the common topology.
    pub vertices: usize,
    /// Per base, in order.
    pub bases: Vec<BaseReport>,
    /// Seconds per stage summed over bases, in [`Stage`] order.
    pub seconds: Vec<(Stage, f64)>,
}

/// A base turned outward if it faces inward; whether it was.
fn outward(mesh: &Mesh, index: usize, name: &str) -> Result<(Mesh, bool), RemeshError> {
    mesh.outward().map_err(|source| RemeshError::Facing {
        index,
        name: name.to_string(),
        source,
    })
}

/// Checks one base: a closed genus-0 triangle mesh.
fn check_base(mesh: &Mesh, index: usize, name: &str) -> Result<(), RemeshError> {
    let found = TopologySummary::of(&mesh.topology);
    if !found.is_sphere() {
        return Err(RemeshError::WrongTopology {
            index,
            name: name.to_string(),
            found,
        });
    }
    let topo = &mesh.topology;
    if let Some(face) = topo
        .faces()
        .find(|&f| topo.face_halfedges(f).take(4).count() != 3)
    {
        return Err(RemeshError::NotTriangles {
            index,
            name: name.to_string(),
            face,
        });
    }
    Ok(())
}

/// One base embedded on the sphere and aligned to base 0, ready to be sampled at any
/// level: its topology (refined where the alignment split edges), the aligned directions
/// and the 3-D positions on that topology.
#[derive(Clone, Debug)]
pub struct AlignedBase {
    /// The base's topology (after outward turning and alignment splits) with its sphere
    /// embedding, aligned to base 0's (checked exactly by the embedding and the alignment).
    pub embedding: SphereEmbedding,
    /// Its 3-D positions (split vertices at their edges' midpoints).
    pub positions: VertexData<Point3>,
    /// What happened to it (the walk counts are filled by [`sample_bases`]).
    pub report: BaseReport,
}

/// Validates the bases, turns inward ones outward, embeds each on the sphere and aligns
/// bases 1..n to base 0: the part of [`refined_shapes`] that does not depend on the
/// level.
///
/// # Errors
/// As [`refined_shapes`], except [`RemeshError::LevelTooHigh`].
pub fn align_bases(
    bases: &[Mesh],
    names: &[String],
    correspondence: &Correspondence,
    opts: &RemeshOptions,
    progress: Progress<'_>,
) -> Result<Vec<AlignedBase>, RemeshError> {
    progress(Stage::Validate, 0, 0, 0);
    if bases.is_empty() {
        return Err(RemeshError::NoBases);
    }
    if names.len() != bases.len() {
        return Err(RemeshError::NameCount {
            names: names.len(),
            bases: bases.len(),
        });
    }
    if let Correspondence::Features(lists) = correspondence {
        if lists.len() + 1 != bases.len() {
            return Err(RemeshError::FeatureListCount {
                lists: lists.len(),
                bases: bases.len(),
            });
        }
    }
    let mut meshes = Vec::with_capacity(bases.len());
    for (index, (mesh, name)) in bases.iter().zip(names).enumerate() {
        check_base(mesh, index, name)?;
        meshes.push(if opts.fix_inward {
            outward(mesh, index, name)?
        } else {
            (mesh.clone(), false)
        });
    }
    let mut out: Vec<AlignedBase> = Vec::with_capacity(bases.len());
    for (index, (mesh, reversed)) in meshes.into_iter().enumerate() {
        let name = &names[index];
        let mut report = BaseReport {
            name: name.clone(),
            reversed,
            alignment: None,
            candidate: None,
            candidates_failed: 0,
            splits: 0,
            walk: WalkStats::default(),
            seconds: [0.0; 3],
        };
        let clock = Instant::now();
        progress(Stage::Embed, index, 0, 0);
        let embedding = embed_sphere(&mesh, opts.method, &opts.sphere, &mut |i, n| {
            progress(Stage::Embed, index, i, n)
        })
        .map_err(|source| RemeshError::Embed {
            index,
            name: name.clone(),
            source: Box::new(source),
        })?;
        report.seconds[0] = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        progress(Stage::Align, index, 0, 0);
        let Some(base0) = out.first() else {
            // Base 0 as embedded: the others are aligned to it.
            report.seconds[1] = clock.elapsed().as_secs_f64();
            out.push(AlignedBase {
                embedding: embedding.embedding,
                positions: mesh.positions,
                report,
            });
            continue;
        };
        let mut p = |i: usize, n: usize| progress(Stage::Align, index, i, n);
        let refined = match correspondence {
            Correspondence::Features(lists) => {
                let (refined, r) = align::align_refining(
                    &base0.embedding,
                    &embedding.embedding,
                    &lists[index - 1],
                    &opts.align,
                    &mut p,
                )
                .map_err(|source| RemeshError::Align {
                    index,
                    name: name.clone(),
                    source: Box::new(source),
                })?;
                report.alignment = Some(r);
                refined
            }
            Correspondence::Automatic => {
                // Base 0's original positions: its topology was not refined.
                let auto = align::align_automatic(
                    &base0.positions,
                    &base0.embedding,
                    &mesh.positions,
                    &embedding.embedding,
                    &opts.align,
                    &mut p,
                )
                .map_err(|source| RemeshError::Automatic {
                    index,
                    name: name.clone(),
                    source: Box::new(source),
                })?;
                report.alignment = Some(auto.report);
                report.candidate = Some(auto.candidate);
                report.candidates_failed = auto.failed;
                auto.refined
            }
        };
        report.splits = refined.splits.len();
        let positions = Split::midpoints(&mesh.positions, &refined.splits);
        report.seconds[1] = clock.elapsed().as_secs_f64();
        out.push(AlignedBase {
            embedding: refined.embedding,
            positions,
            report,
        });
    }
    Ok(out)
}

/// Samples every aligned base at the vertices of `refinement`: the shape set of its
/// topology with one geometry per base, named after the bases. Records each base's walk
/// counts and sampling time in its report.
///
/// # Errors
/// [`RemeshError::NoBases`]; as [`sample_with`] (not for bases from [`align_bases`]).
pub fn sample_bases(
    bases: &mut [AlignedBase],
    refinement: &Refinement,
    progress: Progress<'_>,
) -> Result<ShapeSet, RemeshError> {
    if bases.is_empty() {
        return Err(RemeshError::NoBases);
    }
    let mut geometries = Vec::with_capacity(bases.len());
    for (index, base) in bases.iter_mut().enumerate() {
        let clock = Instant::now();
        progress(Stage::Sample, index, 0, 0);
        let locator = Locator::new(base.embedding.topology(), base.embedding.directions())?;
        let (geometry, walk) = sample_with(refinement, &locator, &base.positions)?;
        geometries.push(geometry);
        base.report.walk = walk;
        base.report.seconds[2] = clock.elapsed().as_secs_f64();
    }
    let names = bases.iter().map(|b| b.report.name.clone()).collect();
    Ok(ShapeSet::new(refinement.topology().clone(), names, geometries)?)
}

/// The bases sampled on one refinement of the icosahedron: a [`ShapeSet`] of the level-ℓ
/// topology with one geometry per base (named `names`), and what each step did.
///
/// Every base is embedded on the sphere ([`RemeshOptions::method`]); bases 1..n are
/// aligned to base 0 by `correspondence` ([`align_bases`]); each aligned embedding is
/// sampled at the refined vertices ([`sample_bases`]).
///
/// # Errors
/// [`RemeshError::NoBases`], [`RemeshError::NameCount`],
/// [`RemeshError::FeatureListCount`], [`RemeshError::LevelTooHigh`];
/// [`RemeshError::WrongTopology`] naming the first base that is not one closed genus-0
/// triangle mesh; [`RemeshError::Facing`], [`RemeshError::Embed`],
/// [`RemeshError::Align`], [`RemeshError::Automatic`] naming the base that failed.
///
/// # Complexity
/// Embedding and alignment as in the morph, per base; sampling O(10·4^ℓ) per base.
pub fn refined_shapes(
    bases: &[Mesh],
    names: &[String],
    level: usize,
    correspondence: &Correspondence,
    opts: &RemeshOptions,
    progress: Progress<'_>,
) -> Result<(ShapeSet, Report), RemeshError> {
    if level > MAX_LEVEL {
        return Err(RemeshError::LevelTooHigh {
            level,
            max: MAX_LEVEL,
        });
    }
    let clock = Instant::now();
    let mut aligned = align_bases(bases, names, correspondence, opts, &mut *progress)?;
    let align_total = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    progress(Stage::Refine, 0, 0, 0);
    let refinement = Refinement::level(level)?;
    let refine_s = clock.elapsed().as_secs_f64();
    let shapes = sample_bases(&mut aligned, &refinement, progress)?;
    let sum = |k: usize| aligned.iter().map(|b| b.report.seconds[k]).sum::<f64>();
    let (embed_s, align_s, sample_s) = (sum(0), sum(1), sum(2));
    let seconds = vec![
        (Stage::Validate, (align_total - embed_s - align_s).max(0.0)),
        (Stage::Refine, refine_s),
        (Stage::Embed, embed_s),
        (Stage::Align, align_s),
        (Stage::Sample, sample_s),
    ];
    Ok((
        shapes,
        Report {
            level,
            vertices: refinement.topology().vertex_count(),
            bases: aligned.into_iter().map(|b| b.report).collect(),
            seconds,
        },
    ))
}
