//! The BVH file (`ray2 build`, `render --bvh`): a built hierarchy written once and mapped
//! read-only by every render of the scene (every task of a farm render), instead of being
//! built again. The page cache holds one copy for every process on a machine.
//!
//! Layout, little-endian, every array at a multiple of 64 bytes:
//!
//! | bytes | what |
//! |---|---|
//! | 0..8 | magic `ray2bvh\n` |
//! | 8..12 | format version ([`VERSION`]) |
//! | 12..16 | flags: bit 0 the lean (compact) form, bit 1 the fast (Morton) build |
//! | 16..80 | the scene's fingerprint (hex SHA-256 of its XML and every file it reads) |
//! | 80..88 | the primitives the tree was built over |
//! | 88..92 | the trees (each instanced mesh's, in the order the scene first uses them, then the top level's) |
//! | 96..104 | the checksum of every byte from 128 on: XXH3-64 of the XXH3-64 digests (little-endian) of its [`CHECKSUM_CHUNK`]-byte pieces in order (computed in parallel) |
//! | 104..112 | the file's size |
//! | 128.. | per tree: its nodes' offset and count, its leaves' (the lean form: its primitive order's) offset and count (4 × u64) |
//! | then | the arrays |
//!
//! A file is used only when all of that holds: the magic, the version, the fingerprint of
//! the scene being rendered, the size, the checksum; then the trees' structure is checked
//! in parallel ([`Bvh::validate_structure`]: every child, leaf and triangle reference in
//! bounds, every primitive (the lean form: every position of its order, each id in range)
//! in exactly one leaf, every box finite and inside its parent's,
//! no node reached twice, no path deeper than the traversal's stack), so a truncated,
//! corrupt or foreign file is an error, never a panic or a hang. The file is mapped
//! through [`crate::mapped`], so one that shrinks while it is in use ends the run in one
//! line.

use super::store::Store;
use super::{Bvh, Quadric, Tree};
use crate::accel::{BuildMode, BuildQuality};
use crate::geometry::Geometry;
use std::io::{Seek, Write};
use std::path::Path;
use std::sync::Arc;

const MAGIC: &[u8; 8] = b"ray2bvh\n";

/// The format this ray2 writes and reads (2: the lean form's quantized nodes and order).
pub const VERSION: u32 = 2;

const HEADER: usize = 128;
const ALIGN: u64 = 64;
const COMPACT: u32 = 1;
const FAST: u32 = 2;

/// The pieces the checksum is taken in: 64 MiB.
pub const CHECKSUM_CHUNK: usize = 64 << 20;

/// [`checksum`] of bytes given in pieces of any size, as a file is written.
struct Checksum {
    piece: xxhash_rust::xxh3::Xxh3,
    in_piece: usize,
    digests: Vec<u8>,
}

impl Checksum {
    fn new() -> Checksum {
        Checksum { piece: xxhash_rust::xxh3::Xxh3::new(), in_piece: 0, digests: Vec::new() }
    }

    fn update(&mut self, mut bytes: &[u8]) {
        while !bytes.is_empty() {
            let n = bytes.len().min(CHECKSUM_CHUNK - self.in_piece);
            self.piece.update(&bytes[..n]);
            (self.in_piece, bytes) = (self.in_piece + n, &bytes[n..]);
            if self.in_piece == CHECKSUM_CHUNK {
                self.digests.extend(self.piece.digest().to_le_bytes());
                (self.piece, self.in_piece) = (xxhash_rust::xxh3::Xxh3::new(), 0);
            }
        }
    }

    fn finish(mut self) -> u64 {
        if self.in_piece > 0 {
            self.digests.extend(self.piece.digest().to_le_bytes());
        }
        xxhash_rust::xxh3::xxh3_64(&self.digests)
    }
}

/// The checksum of `bytes` (see the module docs): what a BVH file's header holds for its
/// bytes from 128 on (public for tools and tests that forge or repair a file).
pub fn checksum(bytes: &[u8]) -> u64 {
    checksum_then(bytes, |_| {})
}

/// [`checksum`], calling `done(range)` with each piece's byte range once it is hashed.
fn checksum_then(bytes: &[u8], done: impl Fn(std::ops::Range<usize>) + Sync) -> u64 {
    use rayon::prelude::*;
    let digests: Vec<u8> = bytes
        .par_chunks(CHECKSUM_CHUNK)
        .enumerate()
        .map(|(i, piece)| {
            let digest = xxhash_rust::xxh3::xxh3_64(piece);
            done(i * CHECKSUM_CHUNK..i * CHECKSUM_CHUNK + piece.len());
            digest
        })
        .collect::<Vec<u64>>()
        .iter()
        .flat_map(|d| d.to_le_bytes())
        .collect();
    xxhash_rust::xxh3::xxh3_64(&digests)
}

/// What a BVH file's header says.
struct Header {
    flags: u32,
    fingerprint: [u8; 64],
    primitives: u64,
    trees: u32,
    checksum: u64,
    size: u64,
}

impl Header {
    fn to_bytes(&self) -> [u8; HEADER] {
        let mut b = [0u8; HEADER];
        b[0..8].copy_from_slice(MAGIC);
        b[8..12].copy_from_slice(&VERSION.to_le_bytes());
        b[12..16].copy_from_slice(&self.flags.to_le_bytes());
        b[16..80].copy_from_slice(&self.fingerprint);
        b[80..88].copy_from_slice(&self.primitives.to_le_bytes());
        b[88..92].copy_from_slice(&self.trees.to_le_bytes());
        b[96..104].copy_from_slice(&self.checksum.to_le_bytes());
        b[104..112].copy_from_slice(&self.size.to_le_bytes());
        b
    }

    /// The header of the mapped file `bytes`, with what makes it unusable for `fingerprint`
    /// as the error.
    fn parse(bytes: &crate::mapped::Mapped, fingerprint: &str) -> Result<Header, String> {
        if bytes.len() < HEADER || &bytes[0..8] != MAGIC {
            return Err("not a ray2 BVH file".to_string());
        }
        let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().expect("4 bytes"));
        let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
        let version = u32_at(8);
        if version != VERSION {
            return Err(format!(
                "a BVH file of format version {version}; this ray2 reads version {VERSION} (run ray2 build again)"
            ));
        }
        let header = Header {
            flags: u32_at(12),
            fingerprint: bytes[16..80].try_into().expect("64 bytes"),
            primitives: u64_at(80),
            trees: u32_at(88),
            checksum: u64_at(96),
            size: u64_at(104),
        };
        if header.fingerprint != fingerprint.as_bytes() {
            return Err(
                "built for another scene, or the scene or a file it reads has changed since (run ray2 build again)"
                    .to_string(),
            );
        }
        if header.size != bytes.len() as u64 {
            return Err(format!(
                "truncated or extended: {} bytes, its header says {}",
                bytes.len(),
                header.size
            ));
        }
        // Each piece's pages go back to the page cache once hashed: the check that follows
        // and the render map in again what they read.
        let release = |r: std::ops::Range<usize>| bytes.release(HEADER + r.start..HEADER + r.end);
        if checksum_then(&bytes[HEADER..], release) != header.checksum {
            return Err("corrupt: its checksum does not match its contents".to_string());
        }
        Ok(header)
    }

    fn mode(&self) -> BuildMode {
        let quality = if self.flags & FAST != 0 { BuildQuality::Fast } else { BuildQuality::Full };
        BuildMode { quality, compact: self.flags & COMPACT != 0 }
    }
}

/// `n` rounded up to the alignment of every array.
fn aligned(n: u64) -> u64 {
    n.div_ceil(ALIGN) * ALIGN
}

impl Bvh {
    /// The trees of this hierarchy as a file holds them: each instanced mesh's (in the
    /// order the top level first names them), then the top level.
    fn trees(&self) -> Vec<&Bvh> {
        let mut trees: Vec<&Bvh> = Vec::new();
        for (_, _, q) in &self.quadrics {
            if let Quadric::Instance(child, _) = q {
                if !trees.iter().any(|t| std::ptr::eq(*t, &**child)) {
                    trees.push(child);
                }
            }
        }
        trees.push(self);
        trees
    }

    /// Its nodes and leaves (the wide form's leaves, the lean form's order) as bytes, and
    /// their counts.
    fn arrays(&self) -> (&[u8], u64, &[u8], u64) {
        let count = |n: usize| n as u64;
        match &self.tree {
            Tree::Wide { nodes, leaves } => (
                bytemuck::cast_slice(nodes),
                count(nodes.len()),
                bytemuck::cast_slice(leaves),
                count(leaves.len()),
            ),
            Tree::Lean { nodes, order } => (
                bytemuck::cast_slice(nodes),
                count(nodes.len()),
                bytemuck::cast_slice(order),
                count(order.len()),
            ),
        }
    }

    /// Writes this hierarchy, built over `primitives` primitives in `mode` for the scene
    /// of `fingerprint`, to `file` (from its start).
    pub fn write_file(
        &self,
        file: &mut std::fs::File,
        fingerprint: &str,
        primitives: u64,
        mode: BuildMode,
    ) -> Result<(), String> {
        let fingerprint: [u8; 64] =
            fingerprint.as_bytes().try_into().map_err(|_| "a fingerprint is 64 hex digits".to_string())?;
        let trees = self.trees();
        let mut table = Vec::with_capacity(trees.len() * 4);
        let mut at = aligned((HEADER + 32 * trees.len()) as u64);
        for tree in &trees {
            let (nodes, node_count, leaves, leaf_count) = tree.arrays();
            table.extend([at, node_count]);
            at = aligned(at + nodes.len() as u64);
            table.extend([at, leaf_count]);
            at = aligned(at + leaves.len() as u64);
        }
        let mut hasher = Checksum::new();
        let mut out = std::io::BufWriter::with_capacity(1 << 20, &mut *file);
        let io = |e: std::io::Error| e.to_string();
        out.write_all(&[0u8; HEADER]).map_err(io)?;
        let mut written = HEADER as u64;
        let mut put =
            |bytes: &[u8], out: &mut std::io::BufWriter<&mut std::fs::File>| -> Result<(), String> {
                hasher.update(bytes);
                out.write_all(bytes).map_err(io)?;
                written += bytes.len() as u64;
                let pad = (aligned(written) - written) as usize;
                hasher.update(&[0u8; ALIGN as usize][..pad]);
                out.write_all(&[0u8; ALIGN as usize][..pad]).map_err(io)?;
                written += pad as u64;
                Ok(())
            };
        let table_bytes: Vec<u8> = table.iter().flat_map(|v| v.to_le_bytes()).collect();
        put(&table_bytes, &mut out)?;
        for tree in &trees {
            let (nodes, _, leaves, _) = tree.arrays();
            put(nodes, &mut out)?;
            put(leaves, &mut out)?;
        }
        out.flush().map_err(io)?;
        drop(out);
        let flags = if mode.compact { COMPACT } else { 0 }
            | if mode.quality == BuildQuality::Fast { FAST } else { 0 };
        let header = Header {
            flags,
            fingerprint,
            primitives,
            trees: trees.len() as u32,
            checksum: hasher.finish(),
            size: written,
        };
        file.rewind().map_err(io)?;
        file.write_all(&header.to_bytes()).map_err(io)
    }

    /// The hierarchy over `geometry` that the BVH file at `path` holds, when it was built
    /// for the scene of `fingerprint` and checks out (see the module docs); with the mode
    /// it was built in. The error says why the file cannot be used.
    pub fn read_file(
        path: &Path,
        geometry: &Geometry,
        fingerprint: &str,
    ) -> Result<(Bvh, BuildMode), String> {
        let (file, size) = crate::input::open(path)?;
        let map = Arc::new(crate::mapped::map(&file, size, path)?);
        let header = Header::parse(&map, fingerprint)?;
        let mode = header.mode();
        let primitives = crate::accel::built_primitives(geometry);
        if header.primitives != primitives {
            return Err(format!("built over {} primitives, the scene has {primitives}", header.primitives));
        }
        let table_end = HEADER as u64 + 32 * u64::from(header.trees);
        if table_end > size {
            return Err(format!("its table of {} trees is past its end", header.trees));
        }
        let entry = |i: u64| {
            u64::from_le_bytes(map[(HEADER as u64 + 8 * i) as usize..][..8].try_into().expect("8 bytes"))
        };
        let mut next = 0u32;
        let mut tree = |_: &super::Input| -> Result<Tree, String> {
            if next >= header.trees {
                return Err(format!("the scene needs more than its {} trees", header.trees));
            }
            let base = 4 * u64::from(next);
            next += 1;
            let (nodes, leaves) = ((entry(base), entry(base + 1)), (entry(base + 2), entry(base + 3)));
            Ok(match mode.compact {
                true => Tree::Lean {
                    nodes: Store::view(&map, nodes.0, nodes.1)?,
                    order: Store::view(&map, leaves.0, leaves.1)?,
                },
                false => Tree::Wide {
                    nodes: Store::view(&map, nodes.0, nodes.1)?,
                    leaves: Store::view(&map, leaves.0, leaves.1)?,
                },
            })
        };
        let bvh = Bvh::assemble(geometry, &mut tree)?;
        if next != header.trees {
            return Err(format!("it holds {} trees, the scene needs {next}", header.trees));
        }
        bvh.validate_structure(geometry).map_err(|e| format!("not a valid BVH of this scene: {e}"))?;
        Ok((bvh, mode))
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_checksum_is_the_same_in_pieces_of_any_size() {
        let bytes: Vec<u8> = (0..2 * super::CHECKSUM_CHUNK + 12345).map(|i| (i * 31 % 251) as u8).collect();
        let whole = super::checksum(&bytes);
        for piece in [1000, super::CHECKSUM_CHUNK - 1, super::CHECKSUM_CHUNK, 3 * super::CHECKSUM_CHUNK] {
            let mut c = super::Checksum::new();
            bytes.chunks(piece).for_each(|b| c.update(b));
            assert_eq!(c.finish(), whole, "{piece}");
        }
        assert_ne!(super::checksum(&bytes[1..]), whole);
    }
}
