//! Which of two input meshes something is about: the start or the end of a morph, the
//! first or the second operand of an overlay, alignment or dissection.

/// One of two inputs; prints as `A` or `B`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Input {
    /// The first mesh (the morph's start).
    A,
    /// The second mesh (the morph's end).
    B,
}

impl Input {
    /// The other input.
    pub fn other(self) -> Input {
        match self {
            Input::A => Input::B,
            Input::B => Input::A,
        }
    }
}

impl std::fmt::Display for Input {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Input::A => "A",
            Input::B => "B",
        })
    }
}
