//! The features file: corresponding vertex pairs `ia ib`, one per line.
//!
//! `#` starts a comment (whole line or after the pair); blank lines are allowed. Indices
//! are 0-based vertex indices of mesh A and mesh B. Every error names its line.

use super::error::AlignError;
use crate::mesh::Input;
use crate::mesh::VertexId;

/// One correspondence: vertex `a` of mesh A and vertex `b` of mesh B.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FeaturePair {
    /// 1-based line of the features file (0 when made in code).
    pub line: usize,
    /// Vertex of A.
    pub a: VertexId,
    /// Vertex of B.
    pub b: VertexId,
}

/// Parses a features file for meshes with `a_count` and `b_count` vertices.
///
/// # Errors
/// [`AlignError::Syntax`], [`AlignError::IndexOutOfRange`], [`AlignError::DuplicateVertex`],
/// each with its line.
///
/// # Example
/// ```
/// use shapespace::align::parse_features;
/// let f = parse_features("# nose, tail\n0 5\n\n3 1  # tail\n", 4, 6).unwrap();
/// assert_eq!(f.len(), 2);
/// assert_eq!((f[1].line, f[1].a.0, f[1].b.0), (4, 3, 1));
/// assert!(parse_features("0 6\n", 4, 6).is_err());
/// ```
pub fn parse_features(text: &str, a_count: usize, b_count: usize) -> Result<Vec<FeaturePair>, AlignError> {
    let mut out = Vec::new();
    // Line of first use, per vertex.
    let mut used_a = std::collections::HashMap::new();
    let mut used_b = std::collections::HashMap::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let body = raw.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let syntax = || AlignError::Syntax {
            line,
            text: raw.trim().to_string(),
        };
        let mut tokens = body.split_whitespace();
        let (Some(ta), Some(tb), None) = (tokens.next(), tokens.next(), tokens.next()) else {
            return Err(syntax());
        };
        let ia: u64 = ta.parse().map_err(|_| syntax())?;
        let ib: u64 = tb.parse().map_err(|_| syntax())?;
        let a = check_index(line, Input::A, ia, a_count)?;
        let b = check_index(line, Input::B, ib, b_count)?;
        for (mesh, used, v) in [(Input::A, &mut used_a, a), (Input::B, &mut used_b, b)] {
            if let Some(&first_line) = used.get(&v) {
                return Err(AlignError::DuplicateVertex {
                    line,
                    first_line,
                    mesh,
                    vertex: v,
                });
            }
            used.insert(v, line);
        }
        out.push(FeaturePair {
            line,
            a: VertexId(a),
            b: VertexId(b),
        });
    }
    Ok(out)
}

fn check_index(line: usize, mesh: Input, index: u64, count: usize) -> Result<u32, AlignError> {
    match u32::try_from(index) {
        Ok(v) if (v as usize) < count => Ok(v),
        _ => Err(AlignError::IndexOutOfRange {
            line,
            mesh,
            index,
            count,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_line() {
        assert_eq!(
            parse_features("0 1\nx 2\n", 3, 3),
            Err(AlignError::Syntax {
                line: 2,
                text: "x 2".into()
            })
        );
        assert!(matches!(
            parse_features("0 1 2\n", 3, 3),
            Err(AlignError::Syntax { line: 1, .. })
        ));
        assert!(matches!(
            parse_features("0\n", 3, 3),
            Err(AlignError::Syntax { line: 1, .. })
        ));
        assert!(matches!(
            parse_features("-1 0\n", 3, 3),
            Err(AlignError::Syntax { line: 1, .. })
        ));
        assert_eq!(
            parse_features("\n\n2 3\n", 3, 3),
            Err(AlignError::IndexOutOfRange {
                line: 3,
                mesh: Input::B,
                index: 3,
                count: 3
            })
        );
        assert!(matches!(
            parse_features("99999999999 0\n", 3, 3),
            Err(AlignError::IndexOutOfRange { mesh: Input::A, .. })
        ));
        assert_eq!(
            parse_features("0 1\n# c\n2 1\n", 3, 3),
            Err(AlignError::DuplicateVertex {
                line: 3,
                first_line: 1,
                mesh: Input::B,
                vertex: 1
            })
        );
        assert!(matches!(
            parse_features("0 1\n0 2\n", 3, 3),
            Err(AlignError::DuplicateVertex { mesh: Input::A, .. })
        ));
        assert_eq!(parse_features("# only comments\n\n   \n", 3, 3), Ok(vec![]));
    }
}
