//! The fast path for OBJ meshes: the plain subset large scanned and exported meshes use,
//! parsed in parallel over line-aligned chunks of the file.
//!
//! The subset: `v x y z` (exactly three numbers), `vn` (three), `vt` (two; a third is
//! ignored, as tobj does), `f` with three or more corners in one of the forms `v`, `v/t`,
//! `v//n`, `v/t/n` with positive 1-based indices where `t` and `n`, when given, equal `v`
//! (one index for all three arrays), and `o`, `g`, `s`, `usemtl NAME`, `mtllib NAMES`,
//! comments and blank lines. Any other line, a relative or out-of-range index, a number that
//! does not parse or is not finite, text that is not UTF-8, corners that name normals or
//! texture coordinates in some faces but not others, or attribute arrays not as long as the
//! positions: the file is handed to the general (tobj) path instead, which either reads it
//! or gives the error. So the fast path only ever accepts files the general path reads to
//! the same triangles: the same corners, normals and texture coordinates per triangle, in
//! the same order (the vertex arrays themselves keep the file's order and every vertex,
//! where tobj keeps the referenced ones in order of first use).

use crate::geometry::MeshArrays;
use crate::math::{Vec2, Vec3};
use rayon::prelude::*;
use std::ops::Range;

/// Chunks are at least this long, so a small file is one chunk.
const MIN_CHUNK_BYTES: usize = 1 << 18;

/// A chunk's parser reports the bytes it is done with in stretches of this many.
const DONE_BYTES: usize = 16 << 20;

/// What a parser calls with each stretch of its input it has read and will not read again
/// (so the pages of a mapped file can leave memory as the parse goes: `Mapped::release`).
pub type Done<'a> = &'a (dyn Fn(Range<usize>) + Sync);

/// Why the fast path does not give a mesh.
enum Stop {
    /// The file is outside the subset: use the general path.
    General,
    OutOfMemory(String),
}

impl From<String> for Stop {
    fn from(message: String) -> Stop {
        Stop::OutOfMemory(message)
    }
}

/// Which corners name a normal (or a texture coordinate): some do, some do not.
#[derive(Clone, Copy, Default)]
struct Seen {
    with: bool,
    without: bool,
}

impl Seen {
    fn add(&mut self, present: bool) {
        self.with |= present;
        self.without |= !present;
    }

    fn merge(self, other: Seen) -> Seen {
        Seen { with: self.with || other.with, without: self.without || other.without }
    }
}

/// What one chunk of lines holds; `triangles` use the file's (absolute) vertex numbers.
#[derive(Default)]
struct Chunk {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    triangles: Vec<[u32; 3]>,
    corner_normals: Seen,
    corner_uvs: Seen,
    /// Byte offsets in the file of the chunk's last `f` line and last `o`/`g` line.
    last_face: Option<usize>,
    last_group: Option<usize>,
    material_libraries: Vec<String>,
}

/// Parses `data` as the plain OBJ subset into one mesh and the names its `mtllib` lines
/// give, telling `done` what it has read; `Ok(None)` when the file is outside the subset
/// (the general path reads it then). Errors are only a lack of memory.
pub fn parse_simple_obj(data: &[u8], done: Done) -> Result<Option<(MeshArrays, Vec<String>)>, String> {
    match parse(data, done) {
        Ok(found) => Ok(Some(found)),
        Err(Stop::General) => Ok(None),
        Err(Stop::OutOfMemory(message)) => Err(message),
    }
}

fn parse(data: &[u8], done: Done) -> Result<(MeshArrays, Vec<String>), Stop> {
    let chunks = line_aligned_chunks(data, rayon::current_num_threads() * 4);
    let parts: Vec<Chunk> = chunks
        .par_iter()
        .map(|&(start, end)| {
            let text = std::str::from_utf8(&data[start..end]).map_err(|_| Stop::General)?;
            parse_chunk(text, start, done)
        })
        .collect::<Result<_, _>>()?;
    assemble(parts)
}

/// Splits `data` into about `pieces` ranges (none shorter than [`MIN_CHUNK_BYTES`] unless
/// it is the whole file), each ending just after a line break or at the end.
fn line_aligned_chunks(data: &[u8], pieces: usize) -> Vec<(usize, usize)> {
    let pieces = pieces.clamp(1, (data.len() / MIN_CHUNK_BYTES).max(1));
    let mut ranges = Vec::with_capacity(pieces);
    let mut start = 0;
    for k in 1..=pieces {
        let target = (data.len() * k / pieces).max(start);
        let end = match data[target..].iter().position(|&b| b == b'\n') {
            Some(i) if k < pieces => target + i + 1,
            _ => data.len(),
        };
        if end > start {
            ranges.push((start, end));
        }
        start = end;
    }
    ranges
}

/// Parses the lines of one chunk, which starts at byte `offset` of the file, telling
/// `done` what it has read every [`DONE_BYTES`].
fn parse_chunk(text: &str, offset: usize, done: Done) -> Result<Chunk, Stop> {
    let mut c = Chunk::default();
    let (mut at, mut reported) = (offset, offset);
    for line in text.split_inclusive('\n') {
        let line_start = at;
        at += line.len();
        if line_start - reported >= DONE_BYTES {
            done(reported..line_start);
            reported = line_start;
        }
        // The lines of large meshes: `v x y z` and `f a b c` (plain indices), read word by
        // word over the bytes; anything else goes through the general match below.
        if let Some(done) = plain_line(line, &mut c) {
            done?;
            if line.as_bytes()[0] == b'f' {
                c.last_face = Some(line_start);
            }
            continue;
        }
        let mut words = line.split_ascii_whitespace();
        let Some(keyword) = words.next() else { continue };
        match keyword {
            "v" => {
                let p = floats::<3>(&mut words)?;
                if words.next().is_some() {
                    return Err(Stop::General);
                }
                push(&mut c.positions, Vec3::from_array(p))?;
            }
            "vn" => push(&mut c.normals, Vec3::from_array(floats::<3>(&mut words)?))?,
            "vt" => push(&mut c.uvs, Vec2::from_array(floats::<2>(&mut words)?))?,
            "f" => {
                face(words, &mut c)?;
                c.last_face = Some(line_start);
            }
            "o" | "g" => c.last_group = Some(line_start),
            "s" => {}
            "usemtl" if words.next().is_some() => {}
            "mtllib" if line.trim_start().as_bytes().get(6) == Some(&b' ') => {
                for name in words {
                    push(&mut c.material_libraries, name.to_string())?;
                }
            }
            comment if comment.starts_with('#') => {}
            _ => return Err(Stop::General),
        }
    }
    Ok(c)
}

/// A `v` line of three numbers or an `f` line of plain indices (no `/`), read into `c`;
/// `None` for any other line (left to the general match, which gives the same result).
fn plain_line(line: &str, c: &mut Chunk) -> Option<Result<(), Stop>> {
    let bytes = line.as_bytes();
    let kind = match bytes {
        [b'v', b' ', ..] => b'v',
        [b'f', b' ', ..] if !bytes.contains(&b'/') => b'f',
        _ => return None,
    };
    // The words after the keyword: byte ranges between ASCII whitespace.
    let mut words = [(0, 0); 4];
    let (mut n, mut at) = (0, 2);
    while at < bytes.len() {
        while at < bytes.len() && bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        let start = at;
        while at < bytes.len() && !bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        if at > start {
            if n == 4 {
                return None;
            }
            words[n] = (start, at);
            n += 1;
        }
    }
    let word = |k: usize| &line[words[k].0..words[k].1];
    Some(match (kind, n) {
        (b'v', 3) => {
            floats::<3>(&mut (0..3).map(word)).and_then(|p| push(&mut c.positions, Vec3::from_array(p)))
        }
        (b'f', 3) => (|| {
            let t = [corner(word(0), c)?, corner(word(1), c)?, corner(word(2), c)?];
            push(&mut c.triangles, t)
        })(),
        _ => return None,
    })
}

/// The next `N` words as finite numbers.
fn floats<'a, const N: usize>(words: &mut impl Iterator<Item = &'a str>) -> Result<[f32; N], Stop> {
    let mut out = [0.0; N];
    for x in &mut out {
        *x = words
            .next()
            .and_then(|w| w.parse::<f32>().ok())
            .filter(|x| x.is_finite())
            .ok_or(Stop::General)?;
    }
    Ok(out)
}

/// One `f` line: its corners fanned into triangles `(0, i, i + 1)`, as tobj does.
fn face<'a>(words: impl Iterator<Item = &'a str>, c: &mut Chunk) -> Result<(), Stop> {
    let (mut first, mut previous, mut count) = (0, 0, 0);
    for word in words {
        let k = corner(word, c)?;
        match count {
            0 => first = k,
            1 => {}
            _ => push(&mut c.triangles, [first, previous, k])?,
        }
        previous = k;
        count += 1;
    }
    if count < 3 {
        return Err(Stop::General);
    }
    Ok(())
}

/// One corner `v`, `v/t`, `v//n` or `v/t/n`: the 0-based vertex it names.
fn corner(word: &str, c: &mut Chunk) -> Result<u32, Stop> {
    if !word.contains('/') {
        c.corner_uvs.add(false);
        c.corner_normals.add(false);
        return index(Some(word));
    }
    let mut parts = word.split('/');
    let v = index(parts.next())?;
    let (t, n) = (parts.next(), parts.next());
    if parts.next().is_some() {
        return Err(Stop::General);
    }
    let t = match (t, n) {
        (None, _) | (Some(""), Some(_)) => None,
        (t, _) => Some(index(t)?),
    };
    let n = n.map(|n| index(Some(n))).transpose()?;
    if t.is_some_and(|t| t != v) || n.is_some_and(|n| n != v) {
        return Err(Stop::General);
    }
    c.corner_uvs.add(t.is_some());
    c.corner_normals.add(n.is_some());
    Ok(v)
}

/// A positive 1-based index written in decimal digits (at most 10), as 0-based.
fn index(word: Option<&str>) -> Result<u32, Stop> {
    let word = word.map(str::as_bytes).filter(|w| (1..=10).contains(&w.len())).ok_or(Stop::General)?;
    let mut k = 0u64;
    for &b in word {
        if !b.is_ascii_digit() {
            return Err(Stop::General);
        }
        k = k * 10 + u64::from(b - b'0');
    }
    match u32::try_from(k) {
        Ok(k) if k >= 1 => Ok(k - 1),
        _ => Err(Stop::General),
    }
}

/// Appends `x`, growing `v` fallibly.
fn push<T>(v: &mut Vec<T>, x: T) -> Result<(), Stop> {
    if crate::memory::try_push(v, x) {
        Ok(())
    } else {
        Err(Stop::OutOfMemory("out of memory reading the OBJ".into()))
    }
}

/// Joins the chunks into one mesh, or hands the file to the general path where the
/// subset's conditions fail across chunks.
fn assemble(mut parts: Vec<Chunk>) -> Result<(MeshArrays, Vec<String>), Stop> {
    let total = |f: fn(&Chunk) -> usize| parts.iter().map(f).sum::<usize>();
    let (n_pos, n_tri) = (total(|c| c.positions.len()), total(|c| c.triangles.len()));
    let corner_normals = parts.iter().fold(Seen::default(), |s, c| s.merge(c.corner_normals));
    let corner_uvs = parts.iter().fold(Seen::default(), |s, c| s.merge(c.corner_uvs));
    let last_face = parts.iter().filter_map(|c| c.last_face).max();
    let last_group = parts.iter().filter_map(|c| c.last_group).max();
    // tobj drops normals and texture coordinates when any object has none; the object
    // an `o`/`g` line opens after the last face is empty, so it has none.
    let empty_last_object = last_group > last_face;
    let with_normals = corner_normals.with && !empty_last_object;
    let with_uvs = corner_uvs.with && !empty_last_object;
    let mixed = (corner_normals.with && corner_normals.without) || (corner_uvs.with && corner_uvs.without);
    let short = (with_normals && total(|c| c.normals.len()) != n_pos)
        || (with_uvs && total(|c| c.uvs.len()) != n_pos);
    if n_tri == 0 || mixed || short {
        return Err(Stop::General);
    }
    let mesh = MeshArrays {
        // One more position than read: MeshArrays::finish pads without reallocating.
        positions: joined(&mut parts, |c| &mut c.positions, 1, "the OBJ's vertices")?,
        triangles: joined(&mut parts, |c| &mut c.triangles, 0, "the OBJ's triangles")?,
        normals: match with_normals {
            true => Some(joined(&mut parts, |c| &mut c.normals, 0, "the OBJ's normals")?),
            false => None,
        },
        uvs: match with_uvs {
            true => Some(joined(&mut parts, |c| &mut c.uvs, 0, "the OBJ's texture coordinates")?),
            false => None,
        },
    };
    let libraries = parts.into_iter().flat_map(|c| c.material_libraries).collect();
    let out_of_range = |t: &[[u32; 3]]| t.iter().flatten().any(|&k| k as usize >= n_pos);
    if mesh.triangles.par_chunks(1 << 16).any(out_of_range) {
        return Err(Stop::General);
    }
    Ok((mesh, libraries))
}

/// The chunks' arrays `of` one after the other in one array (with room for `spare` more
/// items), copied in parallel; each chunk's array is freed once it is copied.
fn joined<T: Copy + Send + Sync + bytemuck::Zeroable>(
    parts: &mut [Chunk],
    of: fn(&mut Chunk) -> &mut Vec<T>,
    spare: usize,
    what: &str,
) -> Result<Vec<T>, String> {
    let total = parts.iter_mut().map(|c| of(c).len()).sum::<usize>();
    let mut out = crate::memory::try_zeroed(total + spare, what)?;
    out.truncate(total);
    let mut rest = &mut out[..];
    let mut pieces = Vec::with_capacity(parts.len());
    for c in parts {
        let from = std::mem::take(of(c));
        let (piece, tail) = rest.split_at_mut(from.len());
        pieces.push((piece, from));
        rest = tail;
    }
    pieces.into_par_iter().for_each(|(piece, from)| piece.copy_from_slice(&from));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_cover_the_file_and_end_at_line_breaks() {
        let line = b"v 1 2 3\n";
        let data: Vec<u8> = line.iter().copied().cycle().take(line.len() * 200_000).collect();
        let chunks = line_aligned_chunks(&data, 7);
        assert_eq!(chunks.len(), 6, "{chunks:?}"); // 1.6 MB in chunks of at least 256 KiB
        assert_eq!(chunks[0].0, 0);
        assert_eq!(chunks.last().unwrap().1, data.len());
        for w in chunks.windows(2) {
            assert_eq!(w[0].1, w[1].0);
            assert_eq!(data[w[0].1 - 1], b'\n');
        }
        assert_eq!(line_aligned_chunks(b"", 4), Vec::<(usize, usize)>::new());
        assert_eq!(line_aligned_chunks(b"v 1 2 3", 4), vec![(0, 7)]);
    }

    #[test]
    fn the_plain_subset_is_read_and_everything_else_goes_to_the_general_path() {
        let (mesh, libs) = parse_simple_obj(
            b"# c\nmtllib a.mtl b.mtl\no x\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\n\
              usemtl m\ns 1\nf 1//1 2//2 3//3 4//4\r\n",
            &|_| (),
        )
        .unwrap()
        .unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(mesh.normals.unwrap().len(), 4);
        assert_eq!(libs, ["a.mtl", "b.mtl"]);
        let general: &[&[u8]] = &[
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n", // relative
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",    // out of range
            b"v 0 0 0 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",  // w
            b"v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",  // not finite
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n", // separate normal index
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",      // a line
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2 3\n", // other keywords
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\n",             // no faces
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# \xff\n", // not UTF-8
        ];
        for data in general {
            assert!(parse_simple_obj(data, &|_| ()).unwrap().is_none(), "{}", String::from_utf8_lossy(data));
        }
    }

    #[test]
    fn an_empty_object_at_the_end_drops_the_normals_as_tobj_does() {
        let data = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3\ng tail\n";
        let (mesh, _) = parse_simple_obj(data, &|_| ()).unwrap().unwrap();
        assert_eq!(mesh.normals, None);
    }
}
