//! The pipeline driver (thesis §1.2): two meshes → embeddings on a common domain → feature
//! alignment → exact overlay → one common mesh with the geometries of both inputs.
//!
//! Steps do not call each other; this module composes them. The result is a [`Morph`]:
//! a [`ShapeSet`] of one topology K with V0 (A's geometry) and V1 (B's), on which every
//! vertex path of [`crate::paths`] evaluates, plus what each step reported.
//!
//! Two domains:
//! - **sphere**, for two closed genus-0 meshes: both embedded on the sphere, B's
//!   embedding aligned to A's by feature pairs (given, or automatic: `auto`), overlaid
//!   with [`overlay_sphere_embeddings`];
//! - **disk**, for two meshes with one boundary loop each: both parameterized over the
//!   unit disk with their boundaries on the circle, B's turned so that a boundary feature
//!   pair (or, without one, the smallest-index boundary vertices) meet, overlaid with
//!   [`overlay_plane`].
//!
//! A closed input that faces inward (negative exact volume) is turned outward first and
//! the [`Morph`] says so: its mirrored embedding could not be aligned with an outward one.

pub mod output;
pub mod quality;
pub mod rigidity;

use std::time::Instant;

use crate::align::{self, AlignError, AlignOptions, AlignReport, FeaturePair, Split};
use crate::kernel::Point3;
use crate::mesh::{Mesh, MeshError, ShapeSet, ShapeSetError, TopologySummary, VertexData, VertexId};
use crate::overlay::{overlay_plane, overlay_sphere_embeddings, CommonMesh, OverlayError, OverlayStats};
use crate::param::sphere::{embed_sphere, SphereError, SphereMethod, SphereOptions};
use crate::param::{parameterize_disk, DiskOptions, FlipPolicy, ParamError};

use crate::align::auto;
/// The automatic correspondence's candidate feature sets (shared with `remesh`).
pub use crate::align::Candidate;

pub use crate::mesh::Input;

/// The common domain of the embeddings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    /// The unit sphere (closed genus-0 meshes).
    Sphere,
    /// The unit disk (meshes with one boundary loop).
    Disk,
}

/// The kind of mesh a domain takes: "a closed genus-0 mesh" or "a disk".
impl std::fmt::Display for Domain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Domain::Sphere => "a closed genus-0 mesh",
            Domain::Disk => "a disk",
        })
    }
}

/// Why a morph could not be built.
#[derive(Debug, thiserror::Error)]
pub enum MorphError {
    /// An input is not a mesh of the domain's kind (wrong genus, boundary, components).
    #[error("mesh {input}: has {found}; a morph needs two closed genus-0 meshes or two disks")]
    WrongTopology {
        /// Which input.
        input: Input,
        /// Its counts.
        found: TopologySummary,
    },
    /// The two inputs are of different kinds (a disk and a closed mesh).
    #[error("mesh A is {a} but mesh B is {b}: both must be closed genus-0 meshes or both disks")]
    DifferentKinds {
        /// A's kind.
        a: Domain,
        /// B's kind.
        b: Domain,
    },
    /// Deciding which way a closed input faces failed (a component of zero volume).
    #[error("mesh {input}: {source}")]
    Facing {
        /// Which input.
        input: Input,
        /// The cause.
        #[source]
        source: MeshError,
    },
    /// Embedding an input on the sphere failed.
    #[error("embedding mesh {input} on the sphere: {source}")]
    Embed {
        /// Which input.
        input: Input,
        /// The cause.
        #[source]
        source: SphereError,
    },
    /// Parameterizing an input over the disk failed.
    #[error("parameterizing mesh {input} over the disk: {source}")]
    Disk {
        /// Which input.
        input: Input,
        /// The cause.
        #[source]
        source: ParamError,
    },
    /// A disk feature pair whose vertices are not both on the boundary.
    #[error(
        "features line {line}: on the disk only boundary vertices can be matched \
         (vertex {vertex} of mesh {input} is interior)"
    )]
    InteriorDiskFeature {
        /// The features line.
        line: usize,
        /// Which input.
        input: Input,
        /// The vertex.
        vertex: u32,
    },
    /// Aligning the given features failed.
    #[error("aligning the features: {source}{}", align_hint(source))]
    Align {
        /// The cause.
        #[source]
        source: AlignError,
    },
    /// No automatic correspondence could be aligned.
    #[error(
        "automatic alignment failed for all {tried} pairings of the principal axes; the best \
         ({pairs}) failed with: {source}; give the corresponding vertices in a features \
         file (--features F, lines `ia ib`)"
    )]
    AutomaticAlignment {
        /// Candidates tried.
        tried: usize,
        /// The best candidate's pairs, in words.
        pairs: String,
        /// Why the best candidate failed.
        #[source]
        source: AlignError,
    },
    /// The overlay failed.
    #[error("overlaying the embeddings: {0}")]
    Overlay(#[from] OverlayError),
    /// The common geometries do not form a shape set (a location outside an input).
    #[error("carrying the geometries to the common mesh: {0}")]
    Geometry(#[from] ShapeSetError),
    /// Measuring the common mesh against the inputs failed.
    #[error("measuring the common mesh against the inputs: {0}")]
    Measure(#[from] crate::bvh::BvhError),
}

fn align_hint(e: &AlignError) -> &'static str {
    match e {
        AlignError::WarpDidNotConverge { .. } => {
            "; try fewer or other features, or let B be refined where features are crowded \
             (the morph refines by default; `shapespace align --refine` shows each step)"
        }
        _ => "",
    }
}

/// How B's embedding is made to correspond to A's.
#[derive(Clone, Debug, PartialEq)]
pub enum Correspondence {
    /// These vertex pairs coincide (sphere: placed exactly by [`align`]; disk: the first
    /// pair turns B's boundary onto A's).
    Features(Vec<FeaturePair>),
    /// Sphere: principal axes and their extreme vertices (`auto`); disk: the
    /// smallest-index boundary vertices meet.
    Automatic,
}

/// How to build a morph.
#[derive(Clone, Debug)]
pub struct MorphOptions {
    /// Sphere embedding method for both meshes.
    pub method: SphereMethod,
    /// Sphere embedding options.
    pub sphere: SphereOptions,
    /// Feature alignment options.
    pub align: AlignOptions,
    /// Disk parameterization options.
    pub disk: DiskOptions,
    /// Turn an inward-facing closed input outward (else it is an error).
    pub fix_inward: bool,
}

impl Default for MorphOptions {
    fn default() -> Self {
        MorphOptions {
            method: SphereMethod::Stereo,
            sphere: SphereOptions::default(),
            align: AlignOptions::default(),
            disk: DiskOptions {
                weights: crate::param::Weights::MeanValue,
                on_flip: FlipPolicy::Error,
                ..DiskOptions::default()
            },
            fix_inward: true,
        }
    }
}

/// The stages of [`morph`], for progress reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Checking the inputs' topology and facing.
    Validate,
    /// Embedding A.
    EmbedA,
    /// Embedding B.
    EmbedB,
    /// Aligning B's embedding to A's.
    Align,
    /// The exact overlay.
    Overlay,
    /// The common mesh and both geometries on it.
    Common,
    /// The common geometries measured against the inputs.
    Measure,
}

impl Stage {
    /// A few words for a progress line.
    pub fn describe(self) -> &'static str {
        match self {
            Stage::Validate => "checking the inputs",
            Stage::EmbedA => "embedding A",
            Stage::EmbedB => "embedding B",
            Stage::Align => "aligning B to A",
            Stage::Overlay => "overlaying the embeddings",
            Stage::Common => "building the common mesh",
            Stage::Measure => "measuring it against the inputs",
        }
    }
}

/// A morph's common mesh and what each step reported.
#[derive(Clone, Debug)]
pub struct Morph {
    /// The domain used.
    pub domain: Domain,
    /// K with V0 = A's geometry (named "A") and V1 = B's (named "B").
    pub shapes: ShapeSet,
    /// The common mesh with its provenance in both inputs (B's ids are those of B after
    /// refinement, see `splits`).
    pub common: CommonMesh,
    /// Overlay counts and time.
    pub overlay: OverlayStats,
    /// The inputs that were turned outward first.
    pub reversed: Vec<Input>,
    /// The alignment report (sphere).
    pub alignment: Option<AlignReport>,
    /// The automatic candidate that was used (sphere, without features).
    pub candidate: Option<Candidate>,
    /// The automatic candidates that failed before it.
    pub candidates_failed: usize,
    /// Edges of B split where the alignment needed more room at a feature.
    pub splits: Vec<Split>,
    /// Hausdorff distances of V0 to A and of V1 to B.
    pub fidelity: quality::Fidelity,
    /// Seconds per stage, in order.
    pub seconds: Vec<(Stage, f64)>,
}

impl Morph {
    /// The common topology K.
    pub fn topology(&self) -> &crate::mesh::Topology {
        self.shapes.topology()
    }

    /// V0, A's geometry on K.
    pub fn v0(&self) -> &VertexData<Point3> {
        &self.shapes.geometries()[0]
    }

    /// V1, B's geometry on K.
    pub fn v1(&self) -> &VertexData<Point3> {
        &self.shapes.geometries()[1]
    }
}

/// A progress callback: the stage, then work done and total (0, 0 when unknown).
pub type Progress<'a> = &'a mut dyn FnMut(Stage, usize, usize);

/// Runs `stage`, timing it into `seconds`.
fn timed<T>(
    seconds: &mut Vec<(Stage, f64)>,
    progress: &mut dyn FnMut(Stage, usize, usize),
    stage: Stage,
    work: impl FnOnce(&mut dyn FnMut(Stage, usize, usize)) -> T,
) -> T {
    progress(stage, 0, 0);
    let start = Instant::now();
    let out = work(progress);
    seconds.push((stage, start.elapsed().as_secs_f64()));
    out
}

/// The domain a mesh can be embedded on, or its counts when it fits none.
fn kind_of(mesh: &Mesh) -> Result<Domain, TopologySummary> {
    let found = TopologySummary::of(&mesh.topology);
    if found.is_sphere() {
        Ok(Domain::Sphere)
    } else if found.is_disk() {
        Ok(Domain::Disk)
    } else {
        Err(found)
    }
}

/// The domain two meshes can be morphed over.
///
/// # Errors
/// [`MorphError::WrongTopology`] for a mesh that is neither kind (naming its genus,
/// boundary loops and components), [`MorphError::DifferentKinds`] for a disk and a closed
/// mesh.
pub fn domain_of(a: &Mesh, b: &Mesh) -> Result<Domain, MorphError> {
    let kind =
        |m: &Mesh, input: Input| kind_of(m).map_err(|found| MorphError::WrongTopology { input, found });
    match (kind(a, Input::A)?, kind(b, Input::B)?) {
        (x, y) if x == y => Ok(x),
        (x, y) => Err(MorphError::DifferentKinds { a: x, b: y }),
    }
}

/// Turns an inward-facing closed mesh outward; reports whether it did.
fn outward(mesh: &Mesh, input: Input) -> Result<(Mesh, bool), MorphError> {
    mesh.outward()
        .map_err(|source| MorphError::Facing { input, source })
}

/// Builds the common mesh of `a` and `b` over the domain their topology calls for.
///
/// # Errors
/// [`MorphError`] naming the step (and input) that failed.
pub fn morph(
    a: &Mesh,
    b: &Mesh,
    correspondence: &Correspondence,
    opts: &MorphOptions,
    progress: Progress<'_>,
) -> Result<Morph, MorphError> {
    match domain_of(a, b)? {
        Domain::Sphere => sphere_morph(a, b, correspondence, opts, progress),
        Domain::Disk => disk_morph(a, b, correspondence, opts, progress),
    }
}

/// The morph of two closed genus-0 meshes over the sphere.
///
/// # Errors
/// As [`morph`].
pub fn sphere_morph(
    a: &Mesh,
    b: &Mesh,
    correspondence: &Correspondence,
    opts: &MorphOptions,
    progress: Progress<'_>,
) -> Result<Morph, MorphError> {
    let mut seconds = Vec::new();
    let (a, b, reversed) = timed(
        &mut seconds,
        progress,
        Stage::Validate,
        |_| -> Result<_, MorphError> {
            if domain_of(a, b)? != Domain::Sphere {
                return Err(MorphError::DifferentKinds {
                    a: Domain::Disk,
                    b: Domain::Disk,
                });
            }
            let mut reversed = Vec::new();
            let (a, ra) = outward(a, Input::A)?;
            let (b, rb) = outward(b, Input::B)?;
            if ra {
                reversed.push(Input::A);
            }
            if rb {
                reversed.push(Input::B);
            }
            Ok((a, b, reversed))
        },
    )?;
    let embed = |mesh: &Mesh, input: Input, p: &mut dyn FnMut(Stage, usize, usize)| {
        let stage = if input == Input::A {
            Stage::EmbedA
        } else {
            Stage::EmbedB
        };
        embed_sphere(mesh, opts.method, &opts.sphere, &mut |i, n| p(stage, i, n))
            .map_err(|source| MorphError::Embed { input, source })
    };
    let ea = timed(&mut seconds, progress, Stage::EmbedA, |p| embed(&a, Input::A, p))?;
    let eb = timed(&mut seconds, progress, Stage::EmbedB, |p| embed(&b, Input::B, p))?;

    let aligned = timed(
        &mut seconds,
        progress,
        Stage::Align,
        |p| -> Result<_, MorphError> {
            match correspondence {
                Correspondence::Features(pairs) => {
                    align::align_refining(&ea.embedding, &eb.embedding, pairs, &opts.align, &mut |i, n| {
                        p(Stage::Align, i, n)
                    })
                    .map(|(refined, report)| (refined, report, None, 0))
                    .map_err(|source| MorphError::Align { source })
                }
                Correspondence::Automatic => auto::align_automatic(
                    &a.positions,
                    &ea.embedding,
                    &b.positions,
                    &eb.embedding,
                    &opts.align,
                    &mut |i, n| p(Stage::Align, i, n),
                )
                .map(|x| (x.refined, x.report, Some(x.candidate), x.failed))
                .map_err(|f| MorphError::AutomaticAlignment {
                    tried: f.tried,
                    pairs: f.pairs,
                    source: f.source,
                }),
            }
        },
    )?;
    let (refined, report, candidate, candidates_failed) = aligned;
    let b_positions = Split::midpoints(&b.positions, &refined.splits);

    let o = timed(&mut seconds, progress, Stage::Overlay, |_| {
        overlay_sphere_embeddings(&ea.embedding, &refined.embedding)
    })?;
    let (common, shapes) = timed(&mut seconds, progress, Stage::Common, |_| {
        common_shapes(
            &o,
            &a.topology,
            &a.positions,
            refined.embedding.topology(),
            &b_positions,
        )
    })?;
    let fidelity = timed(&mut seconds, progress, Stage::Measure, |_| {
        measure(&shapes, &a, &b)
    })?;
    Ok(Morph {
        domain: Domain::Sphere,
        shapes,
        common,
        overlay: o.stats,
        reversed,
        alignment: Some(report),
        candidate,
        candidates_failed,
        splits: refined.splits,
        fidelity,
        seconds,
    })
}

/// [`quality::fidelity`] of a common shape set.
fn measure(shapes: &ShapeSet, a: &Mesh, b: &Mesh) -> Result<quality::Fidelity, MorphError> {
    let g = shapes.geometries();
    Ok(quality::fidelity(shapes.topology(), &g[0], &g[1], a, b)?)
}

/// The common mesh of an overlay and both inputs' geometries on it.
fn common_shapes(
    o: &crate::overlay::Overlay,
    ta: &crate::mesh::Topology,
    va: &VertexData<Point3>,
    tb: &crate::mesh::Topology,
    vb: &VertexData<Point3>,
) -> Result<(CommonMesh, ShapeSet), MorphError> {
    let common = o.common_mesh()?;
    let v0 = common.geometry_a(ta, va);
    let v1 = common.geometry_b(tb, vb);
    let shapes = ShapeSet::new(
        common.topology.clone(),
        vec!["A".into(), "B".into()],
        vec![v0, v1],
    )?;
    Ok((common, shapes))
}

/// The morph of two disks over the unit disk.
///
/// # Errors
/// As [`morph`]; [`MorphError::InteriorDiskFeature`] for a feature pair that is not on
/// both boundaries.
pub fn disk_morph(
    a: &Mesh,
    b: &Mesh,
    correspondence: &Correspondence,
    opts: &MorphOptions,
    progress: Progress<'_>,
) -> Result<Morph, MorphError> {
    let mut seconds = Vec::new();
    timed(&mut seconds, progress, Stage::Validate, |_| {
        match domain_of(a, b)? {
            Domain::Disk => Ok(()),
            Domain::Sphere => Err(MorphError::DifferentKinds {
                a: Domain::Sphere,
                b: Domain::Sphere,
            }),
        }
    })?;
    let param = |mesh: &Mesh, input: Input| {
        parameterize_disk(mesh, &opts.disk).map_err(|source| MorphError::Disk { input, source })
    };
    let pa = timed(&mut seconds, progress, Stage::EmbedA, |_| param(a, Input::A))?;
    let pb = timed(&mut seconds, progress, Stage::EmbedB, |_| param(b, Input::B))?;
    // Both boundaries start at angle 0 with their smallest vertex; a feature pair on the
    // boundaries turns B so that its vertex lands on A's.
    let turn = timed(
        &mut seconds,
        progress,
        Stage::Align,
        |_| -> Result<f64, MorphError> {
            let Correspondence::Features(pairs) = correspondence else {
                return Ok(0.0);
            };
            let Some(first) = pairs.first() else {
                return Ok(0.0);
            };
            let on_boundary = |m: &Mesh, v: VertexId, input: Input| {
                if v.index() < m.topology.vertex_count() && m.topology.is_boundary_vertex(v) {
                    Ok(())
                } else {
                    Err(MorphError::InteriorDiskFeature {
                        line: first.line,
                        input,
                        vertex: v.0,
                    })
                }
            };
            on_boundary(a, first.a, Input::A)?;
            on_boundary(b, first.b, Input::B)?;
            let angle = |uv: [f64; 2]| uv[1].atan2(uv[0]);
            Ok(angle(pa.uv[first.a]) - angle(pb.uv[first.b]))
        },
    )?;
    let lift = |uv: &VertexData<[f64; 2]>, turn: f64| -> VertexData<Point3> {
        let (s, c) = turn.sin_cos();
        uv.map(|p| {
            if turn == 0.0 {
                [p[0], p[1], 0.0]
            } else {
                [c * p[0] - s * p[1], s * p[0] + c * p[1], 0.0]
            }
        })
    };
    let ma = Mesh {
        topology: a.topology.clone(),
        positions: lift(&pa.uv, 0.0),
    };
    let mb = Mesh {
        topology: b.topology.clone(),
        positions: lift(&pb.uv, turn),
    };
    let o = timed(&mut seconds, progress, Stage::Overlay, |_| {
        overlay_plane(&ma, &mb)
    })?;
    let (common, shapes) = timed(&mut seconds, progress, Stage::Common, |_| {
        common_shapes(&o, &a.topology, &a.positions, &b.topology, &b.positions)
    })?;
    let fidelity = timed(&mut seconds, progress, Stage::Measure, |_| measure(&shapes, a, b))?;
    Ok(Morph {
        domain: Domain::Disk,
        shapes,
        common,
        overlay: o.stats,
        reversed: Vec::new(),
        alignment: None,
        candidate: None,
        candidates_failed: 0,
        splits: Vec::new(),
        fidelity,
        seconds,
    })
}
