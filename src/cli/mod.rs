//! The `shapespace` command: one file per subcommand, each a thin call into the library.
//!
//! Every subcommand has an `Args` struct (clap) and a `run(&Args) -> Result<(), CliError>`
//! in its own file. `main` parses, dispatches, and maps a [`CliError`] to one line on
//! stderr and its exit code.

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

/// shapespace: exact map overlay, parameterization and morphing of triangle meshes.
#[derive(Debug, Parser)]
#[command(name = "shapespace", version, about)]
pub struct Cli {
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
    match &cli.command {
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
