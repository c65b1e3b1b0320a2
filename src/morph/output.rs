//! A morph's outputs, written into one directory that appears whole or not at all.
//!
//! The directory holds `frames/0000.obj` … (one OBJ per sampled frame, the first V(0),
//! the last V(1)), `morph.glb` (the common mesh with V(0) as base, one morph target per
//! later frame and an animation of the weights that plays them), `preview.png` (frames
//! side by side from one camera; with the `png` feature, on by default) and `stats.json`
//! (what [`MorphStats`] holds). Everything is written into a temporary directory beside the
//! destination, which is renamed onto it only when every file is complete; a run that
//! fails leaves the destination as it was.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::quality::{FrameMeasure, FrameQuality};
use super::{Candidate, Domain, Input, Morph, Stage};
use crate::align::AlignReport;
use crate::kernel::{vec, Point3};
use crate::mesh::io::{write_gltf_with, write_obj, GltfMesh, WriteError};
use crate::mesh::{Topology, VertexData};
use crate::overlay::OverlayStats;
use crate::paths::{PathError, PathKind, VertexPath};

/// Sampled frames, their measures, and the mean milliseconds per frame.
pub type Sampled = (Vec<VertexData<Point3>>, Vec<FrameQuality>, f64);

/// A caller's extra files, written into the staged directory (given with the frames).
pub type ExtraFiles<'a> = &'a mut dyn FnMut(&Path, &[VertexData<Point3>]) -> Result<(), OutputError>;

/// Why the outputs could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The destination exists and is not a directory.
    #[error("{}: exists and is not a directory", .0.display())]
    NotADirectory(PathBuf),
    /// Creating, filling or renaming the directory failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Writing one file failed.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// Evaluating the path failed.
    #[error("evaluating the path: {0}")]
    Path(#[from] PathError),
    /// Drawing the preview failed.
    #[error("drawing preview.png: {0}")]
    Render(#[from] crate::render::RenderError),
    /// Counting self-intersections failed.
    #[error("counting self-intersections: {0}")]
    Bvh(#[from] crate::bvh::BvhError),
    /// Encoding the statistics failed.
    #[error("encoding stats.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// What to write.
#[derive(Clone, Debug)]
pub struct OutputOptions {
    /// The path that was built.
    pub kind: PathKind,
    /// Number of sampled frames (at least 2: V(0) and V(1)).
    pub frames: usize,
    /// Seconds the glTF animation takes from V(0) to V(1).
    pub duration: f32,
    /// Frames drawn side by side in `preview.png` (evenly spaced in t).
    pub preview_frames: usize,
    /// Count the self-intersecting triangle pairs of every frame (exact).
    pub check_intersections: bool,
}

impl Default for OutputOptions {
    fn default() -> Self {
        OutputOptions {
            kind: PathKind::Arap,
            frames: 30,
            duration: 3.0,
            preview_frames: 8,
            check_intersections: false,
        }
    }
}

/// The contents of `stats.json`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MorphStats {
    /// `sphere` or `disk`.
    pub domain: Domain,
    /// The path's name.
    pub paths: &'static str,
    /// Number of frames written.
    pub frames: usize,
    /// Vertices of the common mesh.
    pub common_vertices: usize,
    /// Triangles of the common mesh.
    pub common_faces: usize,
    /// The overlay's counts and time.
    pub overlay: OverlayStats,
    /// Inputs turned outward first.
    pub reversed: Vec<Input>,
    /// The alignment (sphere).
    pub alignment: Option<AlignReport>,
    /// The automatic correspondence used (sphere, without features).
    pub automatic: Option<Candidate>,
    /// Automatic candidates that failed before the one used.
    pub automatic_failed: usize,
    /// Edges of B split for the alignment.
    pub splits: usize,
    /// Seconds per stage (the pipeline's, then `paths`, `frames`, `write`).
    pub seconds: Vec<(String, f64)>,
    /// Milliseconds per frame evaluation (mean over the frames).
    pub frame_ms: f64,
    /// Hausdorff distances of V(0) to A and V(1) to B.
    pub fidelity: super::quality::Fidelity,
    /// Per frame: rigidity distortion, area, volume (and self-intersections if counted).
    pub quality: Vec<FrameQuality>,
}

/// Area-weighted vertex normals (unit length; zero where every incident face is
/// degenerate).
pub fn vertex_normals(topology: &Topology, positions: &[Point3]) -> VertexData<Point3> {
    let mut n = vec![[0.0; 3]; positions.len()];
    for f in topology.faces() {
        let [a, b, c] = topology.triangle(f);
        let (pa, pb, pc) = (positions[a.index()], positions[b.index()], positions[c.index()]);
        let w = vec::cross(vec::sub(pb, pa), vec::sub(pc, pa));
        for v in [a, b, c] {
            n[v.index()] = vec::add(n[v.index()], w);
        }
    }
    n.iter().map(|x| vec::normalize(*x)).collect()
}

/// Samples `opts.frames` frames of `path` at equally spaced t in [0, 1] and measures each
/// against V0. Returns the frames, their measures and the mean milliseconds per frame.
pub fn sample(morph: &Morph, path: &dyn VertexPath, frames: usize) -> Result<Sampled, OutputError> {
    let frames = frames.max(2);
    let n = morph.topology().vertex_count();
    let mut out = Vec::with_capacity(frames);
    let start = Instant::now();
    for k in 0..frames {
        let t = k as f64 / (frames - 1) as f64;
        let mut buf = vec![[0.0; 3]; n];
        path.eval_into(t, &mut buf)?;
        out.push(VertexData::from_vec(buf));
    }
    let ms = start.elapsed().as_secs_f64() * 1e3 / frames as f64;
    let measure = FrameMeasure::new(morph.topology(), morph.v0().values());
    let quality = out
        .iter()
        .enumerate()
        .map(|(k, f)| measure.measure(f.values(), k as f64 / (frames - 1) as f64))
        .collect();
    Ok((out, quality, ms))
}

/// A directory that becomes `dest` on [`Staging::commit`] and disappears otherwise.
struct Staging {
    dest: PathBuf,
    tmp: tempfile::TempDir,
}

impl Staging {
    fn new(dest: &Path) -> Result<Staging, OutputError> {
        if dest.exists() && !dest.is_dir() {
            return Err(OutputError::NotADirectory(dest.to_path_buf()));
        }
        let parent = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let io = |source| OutputError::Io {
            path: dest.to_path_buf(),
            source,
        };
        std::fs::create_dir_all(&parent).map_err(io)?;
        let tmp = tempfile::Builder::new()
            .prefix(".shapespace-morph-")
            .tempdir_in(&parent)
            .map_err(io)?;
        Ok(Staging {
            dest: dest.to_path_buf(),
            tmp,
        })
    }

    fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// Puts the staged directory in place of `dest` (an old `dest` is removed after).
    fn commit(self) -> Result<(), OutputError> {
        let io = |source| OutputError::Io {
            path: self.dest.clone(),
            source,
        };
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(self.tmp.path(), std::fs::Permissions::from_mode(0o755)).map_err(io)?;
        }
        let staged = self.tmp.keep();
        let old = if self.dest.exists() {
            let old = staged.with_extension("old");
            std::fs::rename(&self.dest, &old).map_err(io)?;
            Some(old)
        } else {
            None
        };
        if let Err(e) = std::fs::rename(&staged, &self.dest) {
            if let Some(old) = &old {
                let _ = std::fs::rename(old, &self.dest);
            }
            let _ = std::fs::remove_dir_all(&staged);
            return Err(io(e));
        }
        if let Some(old) = old {
            std::fs::remove_dir_all(&old).map_err(io)?;
        }
        Ok(())
    }
}

/// Writes the outputs of `morph` along `path` into `dir` (see the module doc) and returns
/// the statistics written to `stats.json`. `extra` files are written into the staged
/// directory by the caller's function before it is committed (e.g. a preview picture).
///
/// # Errors
/// [`OutputError`]; `dir` is then as it was.
pub fn write_dir(
    dir: &Path,
    morph: &Morph,
    path: &dyn VertexPath,
    path_seconds: f64,
    opts: &OutputOptions,
    progress: &mut dyn FnMut(&str),
    extra: ExtraFiles<'_>,
) -> Result<MorphStats, OutputError> {
    let staging = Staging::new(dir)?;
    let root = staging.path().to_path_buf();
    let topology = morph.topology();

    progress("sampling the frames");
    let start = Instant::now();
    let (frames, mut quality, frame_ms) = sample(morph, path, opts.frames)?;
    if opts.check_intersections {
        progress("counting self-intersections");
        for (q, f) in quality.iter_mut().zip(&frames) {
            q.self_intersections = Some(crate::bvh::self_intersection_count(topology, f)?);
        }
    }
    let frames_seconds = start.elapsed().as_secs_f64();

    progress("writing the frames and morph.glb");
    let start = Instant::now();
    let frame_dir = root.join("frames");
    std::fs::create_dir(&frame_dir).map_err(|source| OutputError::Io {
        path: frame_dir.clone(),
        source,
    })?;
    frames
        .par_iter()
        .enumerate()
        .try_for_each(|(k, f)| write_obj(frame_dir.join(format!("{k:04}.obj")), topology, f))?;
    write_glb(&root.join("morph.glb"), topology, &frames, opts)?;
    // The preview needs the PNG encoder (the `png` feature, on by default).
    #[cfg(feature = "png")]
    {
        progress("drawing preview.png");
        let shown = opts.preview_frames.clamp(2, 64);
        let preview: Vec<VertexData<Point3>> = (0..shown)
            .map(|i| {
                let mut buf = vec![[0.0; 3]; topology.vertex_count()];
                path.eval_into(i as f64 / (shown - 1) as f64, &mut buf)
                    .map(|()| VertexData::from_vec(buf))
            })
            .collect::<Result<_, _>>()?;
        let render = crate::render::RenderOptions {
            width: 240,
            height: 240,
            ..crate::render::RenderOptions::default()
        };
        crate::render::strip_png(root.join("preview.png"), topology, &preview, &render)?;
    }
    extra(&root, &frames)?;

    let mut seconds: Vec<(String, f64)> = morph
        .seconds
        .iter()
        .map(|(s, x)| (stage_name(*s).to_string(), *x))
        .collect();
    seconds.push(("paths".into(), path_seconds));
    seconds.push(("frames".into(), frames_seconds));
    seconds.push(("write".into(), start.elapsed().as_secs_f64()));
    let stats = MorphStats {
        domain: morph.domain,
        paths: opts.kind.name(),
        frames: frames.len(),
        common_vertices: topology.vertex_count(),
        common_faces: topology.face_count(),
        overlay: morph.overlay,
        reversed: morph.reversed.clone(),
        alignment: morph.alignment,
        automatic: morph.candidate.clone(),
        automatic_failed: morph.candidates_failed,
        splits: morph.splits.len(),
        seconds,
        frame_ms,
        fidelity: morph.fidelity,
        quality,
    };
    let json = serde_json::to_string_pretty(&stats)? + "\n";
    let stats_path = root.join("stats.json");
    std::fs::write(&stats_path, json).map_err(|source| OutputError::Io {
        path: stats_path,
        source,
    })?;
    staging.commit()?;
    Ok(stats)
}

fn stage_name(s: Stage) -> &'static str {
    match s {
        Stage::Validate => "validate",
        Stage::EmbedA => "embed_a",
        Stage::EmbedB => "embed_b",
        Stage::Align => "align",
        Stage::Overlay => "overlay",
        Stage::Common => "common",
        Stage::Measure => "measure",
    }
}

/// `morph.glb`: V(0) as the base, frame k > 0 as morph target k − 1 (a displacement),
/// with per-target normal displacements.
fn write_glb(
    path: &Path,
    topology: &Topology,
    frames: &[VertexData<Point3>],
    opts: &OutputOptions,
) -> Result<(), OutputError> {
    let base = &frames[0];
    let normals: Vec<VertexData<Point3>> = frames
        .par_iter()
        .map(|f| vertex_normals(topology, f.values()))
        .collect();
    let displacement = |a: &VertexData<Point3>, b: &VertexData<Point3>| -> VertexData<Point3> {
        a.values()
            .iter()
            .zip(b.values())
            .map(|(p, q)| vec::sub(*p, *q))
            .collect()
    };
    // The linear path is one target with weight t; others need one target per frame.
    let keys: Vec<usize> = if opts.kind == PathKind::Linear {
        vec![frames.len() - 1]
    } else {
        (1..frames.len()).collect()
    };
    let targets: Vec<VertexData<Point3>> = keys.iter().map(|&k| displacement(&frames[k], base)).collect();
    let target_normals: Vec<VertexData<Point3>> = keys
        .iter()
        .map(|&k| displacement(&normals[k], &normals[0]))
        .collect();
    let names: Vec<String> = keys
        .iter()
        .map(|&k| format!("t={:.4}", k as f64 / (frames.len() - 1) as f64))
        .collect();
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let animation = weight_animation(keys.len(), opts.kind == PathKind::Linear, opts.duration);
    write_gltf_with(
        path,
        &GltfMesh {
            topology,
            positions: base,
            normals: Some(&normals[0]),
            targets: &targets,
            target_names: &name_refs,
            target_normals: &target_normals,
            animation: Some(&animation),
        },
    )?;
    Ok(())
}

/// The weights that play the targets in order: key 0 is the base (all weights 0), key k
/// has weight 1 on target k − 1 only, and linear interpolation between keys blends
/// consecutive frames. One target (the linear path) is played by its weight going 0 → 1.
fn weight_animation(targets: usize, single: bool, duration: f32) -> crate::mesh::io::WeightAnimation {
    let keys = if single { 2 } else { targets + 1 };
    let times: Vec<f32> = (0..keys)
        .map(|k| duration * k as f32 / (keys - 1) as f32)
        .collect();
    let mut weights = vec![0.0f32; keys * targets];
    for k in 1..keys {
        let target = if single { 0 } else { k - 1 };
        weights[k * targets + target] = 1.0;
    }
    crate::mesh::io::WeightAnimation {
        name: "morph".into(),
        times,
        weights,
        interpolation: crate::mesh::io::Interpolation::Linear,
    }
}
