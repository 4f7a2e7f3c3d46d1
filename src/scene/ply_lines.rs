//! The streaming path for ASCII PLY: records parsed line by line while the data is still
//! arriving (a `.ply.gz` inflates on another thread meanwhile, see `mesh_file`).
//!
//! It takes the layout scanned meshes use: a `vertex` element of scalar properties, then a
//! `face` element whose only property is the `vertex_indices` (or `vertex_index`) list, one
//! record per line. Values are read exactly as the general parser reads them (`f64`, then
//! `f32` for vertex values; indices integral and in range). Any other layout, a record that
//! is not one line, a value that does not parse, a position that is not finite or data that
//! ends early: the path gives up, and the general parser reads the whole data (and gives
//! the error, if there is one). So this path only ever yields the mesh the general parser
//! would.

use super::ply::{header, vertex_index, ElementDef, Format, Property, VertexLayout};
use crate::geometry::MeshArrays;
use crate::math::{Vec2, Vec3};
use crate::memory::try_push;

enum State {
    /// Waiting for the whole header.
    Header,
    Records {
        layout: VertexLayout,
        /// Values in a vertex line.
        props: usize,
        vertices: usize,
        faces: usize,
        normals: Vec<Vec3>,
        uvs: Vec<Vec2>,
    },
    GaveUp,
}

/// A PLY parse fed the file's growing first bytes, one block at a time.
pub struct PlyLines {
    state: State,
    mesh: MeshArrays,
    /// How far the data has been parsed (whole lines only).
    parsed: usize,
    /// How far the data has been searched (for the header's end, then for line breaks),
    /// so each byte is searched once however the data arrives.
    searched: usize,
    /// Faces read so far.
    faces_read: usize,
    /// One vertex line's values.
    values: Vec<f32>,
    polygon: Vec<u32>,
}

impl Default for PlyLines {
    fn default() -> PlyLines {
        PlyLines::new()
    }
}

impl PlyLines {
    pub fn new() -> PlyLines {
        PlyLines {
            state: State::Header,
            mesh: MeshArrays::default(),
            parsed: 0,
            searched: 0,
            faces_read: 0,
            values: Vec::new(),
            polygon: Vec::new(),
        }
    }

    /// Parses the whole lines of `data` (the file's first bytes; each call's data extends
    /// the previous call's) beyond those parsed before; with `last`, the rest too.
    pub fn feed(&mut self, data: &[u8], last: bool) {
        let new = self.searched;
        self.searched = data.len();
        if matches!(self.state, State::Header) {
            // "end_header" and the line break after it, found in the bytes not yet searched
            // (a word may straddle the previous end).
            let from = new.saturating_sub(10);
            let Some(end) = data[from..].windows(10).position(|w| w == b"end_header").map(|i| from + i)
            else {
                self.give_up_if(last);
                return;
            };
            // The line break after it (header() skips "\r\n" or "\n") must have arrived.
            if !last && data.len() < end + 12 {
                self.searched = end;
                return;
            }
            match header(data).ok().and_then(|(format, elements, body)| layout(format, &elements, body)) {
                Some((state, body)) => {
                    self.state = state;
                    self.parsed = body;
                }
                None => self.state = State::GaveUp,
            }
        }
        if matches!(self.state, State::GaveUp) {
            return;
        }
        let from = new.max(self.parsed);
        let end = match data[from..].iter().rposition(|&b| b == b'\n') {
            _ if last => data.len(),
            Some(i) => from + i + 1,
            None => return,
        };
        if end <= self.parsed {
            return;
        }
        let fed = std::str::from_utf8(&data[self.parsed..end]).ok().map(|text| self.lines(text));
        self.parsed = end;
        if fed != Some(true) {
            self.state = State::GaveUp;
        }
    }

    fn give_up_if(&mut self, last: bool) {
        if last {
            self.state = State::GaveUp;
        }
    }

    /// Reads the records on `text`'s lines; false where this path gives up.
    fn lines(&mut self, text: &str) -> bool {
        let State::Records { layout, props, vertices, faces, normals, uvs } = &mut self.state else {
            return false;
        };
        for line in text.split('\n') {
            let mut words = line.split_ascii_whitespace().peekable();
            if words.peek().is_none() {
                continue;
            }
            if self.mesh.positions.len() < *vertices {
                self.values.clear();
                for w in words {
                    match w.parse::<f64>() {
                        Ok(x) if self.values.len() < *props => self.values.push(x as f32),
                        _ => return false,
                    }
                }
                if self.values.len() != *props {
                    return false;
                }
                let (p, normal, uv) = layout.read(&self.values);
                if !p.is_finite() || !try_push(&mut self.mesh.positions, p) {
                    return false;
                }
                if normal.is_some_and(|n| !try_push(normals, n)) || uv.is_some_and(|t| !try_push(uvs, t)) {
                    return false;
                }
            } else if self.faces_read < *faces {
                if !face(words, *vertices, &mut self.polygon, &mut self.mesh.triangles) {
                    return false;
                }
                self.faces_read += 1;
            } else {
                // The general parser ignores what follows the last record too.
                break;
            }
        }
        true
    }

    /// The mesh, if this path read every record.
    pub fn finish(self) -> Option<MeshArrays> {
        let State::Records { layout, vertices, faces, normals, uvs, .. } = self.state else { return None };
        let mut mesh = self.mesh;
        if mesh.positions.len() != vertices || self.faces_read != faces || mesh.triangles.is_empty() {
            return None;
        }
        mesh.normals = layout.normal.map(|_| normals);
        mesh.uvs = layout.uv.map(|_| uvs);
        Some(mesh)
    }
}

/// One face line: its count, then that many vertex indices, fanned into `triangles`.
fn face<'a>(
    mut words: impl Iterator<Item = &'a str>,
    vertices: usize,
    polygon: &mut Vec<u32>,
    triangles: &mut Vec<[u32; 3]>,
) -> bool {
    let Some(Ok(n)) = words.next().map(str::parse::<u32>) else { return false };
    polygon.clear();
    for w in words {
        match index(w, vertices) {
            Some(v) if polygon.len() < n as usize => {
                if !try_push(polygon, v) {
                    return false;
                }
            }
            _ => return false,
        }
    }
    let p = &polygon[..];
    p.len() == n as usize
        && (1..p.len().saturating_sub(1)).all(|j| try_push(triangles, [p[0], p[j], p[j + 1]]))
}

/// A vertex index word as the general parser reads it (an `f64`, integral and below
/// `vertices`), with a quick path for the plain decimal digits nearly every file has (at
/// most 9 digits: exact in `u32`).
fn index(word: &str, vertices: usize) -> Option<u32> {
    if word.len() <= 9 && word.bytes().all(|b| b.is_ascii_digit()) {
        let k = word.bytes().fold(0u32, |k, b| 10 * k + u32::from(b - b'0'));
        return ((k as usize) < vertices).then_some(k);
    }
    vertex_index(word.parse::<f64>().ok()?, vertices)
}

/// The records' state for the layout this path takes, and where the body starts.
fn layout(format: Format, elements: &[ElementDef], body: usize) -> Option<(State, usize)> {
    let [vertex, face] = elements else { return None };
    let scalars = vertex.props.iter().all(|p| matches!(p, Property::Scalar(..)));
    let indices = matches!(face.props.as_slice(),
        [Property::List(n, _, _)] if n == "vertex_indices" || n == "vertex_index");
    if format != Format::Ascii || vertex.name != "vertex" || face.name != "face" || !scalars || !indices {
        return None;
    }
    let state = State::Records {
        layout: VertexLayout::of(vertex)?,
        props: vertex.props.len(),
        vertices: vertex.count,
        faces: face.count,
        normals: Vec::new(),
        uvs: Vec::new(),
    };
    Some((state, body))
}

#[cfg(test)]
mod tests {
    use super::super::ply::parse_ply;
    use super::*;

    const SQUARE: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
        property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty float u\n\
        property float v\nelement face 2\nproperty list uchar int vertex_indices\nend_header\r\n\
        0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n4 0 1 2 3\n3 0 2 3\ntrailing\n";

    /// Feeds `data` in blocks of `block` bytes.
    fn streamed(data: &[u8], block: usize) -> Option<MeshArrays> {
        let mut lines = PlyLines::new();
        let mut end = 0;
        while end < data.len() {
            end = (end + block).min(data.len());
            lines.feed(&data[..end], false);
        }
        lines.feed(data, true);
        lines.finish()
    }

    #[test]
    fn any_split_into_blocks_gives_the_general_parsers_mesh() {
        let general = parse_ply(SQUARE.as_bytes()).unwrap();
        assert_eq!(general.triangles.len(), 3);
        for block in [1, 2, 7, 64, 10_000] {
            assert_eq!(streamed(SQUARE.as_bytes(), block).as_ref(), Some(&general), "blocks of {block}");
        }
    }

    #[test]
    fn other_layouts_and_broken_records_are_left_to_the_general_parser() {
        let cases = [
            SQUARE.replace("0 1 0 0 0 1 0 1\n", "0 1 0 0 0 1 0\n1\n"), // a record over two lines
            SQUARE.replace("3 0 2 3", "3 0 2 4"),                      // index out of range
            SQUARE.replace("1 1 0 0", "1 nan 0 0"),                    // not finite
            SQUARE.replace("element face 2", "element face 3"),        // data ends early
            SQUARE.replace("format ascii", "format binary_little_endian"),
            SQUARE.replace(
                "property list uchar int vertex_indices",
                "property uchar flag\nproperty list uchar int vertex_indices",
            ),
            SQUARE.replace("end_header", "end_heade"),
        ];
        for case in &cases {
            assert_eq!(streamed(case.as_bytes(), 5), None, "{case}");
        }
    }
}
