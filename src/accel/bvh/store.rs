//! The BVH's arrays: built in memory, or views of a mapped BVH file ([`super::file`]).

use crate::mapped::Mapped;
use std::sync::Arc;

/// An array of `T`: owned, or `len` values at byte `offset` of a mapped file (checked
/// aligned and inside the file when the view was made).
pub(super) enum Store<T> {
    Owned(Vec<T>),
    Mapped { file: Arc<Mapped>, offset: usize, len: usize },
}

impl<T: bytemuck::Pod> Store<T> {
    /// The view of `len` values at `offset` of `file`; an error when they do not lie
    /// inside it or are not aligned for `T`.
    pub(super) fn view(file: &Arc<Mapped>, offset: u64, len: u64) -> Result<Store<T>, String> {
        let size = std::mem::size_of::<T>() as u64;
        let end = len.checked_mul(size).and_then(|b| b.checked_add(offset));
        let (Some(end), Ok(offset), Ok(len)) = (end, usize::try_from(offset), usize::try_from(len)) else {
            return Err("an array's size overflows".to_string());
        };
        if end > file.len() as u64 {
            return Err(format!("an array ends at byte {end}, past the file's {} bytes", file.len()));
        }
        let bytes = &file[offset..offset + len * size as usize];
        bytemuck::try_cast_slice::<u8, T>(bytes)
            .map_err(|_| format!("an array at byte {offset} is misaligned"))?;
        Ok(Store::Mapped { file: Arc::clone(file), offset, len })
    }
}

impl<T: bytemuck::Pod> std::ops::Deref for Store<T> {
    type Target = [T];

    fn deref(&self) -> &[T] {
        match self {
            Store::Owned(v) => v,
            Store::Mapped { file, offset, len } => {
                bytemuck::cast_slice(&file[*offset..*offset + *len * std::mem::size_of::<T>()])
            }
        }
    }
}

impl<T> Store<T> {
    /// Hands the file's pages under values `range` back to the page cache (a mapped store
    /// done with them for now; see [`Mapped::release`]); nothing for an owned one.
    pub(super) fn release(&self, range: std::ops::Range<usize>) {
        if let Store::Mapped { file, offset, len } = self {
            let size = std::mem::size_of::<T>();
            let (start, end) = (range.start.min(*len), range.end.min(*len));
            file.release(offset + start * size..offset + end * size);
        }
    }
}

/// The tests break built trees on purpose (`tests::Mutation`): only owned arrays.
#[cfg(test)]
impl<T: bytemuck::Pod> std::ops::DerefMut for Store<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        match self {
            Store::Owned(v) => v,
            Store::Mapped { .. } => panic!("a mapped BVH is read-only"),
        }
    }
}
