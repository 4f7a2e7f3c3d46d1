//! One of something per mesh that instances share (its bottom-level structure), keyed by
//! the mesh's address: every instance of one mesh file holds the same `Arc<Mesh>` (the
//! loader reads each file once).

use super::Mesh;
use std::collections::HashMap;
use std::sync::Arc;

/// What was made for each shared mesh met so far.
pub struct PerMesh<T> {
    made: HashMap<*const Mesh, Arc<T>>,
}

impl<T> Default for PerMesh<T> {
    fn default() -> PerMesh<T> {
        PerMesh { made: HashMap::new() }
    }
}

impl<T> PerMesh<T> {
    /// What was made for `mesh`: made by `make` the first time `mesh` is met.
    pub fn get_or_make<E>(
        &mut self,
        mesh: &Arc<Mesh>,
        make: impl FnOnce(&Mesh) -> Result<T, E>,
    ) -> Result<Arc<T>, E> {
        if let Some(made) = self.made.get(&Arc::as_ptr(mesh)) {
            return Ok(Arc::clone(made));
        }
        let made = Arc::new(make(mesh)?);
        self.made.insert(Arc::as_ptr(mesh), Arc::clone(&made));
        Ok(made)
    }

    /// What was made, one per mesh, in no particular order.
    pub fn made(&self) -> impl Iterator<Item = &T> {
        self.made.values().map(|m| &**m)
    }
}
