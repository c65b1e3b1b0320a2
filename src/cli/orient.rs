//! `shapespace orient MESH -o OUT [--reverse] [--json]`: make every closed component of a
//! mesh face outward, or reverse every face.
//!
//! A closed mesh whose faces point inward (negative signed volume) gets a sphere embedding
//! that is the mirror image of an outward mesh's, so features cannot be aligned with an
//! outward mesh's. By default each closed component whose signed volume is negative is
//! reversed (the sign is exact: [`Mesh::volume_signs`](crate::mesh::Mesh::volume_signs));
//! components with boundary enclose nothing and are left as they are, and a closed component of volume exactly 0 is an
//! error, since it faces neither way. `--reverse` reverses every face instead, whatever the
//! geometry (meshes with boundary included).
//!
//! The output keeps vertex and face order and every position bit for bit (vertices that
//! no face uses are dropped with a warning for the work and written back where they
//! were, so ids still match the input's); its format
//! follows OUT's extension (`.off`, `.obj`, `.ply`). It prints per component what was done,
//! or with `--json` one line with the keys `components`, `open` (components with
//! boundary), `reversed` (how many components were reversed), and `signs_before`,
//! `signs_after`: per component the sign of its signed volume as −1, 0 or 1, `null` when it
//! is open. Bad input (unreadable, not an oriented manifold, non-finite coordinates, zero
//! volume) is one line on stderr and exit code 2, and no output file is written.

use std::path::PathBuf;

use crate::cli::info::print_stdout;
use crate::cli::{save_numbered_like_input, CliError};
use crate::kernel::Sign;
use crate::mesh::io::{Format, LoadError};
use crate::mesh::Facing;

/// Arguments of `shapespace orient`.
#[derive(Debug, clap::Args)]
pub struct OrientArgs {
    /// Input mesh (.off, .obj or .ply).
    pub mesh: PathBuf,
    /// Output mesh (.off, .obj or .ply, by extension).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Reverse every face, whichever way it faces.
    #[arg(long)]
    pub reverse: bool,
    /// Print one line of JSON instead of the per-component lines.
    #[arg(long)]
    pub json: bool,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: crate::cli::ReadArgs,
}

#[derive(serde::Serialize)]
struct Report {
    components: usize,
    open: usize,
    reversed: usize,
    signs_before: Vec<Option<i32>>,
    signs_after: Vec<Option<i32>>,
}

/// Runs `shapespace orient`.
///
/// # Errors
/// [`CliError::input`] (`<path>: <reason>`) for an output extension other than `.off`,
/// `.obj`, `.ply`, unreadable input, input that is not an oriented manifold or has a
/// non-finite coordinate, a closed component of zero volume (without `--reverse`), or a
/// failed write.
pub fn run(args: &OrientArgs) -> Result<(), CliError> {
    // Checked first, so that a bad name fails before any work. (glTF is not offered: it
    // stores positions as f32, and this command keeps them bit for bit.)
    Format::from_path(&args.output)
        .map_err(|e| CliError::input(format!("{}: {e}", args.output.display())))?;
    let (mesh, dropped) = args.read.load_remembering_dropped(&args.mesh)?;
    let fail = |source| {
        CliError::input(LoadError::Mesh {
            path: args.mesh.clone(),
            source,
        })
    };
    let (signs, reverse): (Vec<Option<Sign>>, Vec<bool>) = if args.reverse {
        let signs = mesh.volume_signs().map_err(fail)?;
        let all = vec![true; signs.len()];
        (signs, all)
    } else {
        // `facings` refuses a closed component of zero volume, naming it.
        let facings = mesh.facings().map_err(fail)?;
        let sign = |f: &Facing| match f {
            Facing::Outward => Some(Sign::Positive),
            Facing::Inward => Some(Sign::Negative),
            Facing::Open => None,
        };
        let inward = facings.iter().map(|&f| f == Facing::Inward).collect();
        (facings.iter().map(sign).collect(), inward)
    };
    let topology = mesh.topology.reversed_components(&reverse);
    // Vertices no face uses go back where they were, so ids match the input's.
    save_numbered_like_input(&args.output, dropped.as_ref(), &topology, &mesh.positions)?;

    let after: Vec<Option<Sign>> = signs
        .iter()
        .zip(&reverse)
        .map(|(&s, &r)| s.map(|s| if r { s.reversed() } else { s }))
        .collect();
    let text = if args.json {
        let as_ints = |v: &[Option<Sign>]| v.iter().map(|s| s.map(Sign::as_i32)).collect();
        let report = Report {
            components: signs.len(),
            open: signs.iter().filter(|s| s.is_none()).count(),
            reversed: reverse.iter().filter(|&&r| r).count(),
            signs_before: as_ints(&signs),
            signs_after: as_ints(&after),
        };
        serde_json::to_string(&report).map_err(CliError::input)? + "\n"
    } else {
        human(&signs, &reverse)
    };
    print_stdout(&text)
}

/// A summary line, then one line per component.
fn human(signs: &[Option<Sign>], reverse: &[bool]) -> String {
    let reversed = reverse.iter().filter(|&&r| r).count();
    let open = signs.iter().filter(|s| s.is_none()).count();
    let mut out = format!(
        "components: {} ({open} open), reversed: {reversed}\n",
        signs.len()
    );
    let word = |s: Sign| match s {
        Sign::Positive => "positive",
        Sign::Negative => "negative",
        Sign::Zero => "zero",
    };
    for (c, (&sign, &r)) in signs.iter().zip(reverse).enumerate() {
        let what = match (sign, r) {
            (None, false) => "open (has boundary), kept".to_string(),
            (None, true) => "open (has boundary), reversed".to_string(),
            (Some(s), false) => format!("volume {}, kept", word(s)),
            (Some(s), true) => format!("volume {}, reversed (now {})", word(s), word(s.reversed())),
        };
        out.push_str(&format!("component {c}: {what}\n"));
    }
    out
}
