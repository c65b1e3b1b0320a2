//! `shapespace info MESH [--json]`: the topology of a mesh file.
//!
//! Prints vertices, edges, faces, boundary loops, components, genus, and whether the mesh
//! is closed and a manifold. The file is read as a triangle soup and counted by
//! [`MeshInfo::from_triangles`], so input that is not an oriented 2-manifold is *reported*
//! (`manifold: false`) rather than refused: `info` is the tool you use to find out what is
//! wrong with a file. Unreadable or malformed files, and non-finite coordinates (which no
//! count can describe), are errors (exit code 2).

use std::io::Write;
use std::path::PathBuf;

use crate::cli::{CliError, ReadArgs};
use crate::mesh::geometry::check_finite;
use crate::mesh::io::ReadReport;
use crate::mesh::MeshInfo;

/// Arguments of `shapespace info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// Mesh file (.off, .obj or .ply; the extension selects the reader).
    pub mesh: PathBuf,
    /// Print one line of JSON with exactly the keys vertices, edges, faces,
    /// boundary_loops, components, genus, closed, manifold (boundary_loops and genus are
    /// null for a non-manifold mesh), ear_clipped_faces (polygon faces not convex and
    /// planar, triangulated by ear clipping; the counts are of the triangles).
    #[arg(long)]
    pub json: bool,
    /// How the mesh is read.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// The JSON line of `info`: the counts, then what reading did.
#[derive(serde::Serialize)]
struct InfoJson<'a> {
    #[serde(flatten)]
    info: &'a MeshInfo,
    ear_clipped_faces: usize,
}

/// Runs `shapespace info`.
///
/// # Errors
/// [`CliError::input`] (`<path>: <reason>`) when the file cannot be read or parsed or has
/// a non-finite coordinate, or when standard output cannot be written.
pub fn run(args: &InfoArgs) -> Result<(), CliError> {
    let (info, report) = mesh_info_with(&args.mesh, &args.read)?;
    let text = if args.json {
        serde_json::to_string(&InfoJson {
            info: &info,
            ear_clipped_faces: report.ear_clipped_faces,
        })
        .map(|s| s + "\n")
        .map_err(|e| CliError::input(format!("cannot format JSON: {e}")))?
    } else {
        human(&info)
    };
    print_stdout(&text)
}

/// Reads `path` and counts it.
///
/// # Errors
/// [`CliError::input`] naming the path, as for [`run`].
pub fn mesh_info(path: &std::path::Path) -> Result<MeshInfo, CliError> {
    mesh_info_with(path, &ReadArgs::default()).map(|(info, _)| info)
}

/// Reads `path` as `read` says and counts it; also what reading did.
///
/// # Errors
/// [`CliError::input`] naming the path, as for [`run`].
pub fn mesh_info_with(path: &std::path::Path, read: &ReadArgs) -> Result<(MeshInfo, ReadReport), CliError> {
    let (soup, report) = read.read_soup(path)?;
    let fail = |reason: String| CliError::input(format!("{}: {reason}", path.display()));
    check_finite(&soup.positions).map_err(|e| fail(e.to_string()))?;
    // A corner naming a vertex the file does not have is a broken file, not a
    // non-manifold mesh: refuse it rather than count a vertex that does not exist.
    let n = soup.positions.len();
    if let Some((t, &index)) = soup
        .triangles
        .iter()
        .enumerate()
        .find_map(|(t, tri)| tri.iter().find(|&&i| i as usize >= n).map(|i| (t, i)))
    {
        return Err(fail(format!(
            "triangle {t} refers to vertex {index}, but the file has only {n} vertices"
        )));
    }
    Ok((MeshInfo::from_triangles(n, &soup.triangles), report))
}

/// One JSON line (with a trailing newline); keys in [`MeshInfo`]'s field order.
///
/// # Errors
/// Only if serialization fails, which a [`MeshInfo`] cannot make it do.
pub fn json(info: &MeshInfo) -> Result<String, CliError> {
    serde_json::to_string(info)
        .map(|s| s + "\n")
        .map_err(|e| CliError::input(format!("cannot format JSON: {e}")))
}

/// The human form: one `key: value` line per field, values aligned in one column.
pub fn human(info: &MeshInfo) -> String {
    let na = || "n/a (not a manifold)".to_string();
    let rows: [(&str, String); 8] = [
        ("vertices", info.vertices.to_string()),
        ("edges", info.edges.to_string()),
        ("faces", info.faces.to_string()),
        (
            "boundary_loops",
            info.boundary_loops.map_or_else(na, |b| b.to_string()),
        ),
        ("components", info.components.to_string()),
        ("genus", info.genus.map_or_else(na, |g| g.to_string())),
        ("closed", info.closed.to_string()),
        ("manifold", info.manifold.to_string()),
    ];
    let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0) + 1;
    let mut out = String::new();
    for (key, value) in rows {
        out.push_str(&format!("{:<width$} {value}\n", format!("{key}:")));
    }
    out
}

/// Writes to standard output, turning a failed write (closed pipe, full disk) into an
/// error instead of the panic `print!` would raise.
///
/// # Errors
/// [`CliError::input`] when standard output cannot be written.
pub fn print_stdout(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| CliError::input(format!("cannot write to standard output: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> MeshInfo {
        MeshInfo::from_triangles(4, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]])
    }

    #[test]
    fn human_form_is_aligned_key_value_lines() {
        let text = human(&tetra());
        let lines: Vec<&str> = text.lines().collect();
        let keys: Vec<&str> = lines.iter().map(|l| l.split(':').next().unwrap_or("")).collect();
        assert_eq!(
            keys,
            [
                "vertices",
                "edges",
                "faces",
                "boundary_loops",
                "components",
                "genus",
                "closed",
                "manifold"
            ]
        );
        // Every value starts in the same column, after "boundary_loops: ".
        let column = "boundary_loops: ".len();
        for line in &lines {
            let value = &line[column..];
            assert!(!value.starts_with(' ') && !value.is_empty(), "{line:?}");
            assert!(line[..column].trim_end().ends_with(':'), "{line:?}");
        }
        assert!(text.contains("vertices:       4\n"), "{text}");
        assert!(text.ends_with("manifold:       true\n"), "{text}");
    }

    #[test]
    fn human_form_of_non_manifold_says_not_applicable() {
        // Three triangles on one edge.
        let info = MeshInfo::from_triangles(5, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
        let text = human(&info);
        assert!(text.contains("genus:          n/a (not a manifold)\n"), "{text}");
        assert!(text.contains("manifold:       false\n"), "{text}");
    }

    #[test]
    fn json_is_one_line() {
        let j = json(&tetra()).expect("json");
        assert_eq!(j.lines().count(), 1);
        assert!(j.ends_with("}\n"));
    }
}
