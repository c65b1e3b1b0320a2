//! The `shapespace` command: one file per subcommand, each a thin call into the library.
//!
//! Every subcommand has an `Args` struct (clap) and a `run(&Args) -> Result<(), CliError>`
//! in its own file. `main` parses, dispatches, and maps a [`CliError`] to one line on
//! stderr and its exit code.

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

// One module per subcommand (keep one line each, sorted).
pub mod align;
pub mod anim;
pub mod check_embedding;
pub mod demo;
pub mod dissect;
pub mod gen;
pub mod glyphs;
pub mod info;
pub mod morph;
pub mod morph2d;
pub mod orient;
pub mod overlay;
pub mod param;
pub mod progress;
pub mod space;

/// A failure of a subcommand: one line for the user and an exit code.
#[derive(Debug)]
pub struct CliError {
    /// The one-line message (no trailing newline).
    pub message: String,
    /// Process exit code: 2 for bad input or usage, 1 for a negative answer
    /// (e.g. "this is not an embedding").
    pub code: i32,
}

impl CliError {
    /// Bad input (unreadable file, invalid mesh, wrong topology…): exit code 2.
    pub fn input(message: impl std::fmt::Display) -> CliError {
        CliError {
            message: message.to_string(),
            code: 2,
        }
    }
    /// A check that ran and answered "no": exit code 1.
    pub fn negative(message: impl std::fmt::Display) -> CliError {
        CliError {
            message: message.to_string(),
            code: 1,
        }
    }
}

/// How the subcommands that read meshes read them: one set of flags for all.
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct ReadArgs {
    /// Refuse polygon faces that are not convex and planar, instead of triangulating them
    /// by exact ear clipping (the count of such faces is reported on stderr).
    #[arg(long)]
    pub strict_faces: bool,
}

impl ReadArgs {
    /// The library's reading options for these flags.
    pub fn options(&self) -> crate::mesh::io::ReadOptions {
        crate::mesh::io::ReadOptions {
            faces: if self.strict_faces {
                crate::mesh::io::FacePolicy::Strict
            } else {
                crate::mesh::io::FacePolicy::Triangulate
            },
            drop_unreferenced_vertices: false,
        }
    }

    /// Reads `path` as a soup, warning on stderr about ear-clipped faces.
    ///
    /// # Errors
    /// [`CliError::input`] naming the path.
    pub fn read_soup(
        &self,
        path: &std::path::Path,
    ) -> Result<(crate::mesh::io::Soup, crate::mesh::io::ReadReport), CliError> {
        let (soup, report) =
            crate::mesh::io::read_soup_with(path, &self.options()).map_err(CliError::input)?;
        warn_ear_clipped(path, &report);
        Ok((soup, report))
    }

    /// Warns on stderr about the ear-clipped faces of each file read (reports in the order
    /// of `paths`).
    pub fn warn_each(&self, paths: &[std::path::PathBuf], reports: &[crate::mesh::io::ReadReport]) {
        for (path, report) in paths.iter().zip(reports) {
            warn_ear_clipped(path, report);
        }
    }

    /// Reads and validates the mesh at `path`, warning on stderr about ear-clipped faces.
    /// Unreferenced vertices are refused (the mesh is not a manifold), for subcommands
    /// whose outputs are numbered like the input's vertices.
    ///
    /// # Errors
    /// [`CliError::input`] naming the path.
    pub fn load(&self, path: &std::path::Path) -> Result<crate::mesh::Mesh, CliError> {
        let loaded = crate::mesh::io::load_with(path, &self.options()).map_err(CliError::input)?;
        warn_ear_clipped(path, &loaded.report);
        Ok(loaded.mesh)
    }

    /// As [`ReadArgs::load`], but vertices no face uses are dropped with a warning; the
    /// returned map leads back to the file's numbering.
    ///
    /// # Errors
    /// [`CliError::input`] naming the path.
    pub fn load_dropping_unreferenced(
        &self,
        path: &std::path::Path,
    ) -> Result<crate::mesh::io::Loaded, CliError> {
        let options = crate::mesh::io::ReadOptions {
            drop_unreferenced_vertices: true,
            ..self.options()
        };
        let loaded = crate::mesh::io::load_with(path, &options).map_err(CliError::input)?;
        warn_ear_clipped(path, &loaded.report);
        if let Some(remap) = &loaded.remap {
            warn_dropped(path, remap);
        }
        Ok(loaded)
    }
}

/// Vertices dropped on reading because no face uses them: the map to the file's
/// numbering and the file's own positions, so an output in that numbering keeps them.
#[derive(Clone, Debug)]
pub struct Dropped {
    /// Mesh vertex ↔ file vertex.
    pub remap: crate::mesh::io::VertexRemap,
    /// Every file vertex's position, in file order.
    pub input_positions: Vec<crate::kernel::Point3>,
}

impl Dropped {
    /// Writes `positions` on `topology` (the mesh's vertices, then any it gained) in the
    /// file's numbering: the dropped vertices where the file had them, gained vertices
    /// after the file's.
    ///
    /// # Errors
    /// [`CliError::input`] for a failed write.
    pub fn save(
        &self,
        path: &Path,
        topology: &crate::mesh::Topology,
        positions: &crate::mesh::VertexData<crate::kernel::Point3>,
    ) -> Result<(), CliError> {
        let extra = topology.vertex_count().saturating_sub(self.remap.kept_count());
        let remap = self.remap.with_appended(extra);
        let mut input = self.input_positions.clone();
        input.resize(remap.input_count(), [0.0; 3]);
        for (v, p) in positions.values().iter().enumerate() {
            if let Some(i) = remap.input_index(v) {
                input[i as usize] = *p;
            }
        }
        crate::mesh::io::save_in_input_numbering(path, topology, &input, &remap).map_err(CliError::input)
    }
}

/// Writes `positions` on `topology` to `path` by extension, in the file's numbering when
/// vertices were dropped on reading it.
///
/// # Errors
/// [`CliError::input`] for a failed write.
pub fn save_numbered_like_input(
    path: &Path,
    dropped: Option<&Dropped>,
    topology: &crate::mesh::Topology,
    positions: &crate::mesh::VertexData<crate::kernel::Point3>,
) -> Result<(), CliError> {
    match dropped {
        Some(d) => d.save(path, topology, positions),
        None => crate::mesh::io::save_positions(path, topology, positions).map_err(CliError::input),
    }
}

/// Reads a features file numbered like the two input files and maps it onto the meshes
/// read from them (whose unreferenced vertices may have been dropped).
///
/// # Errors
/// [`CliError::input`] naming the file: unreadable, a syntax or range error, or a pair
/// naming a vertex that no face uses.
pub fn read_features(
    path: &Path,
    a: (&crate::mesh::Mesh, Option<&Dropped>),
    b: (&crate::mesh::Mesh, Option<&Dropped>),
) -> Result<Vec<crate::align::FeaturePair>, CliError> {
    let fail = |e: &dyn std::fmt::Display| CliError::input(format!("{}: {e}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| fail(&e))?;
    let count = |(m, d): (&crate::mesh::Mesh, Option<&Dropped>)| {
        d.map_or(m.topology.vertex_count(), |d| d.remap.input_count())
    };
    let mut pairs = crate::align::parse_features(&text, count(a), count(b)).map_err(|e| fail(&e))?;
    for pair in &mut pairs {
        for (which, v, d) in [("A", &mut pair.a, a.1), ("B", &mut pair.b, b.1)] {
            let Some(d) = d else { continue };
            let file_index = v.0;
            let mesh_index = d.remap.mesh_index(file_index).ok_or_else(|| {
                fail(&format!(
                    "line {}: vertex {file_index} of {which} is used by no face (it was dropped)",
                    pair.line
                ))
            })?;
            *v = crate::mesh::VertexId(mesh_index as u32);
        }
    }
    Ok(pairs)
}

impl ReadArgs {
    /// As [`ReadArgs::load_dropping_unreferenced`], keeping the file's positions when
    /// something was dropped ([`Dropped`]).
    ///
    /// # Errors
    /// [`CliError::input`] naming the path.
    pub fn load_remembering_dropped(
        &self,
        path: &std::path::Path,
    ) -> Result<(crate::mesh::Mesh, Option<Dropped>), CliError> {
        let (mut soup, _) = self.read_soup(path)?;
        let input_positions = soup.positions.clone();
        let remap = soup.drop_unreferenced_vertices();
        let mesh = crate::mesh::Mesh::from_triangles(soup.positions, &soup.triangles).map_err(|source| {
            CliError::input(crate::mesh::io::LoadError::Mesh {
                path: path.to_path_buf(),
                source,
            })
        })?;
        let dropped = remap.map(|remap| {
            warn_dropped(path, &remap);
            Dropped {
                remap,
                input_positions,
            }
        });
        Ok((mesh, dropped))
    }
}

/// Outputs staged beside their targets and moved in together at the end, so that a
/// command whose later output fails leaves none of its outputs behind (and every target
/// as it was).
#[derive(Default)]
pub struct Staged(Vec<(tempfile::TempPath, PathBuf)>);

impl Staged {
    /// A fresh temporary path beside `target`, with its extension (writers pick the format
    /// by it); removed again unless [`Staged::commit`] moves it to `target`.
    ///
    /// # Errors
    /// [`CliError::input`] naming `target` when its directory takes no file.
    pub fn path(&mut self, target: &Path) -> Result<PathBuf, CliError> {
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let suffix = target
            .extension()
            .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
        let tmp = tempfile::Builder::new()
            .prefix(".shapespace-")
            .suffix(&suffix)
            .tempfile_in(parent)
            .map(tempfile::NamedTempFile::into_temp_path)
            .map_err(|e| CliError::input(format!("{}: {e}", target.display())))?;
        let path = tmp.to_path_buf();
        self.0.push((tmp, target.to_path_buf()));
        Ok(path)
    }

    /// Moves every staged file to its target.
    ///
    /// # Errors
    /// [`CliError::input`] naming the target that could not be replaced.
    pub fn commit(self) -> Result<(), CliError> {
        for (tmp, target) in self.0 {
            tmp.persist(&target)
                .map_err(|e| CliError::input(format!("{}: {}", target.display(), e.error)))?;
        }
        Ok(())
    }
}

/// Prints `value` as one line of JSON on stdout (`--json`).
///
/// # Errors
/// [`CliError::input`] when stdout cannot be written.
pub(crate) fn print_json(value: &serde_json::Value) -> Result<(), CliError> {
    info::print_stdout(&format!("{value}\n"))
}

/// One stderr line when reading ear-clipped polygon faces.
fn warn_ear_clipped(path: &std::path::Path, report: &crate::mesh::io::ReadReport) {
    let n = report.ear_clipped_faces;
    if n > 0 {
        eprintln!(
            "shapespace: warning: {}: {n} polygon face{} not convex and planar, triangulated by ear \
             clipping (--strict-faces refuses them)",
            path.display(),
            if n == 1 { " is" } else { "s are" }
        );
    }
}

/// One stderr line naming (the first few of) the dropped unreferenced vertices.
pub(crate) fn warn_dropped(path: &std::path::Path, remap: &crate::mesh::io::VertexRemap) {
    let dropped = remap.dropped();
    let shown: Vec<String> = dropped.iter().take(5).map(u32::to_string).collect();
    let more = if dropped.len() > shown.len() { ", …" } else { "" };
    eprintln!(
        "shapespace: warning: {}: dropped {} {} that no face uses (0-based {}{more})",
        path.display(),
        dropped.len(),
        if dropped.len() == 1 { "vertex" } else { "vertices" },
        shown.join(", ")
    );
}

/// shapespace: exact map overlay, parameterization and morphing of triangle meshes.
#[derive(Debug, Parser)]
#[command(name = "shapespace", version, about)]
pub struct Cli {
    /// Write even where an output is one of the inputs (or a directory holding one).
    #[arg(long, global = true)]
    pub force: bool,
    /// No progress on stderr (stage lines, bars, the closing list of files written);
    /// warnings and errors still print.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands. Each variant's arguments live in the file of the same name.
/// To add one: a variant `Name(name::NameArgs)` here, an arm `Command::Name(a) =>
/// name::run(a),` in [`run`], and `pub mod name;` above.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The main job on built-in input: build a mesh, write it (OFF, PLY), check, report.
    Demo(demo::DemoArgs),
    /// Topology of a mesh file: vertices, edges, faces, boundary loops, components, genus.
    Info(info::InfoArgs),
    /// Embed a mesh on the unit disk or the unit sphere.
    Param(param::ParamArgs),
    /// Decide exactly whether an embedding file is an embedding.
    CheckEmbedding(check_embedding::CheckEmbeddingArgs),
    /// Generate a seeded random triangulation of the unit square or the sphere.
    Gen(gen::GenArgs),
    /// Exact map overlay of two embeddings (plane or sphere).
    Overlay(overlay::OverlayArgs),
    /// Rotate and warp B's sphere embedding so that its features land exactly on A's.
    Align(align::AlignArgs),
    /// Make every closed component face outward (exact volume sign), or reverse all faces.
    Orient(orient::OrientArgs),
    /// Morph two meshes of your own: embed, align, overlay, paths; glTF, frames, stats.
    Morph(morph::MorphArgs),
    /// Animations in shape space: compress, decompress, glTF, curves, report.
    Anim(anim::AnimArgs),
    /// Compatible triangulations of two simple polygons (isomorphic dissection).
    Dissect(dissect::DissectArgs),
    /// Morph two simple polygons through their compatible triangulation (SVG, PNG, stats).
    Morph2d(morph2d::Morph2dArgs),
    /// Glyphs: map a data table to shape-space weights by examples; a sheet and a scene.
    Glyphs(glyphs::GlyphsArgs),
    /// Shape spaces: build an .ssp from bases, synthesize from weights, analyse a shape.
    Space(space::SpaceArgs),
}

/// Runs a parsed command line.
///
/// # Errors
/// The subcommand's [`CliError`].
pub fn run(cli: &Cli) -> Result<(), CliError> {
    progress::set_quiet(cli.quiet);
    let (inputs, outputs) = cli.command.files();
    if !cli.force {
        refuse_overwriting_inputs(&inputs, &outputs)?;
    }
    let before = progress::snapshot(&outputs);
    dispatch(&cli.command)?;
    progress::wrote(&outputs, &before);
    Ok(())
}

fn dispatch(command: &Command) -> Result<(), CliError> {
    match command {
        Command::Demo(a) => demo::run(a),
        Command::Info(a) => info::run(a),
        Command::Param(a) => param::run(a),
        Command::CheckEmbedding(a) => check_embedding::run(a),
        Command::Gen(a) => gen::run(a),
        Command::Overlay(a) => overlay::run(a),
        Command::Align(a) => align::run(a),
        Command::Orient(a) => orient::run(a),
        Command::Morph(a) => morph::run(a),
        Command::Anim(a) => anim::run(a),
        Command::Dissect(a) => dissect::run(a),
        Command::Morph2d(a) => morph2d::run(a),
        Command::Glyphs(a) => glyphs::run(a),
        Command::Space(a) => space::run(a),
    }
}

impl Command {
    /// The files the command reads and the paths it writes (files, or directories it
    /// replaces whole).
    fn files(&self) -> (Vec<&Path>, Vec<&Path>) {
        fn one(p: &Path) -> Vec<&Path> {
            vec![p]
        }
        fn all<'a>(ps: &[Option<&'a PathBuf>]) -> Vec<&'a Path> {
            ps.iter().flatten().map(|p| p.as_path()).collect()
        }
        fn many(ps: &[PathBuf]) -> Vec<&Path> {
            ps.iter().map(PathBuf::as_path).collect()
        }
        match self {
            Command::Demo(a) => (vec![], one(&a.output)),
            Command::Info(a) => (one(&a.mesh), vec![]),
            Command::Param(a) => (one(&a.mesh), one(&a.output)),
            Command::CheckEmbedding(a) => (one(&a.embedding), vec![]),
            Command::Gen(a) => (
                all(&[
                    a.share_vertices.as_ref(),
                    a.share_edges.as_ref(),
                    a.refine.as_ref(),
                ]),
                one(&a.output),
            ),
            Command::Overlay(a) => (
                all(&[Some(&a.a), Some(&a.b)]),
                all(&[a.output.as_ref(), a.common.as_ref()]),
            ),
            Command::Align(a) => (
                all(&[Some(&a.a), Some(&a.b), Some(&a.features), a.refine.as_ref()]),
                all(&[Some(&a.output), a.refined_mesh.as_ref()]),
            ),
            Command::Orient(a) => (one(&a.mesh), one(&a.output)),
            Command::Morph(a) => (
                all(&[Some(&a.a), Some(&a.b), a.features.as_ref()]),
                one(&a.output),
            ),
            Command::Anim(a) => match &a.command {
                anim::AnimCommand::Compress(c) => (many(&c.frames), one(&c.output)),
                anim::AnimCommand::Decompress(c) => (one(&c.input), one(&c.output)),
                anim::AnimCommand::Gltf(c) => (one(&c.input), one(&c.output)),
                anim::AnimCommand::Curve(c) => (many(&c.inputs), one(&c.output)),
                anim::AnimCommand::Report(c) => (many(&c.frames), one(&c.output)),
            },
            Command::Dissect(a) => (
                all(&[Some(&a.a), Some(&a.b), a.pairs.as_ref()]),
                all(&[Some(&a.output), a.other.as_ref(), a.stats.as_ref()]),
            ),
            Command::Morph2d(a) => (all(&[Some(&a.a), Some(&a.b), a.pairs.as_ref()]), one(&a.output)),
            Command::Glyphs(a) => {
                let mut inputs = all(&[Some(&a.data), a.space.as_ref(), Some(&a.examples)]);
                inputs.extend(many(&a.bases));
                (
                    inputs,
                    all(&[Some(&a.output), a.gltf.as_ref(), a.weights.as_ref()]),
                )
            }
            Command::Space(a) => match &a.command {
                space::SpaceCommand::Build(c) => (many(&c.bases), one(&c.output)),
                space::SpaceCommand::Synth(c) => (one(&c.space), one(&c.output)),
                space::SpaceCommand::Analyze(c) => (all(&[Some(&c.space), Some(&c.shape)]), vec![]),
                space::SpaceCommand::Info(c) => (one(&c.space), vec![]),
            },
        }
    }
}

/// Refuses a command line that would write over one of its inputs: an output that is
/// the same file as an input, or an output directory (replaced whole) that holds one.
/// Paths are compared after resolving links; an output that does not exist yet cannot
/// be an input.
///
/// # Errors
/// [`CliError::input`] naming both paths (exit 2; `--force` skips the check).
fn refuse_overwriting_inputs(inputs: &[&Path], outputs: &[&Path]) -> Result<(), CliError> {
    for output in outputs {
        let Ok(out) = std::fs::canonicalize(output) else {
            continue;
        };
        for input in inputs {
            if std::fs::canonicalize(input).is_ok_and(|i| i == out || i.starts_with(&out)) {
                return Err(CliError::input(format!(
                    "{}: writing there would overwrite the input {} (--force writes anyway)",
                    output.display(),
                    input.display()
                )));
            }
        }
    }
    Ok(())
}
