//! Fallible allocation for buffers whose size an input controls: an image, a mesh, a ray
//! set. Under a memory limit (`ulimit -v`) such a buffer ends the run with a clean error
//! instead of aborting the process.

/// `len` copies of `value`, or an error naming `what` when the memory cannot be had.
pub fn try_vec<T: Clone>(len: usize, value: T, what: &str) -> Result<Vec<T>, String> {
    let mut v = try_with_capacity(len, what)?;
    v.resize(len, value);
    Ok(v)
}

/// An empty vector with room for `len` items, or an error naming `what`.
pub fn try_with_capacity<T>(len: usize, what: &str) -> Result<Vec<T>, String> {
    let mut v = Vec::new();
    try_grow(&mut v, len, what)?;
    Ok(v)
}

/// Makes room for `more` items in `v`, or an error naming `what`.
pub fn try_grow<T>(v: &mut Vec<T>, more: usize, what: &str) -> Result<(), String> {
    v.try_reserve_exact(more).map_err(|_| {
        let bytes = (more as u128).saturating_mul(std::mem::size_of::<T>() as u128);
        format!("out of memory: {what} needs {} MB more", bytes.div_ceil(1 << 20))
    })
}

/// Appends `x` to `v`, growing it fallibly (amortized, as `push` grows); false when the
/// memory cannot be had. For buffers filled one item at a time from an input.
pub fn try_push<T>(v: &mut Vec<T>, x: T) -> bool {
    let room = v.try_reserve(1).is_ok();
    if room {
        v.push(x);
    }
    room
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impossible_sizes_are_errors_not_aborts() {
        let e = try_vec(usize::MAX / 2, 0u64, "the test buffer").unwrap_err();
        assert!(e.starts_with("out of memory: the test buffer needs"), "{e}");
        assert_eq!(try_vec(3, 7u8, "x").unwrap(), vec![7, 7, 7]);
    }
}
