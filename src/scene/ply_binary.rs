//! Binary PLY at memory speed: the common layout read straight into the mesh's arrays.
//!
//! The layout taken: `vertex` then `face` as the first two elements; every vertex property
//! a `float`; faces with one property, the `uchar` count and `int`/`uint` indices of
//! `vertex_indices`, every count 3 (a 13-byte record). Such a file is a header and two
//! arrays: the vertex array is read in parallel straight into the positions (records of
//! exactly `x y z`) or into one float array that is then gathered (records with normals,
//! texture coordinates or other floats); the face records are read in parallel blocks and
//! converted into triangles; coordinates (finite) and indices (in range) are validated in
//! the same parallel passes. Any other layout, or a face that is not a triangle, goes to the
//! general parser (`ply::parse_ply`). The data comes from a file (positioned reads, so the
//! file is never held in memory whole) or from bytes already in memory (an inflated
//! `.ply.gz`).

use super::ply::{header, Format, Property, Scalar, VertexLayout};
use crate::geometry::MeshArrays;
use crate::math::{Vec2, Vec3};
use crate::memory::{try_with_capacity, try_zeroed};
use rayon::prelude::*;

/// Where the data comes from: something read at byte offsets, from any thread.
pub(super) trait Source: Sync {
    /// Fills `buf` from byte `offset`; the caller checked that the data is long enough.
    fn read_at(&self, buf: &mut [u8], offset: u64) -> Result<(), String>;
}

impl Source for std::fs::File {
    fn read_at(&self, buf: &mut [u8], offset: u64) -> Result<(), String> {
        use std::os::unix::fs::FileExt;
        self.read_exact_at(buf, offset).map_err(|e| format!("cannot read: {}", crate::input::io_reason(&e)))
    }
}

impl Source for [u8] {
    fn read_at(&self, buf: &mut [u8], offset: u64) -> Result<(), String> {
        let at = offset as usize;
        buf.copy_from_slice(&self[at..at + buf.len()]);
        Ok(())
    }
}

/// Bytes read per parallel task.
const BLOCK_BYTES: usize = 1 << 20;
/// A face record: the `uchar` count and three 4-byte indices.
const FACE_BYTES: usize = 13;

/// The header's layout, when it is the one this path takes.
struct Layout {
    big: bool,
    body: u64,
    vertices: usize,
    /// Floats per vertex record.
    floats: usize,
    vertex: VertexLayout,
    faces: usize,
    signed: bool,
}

impl Layout {
    fn of(prefix: &[u8]) -> Option<Layout> {
        let (format, elements, body) = header(prefix).ok()?;
        let [v, f, ..] = elements.as_slice() else { return None };
        let all_floats = v.props.iter().all(|p| matches!(p, Property::Scalar(_, Scalar::F32)));
        let signed = match f.props.as_slice() {
            [Property::List(n, Scalar::U8, t)] if n == "vertex_indices" || n == "vertex_index" => match t {
                Scalar::I32 => true,
                Scalar::U32 => false,
                _ => return None,
            },
            _ => return None,
        };
        let big = match format {
            Format::Ascii => return None,
            Format::Little => false,
            Format::Big => true,
        };
        (v.name == "vertex" && f.name == "face" && all_floats).then_some(())?;
        Some(Layout {
            big,
            body: body as u64,
            vertices: v.count,
            floats: v.props.len(),
            vertex: VertexLayout::of(v)?,
            faces: f.count,
            signed,
        })
    }

    /// The bytes the two arrays take, if that is a number.
    fn bytes(&self) -> Option<u64> {
        let v = (self.vertices as u64).checked_mul(4 * self.floats as u64)?;
        v.checked_add((self.faces as u64).checked_mul(FACE_BYTES as u64)?)
    }
}

/// The mesh of a binary PLY of the common layout whose first `prefix` bytes (at least the
/// whole header, else `None`) and whole `size` come from `source`; `None` when the layout
/// is another or a face is not a triangle (then the general parser reads it and gives the
/// precise messages; an error here is one that parser would give too).
pub(super) fn read_binary_ply(
    source: &(impl Source + ?Sized),
    prefix: &[u8],
    size: u64,
) -> Result<Option<MeshArrays>, String> {
    let Some(layout) = Layout::of(prefix) else { return Ok(None) };
    if layout.bytes().is_none_or(|b| b > size.saturating_sub(layout.body)) || layout.faces == 0 {
        return Ok(None);
    }
    if layout.vertices > u32::MAX as usize {
        return Err(format!("{} vertices: more than a mesh of 32-bit indices can name", layout.vertices));
    }
    // Positions and triangles, and the records while they are gathered.
    let records = if layout.floats == 3 { 0 } else { 4 * layout.floats as u64 };
    let arrays = (layout.vertices as u64) * (12 + records) + (layout.faces as u64) * 12;
    crate::memory::check_budget(arrays, "the mesh")?;
    let (positions, normals, uvs) = read_vertices(source, &layout)?;
    let Some(triangles) = read_faces(source, &layout)? else { return Ok(None) };
    Ok(Some(MeshArrays { positions, triangles, normals, uvs }))
}

type Vertices = (Vec<Vec3>, Option<Vec<Vec3>>, Option<Vec<Vec2>>);

fn read_vertices(source: &(impl Source + ?Sized), layout: &Layout) -> Result<Vertices, String> {
    let n = layout.vertices;
    // One more position than read: MeshArrays::finish pads without reallocating.
    let mut positions: Vec<Vec3> = try_zeroed(n + 1, "the vertices")?;
    positions.truncate(n);
    let (mut normals, mut uvs) = (None, None);
    if layout.floats == 3 && layout.vertex.xyz == [0, 1, 2] {
        read_floats(source, layout.body, bytemuck::cast_slice_mut(&mut positions[..]), layout.big)?;
    } else {
        let mut records: Vec<f32> = try_zeroed(n * layout.floats, "the vertex records")?;
        read_floats(source, layout.body, &mut records, layout.big)?;
        let records = records.par_chunks_exact(layout.floats);
        let v = &layout.vertex;
        positions.par_iter_mut().zip(records.clone()).for_each(|(p, r)| *p = v.read(r).0);
        if v.normal.is_some() {
            let mut n3: Vec<Vec3> = try_with_capacity(n, "the normals")?;
            n3.par_extend(records.clone().map(|r| v.read(r).1.unwrap_or_default()));
            normals = Some(n3);
        }
        if v.uv.is_some() {
            let mut t: Vec<Vec2> = try_with_capacity(n, "the texture coordinates")?;
            t.par_extend(records.map(|r| v.read(r).2.unwrap_or_default()));
            uvs = Some(t);
        }
    }
    let per_block = BLOCK_BYTES / 12;
    let bad = positions.par_chunks(per_block).enumerate().filter_map(|(k, block)| {
        // All finite unless a coordinate is NaN or infinite: one branch-free pass a block.
        let finite = block.iter().fold(true, |ok, p| ok & p.is_finite());
        (!finite).then(|| k * per_block + block.iter().position(|p| !p.is_finite()).unwrap_or(0))
    });
    if let Some(i) = bad.min() {
        return Err(format!("vertex {i}: position is not finite"));
    }
    Ok((positions, normals, uvs))
}

/// Fills `out` with the floats stored from byte `offset`, in parallel blocks, swapping the
/// byte order of big-endian data.
fn read_floats(
    source: &(impl Source + ?Sized),
    offset: u64,
    out: &mut [f32],
    big: bool,
) -> Result<(), String> {
    out.par_chunks_mut(BLOCK_BYTES / 4).enumerate().try_for_each(|(k, block)| {
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(block);
        source.read_at(bytes, offset + (k * BLOCK_BYTES) as u64)?;
        if big {
            block.iter_mut().for_each(|x| *x = f32::from_bits(x.to_bits().swap_bytes()));
        }
        Ok(())
    })
}

/// The triangles of the face records, read in parallel blocks; `None` when a face is not a
/// triangle. An index out of range is the error of the first face that has one.
fn read_faces(source: &(impl Source + ?Sized), layout: &Layout) -> Result<Option<Vec<[u32; 3]>>, String> {
    let start = layout.body + (layout.vertices * layout.floats * 4) as u64;
    let per_block = BLOCK_BYTES / FACE_BYTES;
    let mut triangles: Vec<[u32; 3]> = try_zeroed(layout.faces, "the faces")?;
    // Indices read as u32: a negative `int` reads as 2³¹ or more, so one comparison with
    // `limit` checks both ends.
    let limit = if layout.signed { layout.vertices.min(1 << 31) } else { layout.vertices } as u64;
    let index = |r: &[u8]| {
        let b = [r[0], r[1], r[2], r[3]];
        if layout.big {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        }
    };
    let first_bad = triangles
        .par_chunks_mut(per_block)
        .enumerate()
        .map(|(k, out)| -> Result<Option<usize>, String> {
            let mut bytes = vec![0u8; out.len() * FACE_BYTES];
            source.read_at(&mut bytes, start + (k * per_block * FACE_BYTES) as u64)?;
            let mut good = true;
            for (t, r) in out.iter_mut().zip(bytes.chunks_exact(FACE_BYTES)) {
                *t = [index(&r[1..]), index(&r[5..]), index(&r[9..])];
                good &= r[0] == 3 && t.iter().all(|&v| (v as u64) < limit);
            }
            Ok((!good).then(|| {
                let bad = |(t, r): (&[u32; 3], &[u8])| r[0] != 3 || t.iter().any(|&v| v as u64 >= limit);
                k * per_block + out.iter().zip(bytes.chunks_exact(FACE_BYTES)).position(bad).unwrap_or(0)
            }))
        })
        .try_reduce(|| None, |a, b| Ok(a.into_iter().chain(b).min()))?;
    let Some(i) = first_bad else { return Ok(Some(triangles)) };
    let at = start as usize + i * FACE_BYTES;
    let mut record = [0u8; FACE_BYTES];
    source.read_at(&mut record, at as u64)?;
    if record[0] != 3 {
        return Ok(None);
    }
    let bad = [1, 5, 9].map(|o| index(&record[o..])).into_iter().find(|&v| v as u64 >= limit).unwrap_or(0);
    let value = if layout.signed { bad as i32 as i64 } else { bad as i64 };
    Err(format!("face {i}: vertex index {value} out of range ({} vertices)", layout.vertices))
}

#[cfg(test)]
mod tests {
    use super::super::ply::parse_ply_records;
    use super::*;

    /// A binary PLY of `n` vertices on a line and `n − 2` fan triangles, with `extra`
    /// floats per vertex after x y z (normals when 3).
    fn fan(n: u32, big: bool, extra: usize, signed: bool) -> Vec<u8> {
        let order = if big { "binary_big_endian" } else { "binary_little_endian" };
        let names = ["nx", "ny", "nz", "w"];
        let props: String = names[..extra].iter().map(|p| format!("property float {p}\n")).collect();
        let index = if signed { "int" } else { "uint" };
        let mut out = format!(
            "ply\nformat {order} 1.0\ncomment a fan\nelement vertex {n}\nproperty float x\n\
             property float y\nproperty float z\n{props}element face {}\n\
             property list uchar {index} vertex_indices\nend_header\n",
            n - 2
        )
        .into_bytes();
        let f = |v: f32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
        for i in 0..n {
            for c in [i as f32, (i % 7) as f32, 0.5].into_iter().chain((0..extra).map(|e| e as f32 / 3.0)) {
                out.extend(f(c));
            }
        }
        for i in 1..n - 1 {
            out.push(3);
            for k in [0, i, i + 1] {
                out.extend(if big { k.to_be_bytes() } else { k.to_le_bytes() });
            }
        }
        out
    }

    fn fast(data: &[u8]) -> Result<Option<MeshArrays>, String> {
        read_binary_ply(data, data, data.len() as u64)
    }

    #[test]
    fn the_fast_path_reads_what_the_general_parser_reads() {
        // Blocks of 1 MiB: 200,000 vertices and faces span several, in both arrays.
        for (n, big, extra, signed) in
            [(200_000, false, 0, true), (200_000, true, 3, false), (5, false, 4, true)]
        {
            let data = fan(n, big, extra, signed);
            let m = fast(&data).unwrap().expect("the fast path took the file");
            assert_eq!(m, parse_ply_records(&data).unwrap(), "{n} {big} {extra}");
            assert_eq!(m.normals.is_some(), extra >= 3);
            assert_eq!(m.triangles.len(), n as usize - 2);
        }
    }

    #[test]
    fn other_layouts_go_to_the_general_parser() {
        let data = fan(6, false, 0, true);
        let text = String::from_utf8_lossy(&data).into_owned();
        let header_end = text.find("end_header").unwrap();
        // A quad among the faces; an ASCII file; a truncated file; a header beyond the prefix.
        let mut quad = data.clone();
        let first_face = data.len() - 4 * FACE_BYTES;
        quad[first_face] = 4;
        assert!(fast(&quad).unwrap().is_none());
        let ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
            property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
            0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
        assert!(fast(ascii.as_bytes()).unwrap().is_none());
        assert!(fast(&data[..data.len() - 1]).unwrap().is_none());
        assert!(read_binary_ply(&data[..], &data[..header_end], data.len() as u64).unwrap().is_none());
    }

    #[test]
    fn bad_values_are_the_general_parsers_errors() {
        let data = fan(6, false, 0, true);
        let mut nan = data.clone();
        let body = String::from_utf8_lossy(&data).find("end_header\n").unwrap() + 11;
        nan[body + 12 * 2..body + 12 * 2 + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        assert_eq!(fast(&nan).unwrap_err(), "vertex 2: position is not finite");
        let mut far = data.clone();
        let last = data.len() - 4;
        far[last..].copy_from_slice(&9i32.to_le_bytes());
        assert_eq!(fast(&far).unwrap_err(), "face 3: vertex index 9 out of range (6 vertices)");
        far[last..].copy_from_slice(&(-1i32).to_le_bytes());
        assert_eq!(fast(&far).unwrap_err(), "face 3: vertex index -1 out of range (6 vertices)");
        assert!(parse_ply_records(&far)
            .unwrap_err()
            .contains("face 3: vertex index -1 out of range (6 vertices)"));
    }
}
