//! The `shapespace` command: one file per subcommand, each a thin call into the library.
//!
//! Every subcommand has an `Args` struct (clap) and a `run(&Args) -> Result<(), CliError>`
//! in its own file. `main` parses, dispatches, and maps a [`CliError`] to one line on
//! stderr and its exit code.

use clap::{Parser, Subcommand};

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
#[derive(Debug, Subcommand)]
pub enum Command {}

/// Runs a parsed command line.
///
/// # Errors
/// The subcommand's [`CliError`].
pub fn run(cli: &Cli) -> Result<(), CliError> {
    match cli.command {}
}
