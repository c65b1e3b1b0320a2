//! Small PNG previews of meshes for people to look at.
