//! The disk parameterization of a triangle list, pipelined for a whole command: the
//! fill-reducing ordering needs only the triangles, so it is computed on another thread
//! while the topology is built and the rows of the system are assembled, and asked for
//! just before the factorization. The result is the same as [`parameterize_disk`] on the
//! built mesh, up to the rounding of a different elimination order.
//!
//! [`parameterize_disk`]: super::parameterize_disk

use std::sync::mpsc::{channel, Receiver};
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

use super::disk::{parameterize_disk_ordered, vertex_ordering, VertexOrdering};
use super::{DiskOptions, DiskParam, ParamError};
use crate::kernel::Point3;
use crate::mesh::{Mesh, MeshError, Topology};

/// A mesh built from a triangle list and its disk parameterization.
#[derive(Clone, Debug)]
pub struct DiskFromTriangles {
    /// The mesh built from the triangles.
    pub mesh: Mesh,
    /// Its parameterization.
    pub param: DiskParam,
    /// Wall time of building the topology, in seconds.
    pub build_seconds: f64,
    /// Wall time of the parameterization (assembly, factorization, exact flip scan).
    pub embed_seconds: f64,
}

/// Why [`parameterize_disk_triangles`] failed.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The triangles do not make a mesh (non-finite coordinates, non-manifold, …).
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The mesh is not parameterizable over the disk (see [`ParamError`]).
    #[error(transparent)]
    Param(#[from] ParamError),
}

/// Builds the mesh of `positions` and `triangles` and parameterizes it over the unit disk,
/// with the fill-reducing ordering computed on a second thread meanwhile.
///
/// `while_waiting` is run at most once, with the mesh's topology, if the ordering is not
/// ready when the solver needs it: a caller's work that needs only the topology (a command
/// formats its output's faces there), done instead of waiting.
///
/// # Errors
/// [`PipelineError::Mesh`] when the triangles do not make a mesh, [`PipelineError::Param`]
/// as [`parameterize_disk`](super::parameterize_disk).
pub fn parameterize_disk_triangles<W>(
    positions: Vec<Point3>,
    triangles: &[[u32; 3]],
    opts: &DiskOptions,
    while_waiting: W,
) -> Result<DiskFromTriangles, PipelineError>
where
    W: FnOnce(&Topology) + Send,
{
    let vertex_count = positions.len();
    let (send, receive) = channel::<Vec<u32>>();
    std::thread::scope(|scope| {
        scope.spawn(move || send.send(vertex_ordering(vertex_count, triangles)));
        let t = Instant::now();
        let mesh = Mesh::from_triangles(positions, triangles)?;
        let build_seconds = t.elapsed().as_secs_f64();
        let ordering = Deferred {
            receive: Mutex::new(receive),
            kept: OnceLock::new(),
            while_waiting: Mutex::new(Some(while_waiting)),
            topology: &mesh.topology,
        };
        let get = || ordering.get();
        let t = Instant::now();
        let param = parameterize_disk_ordered(&mesh, opts, VertexOrdering::Deferred(&get))?;
        let embed_seconds = t.elapsed().as_secs_f64();
        Ok(DiskFromTriangles {
            mesh,
            param,
            build_seconds,
            embed_seconds,
        })
    })
}

/// The ordering from the other thread, received once and kept (the mean value fallback
/// of [`FlipPolicy::FallBackToMeanValue`](super::FlipPolicy) solves again).
struct Deferred<'a, W> {
    receive: Mutex<Receiver<Vec<u32>>>,
    kept: OnceLock<Vec<u32>>,
    while_waiting: Mutex<Option<W>>,
    topology: &'a Topology,
}

impl<W: FnOnce(&Topology)> Deferred<'_, W> {
    /// The ordering; an empty one (the thread failed and dropped its sender) makes the
    /// solver compute AMD instead.
    fn get(&self) -> Vec<u32> {
        self.kept
            .get_or_init(|| {
                let Ok(receive) = self.receive.lock() else {
                    return Vec::new();
                };
                receive.try_recv().unwrap_or_else(|_| {
                    let work = self.while_waiting.lock().ok().and_then(|mut w| w.take());
                    if let Some(work) = work {
                        work(self.topology);
                    }
                    receive.recv().unwrap_or_default()
                })
            })
            .clone()
    }
}
