//! Feature alignment of sphere embeddings (thesis §2.4).
