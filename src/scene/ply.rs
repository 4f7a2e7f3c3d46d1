//! Stanford PLY meshes: ASCII and binary (both byte orders), optionally gzip-compressed.
//!
//! The `vertex` element gives positions (`x y z`) and, when present, normals
//! (`nx ny nz`) and texture coordinates (`u v`, `s t` or `texture_u texture_v`); the
//! `face` element's list (`vertex_indices` or `vertex_index`) gives polygons, fanned
//! into triangles. Other elements and properties are skipped. Counts in the header are
//! checked against the data before anything is allocated for them.

use crate::geometry::MeshArrays;
use crate::math::{Vec2, Vec3};
use crate::memory::{try_grow, try_with_capacity};

/// A scalar type of the format.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(word: &str) -> Option<Scalar> {
        Some(match word {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

#[derive(Clone, Debug)]
pub(super) enum Property {
    Scalar(String, Scalar),
    /// A list: its count type and item type.
    List(String, Scalar, Scalar),
}

#[derive(Clone, Debug)]
pub(super) struct ElementDef {
    pub(super) name: String,
    pub(super) count: usize,
    pub(super) props: Vec<Property>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Format {
    Ascii,
    Little,
    Big,
}

/// Reads values from the body, ASCII words or binary numbers.
enum Body<'a> {
    Ascii(std::str::SplitAsciiWhitespace<'a>),
    Binary { bytes: &'a [u8], at: usize, big: bool },
}

impl Body<'_> {
    fn read(&mut self, s: Scalar) -> Result<f64, String> {
        match self {
            Body::Ascii(words) => {
                let w = words.next().ok_or("unexpected end of data")?;
                w.parse::<f64>().map_err(|_| format!("\"{w}\" is not a number"))
            }
            Body::Binary { bytes, at, big } => {
                let n = s.size();
                let b = bytes.get(*at..*at + n).ok_or("unexpected end of data")?;
                *at += n;
                let mut raw = [0u8; 8];
                raw[..n].copy_from_slice(b);
                if *big {
                    raw[..n].reverse();
                }
                Ok(match s {
                    Scalar::I8 => raw[0] as i8 as f64,
                    Scalar::U8 => raw[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([raw[0], raw[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([raw[0], raw[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([raw[0], raw[1], raw[2], raw[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([raw[0], raw[1], raw[2], raw[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([raw[0], raw[1], raw[2], raw[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(raw),
                })
            }
        }
    }

    /// An upper bound on how many more records of at least `min_bytes` (binary) or
    /// `words` values (ASCII, from the `ascii_len` bytes of the body: a word and its
    /// separator take at least 2) can follow: a header that claims more is refused
    /// before anything is allocated for it.
    fn room(&self, min_bytes: usize, words: usize, ascii_len: usize) -> usize {
        match self {
            Body::Ascii(_) => ascii_len / (2 * words.max(1)),
            Body::Binary { bytes, at, .. } => (bytes.len() - at) / min_bytes.max(1),
        }
    }
}

/// Parses the header; returns the format, the elements and where the body starts.
pub(super) fn header(data: &[u8]) -> Result<(Format, Vec<ElementDef>, usize), String> {
    let end = data.windows(10).position(|w| w == b"end_header").ok_or("not a PLY file (no end_header)")?;
    let text = std::str::from_utf8(&data[..end]).map_err(|_| "the header is not ASCII text")?;
    let mut body = end + 10;
    // The header ends with one line break (\n or \r\n).
    if data.get(body) == Some(&b'\r') {
        body += 1;
    }
    if data.get(body) == Some(&b'\n') {
        body += 1;
    }
    let mut lines = text.lines().enumerate();
    if lines.next().map(|(_, l)| l.trim()) != Some("ply") {
        return Err("not a PLY file (it must start with \"ply\")".to_string());
    }
    let mut format = None;
    let mut elements: Vec<ElementDef> = Vec::new();
    for (i, line) in lines {
        let at = |m: String| format!("header line {}: {m}", i + 1);
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, _version] => {
                format = Some(match *f {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Little,
                    "binary_big_endian" => Format::Big,
                    other => return Err(at(format!("unknown format \"{other}\""))),
                })
            }
            ["element", name, count] => {
                let count = count.parse().map_err(|_| at(format!("bad element count \"{count}\"")))?;
                elements.push(ElementDef { name: name.to_string(), count, props: Vec::new() });
            }
            ["property", "list", c, t, name] => {
                let (c, t) = (Scalar::parse(c), Scalar::parse(t));
                let (Some(c), Some(t)) = (c, t) else {
                    return Err(at(format!("bad list types in \"{line}\"")));
                };
                let e = elements.last_mut().ok_or_else(|| at("property before any element".into()))?;
                e.props.push(Property::List(name.to_string(), c, t));
            }
            ["property", t, name] => {
                let t = Scalar::parse(t).ok_or_else(|| at(format!("unknown type \"{t}\"")))?;
                let e = elements.last_mut().ok_or_else(|| at("property before any element".into()))?;
                e.props.push(Property::Scalar(name.to_string(), t));
            }
            _ => return Err(at(format!("cannot read \"{line}\""))),
        }
    }
    Ok((format.ok_or("the header has no format line")?, elements, body))
}

/// The position of property `name` among the scalar properties of `e`.
fn find(e: &ElementDef, names: &[&str]) -> Option<usize> {
    e.props.iter().position(|p| matches!(p, Property::Scalar(n, _) if names.contains(&n.as_str())))
}

/// Parses PLY bytes (already decompressed) into a mesh in object space: the common binary
/// layout by `ply_binary`'s parallel path, everything else record by record.
pub fn parse_ply(data: &[u8]) -> Result<MeshArrays, String> {
    match super::ply_binary::read_binary_ply(data, data, data.len() as u64)? {
        Some(mesh) => Ok(mesh),
        None => parse_ply_records(data),
    }
}

/// [`parse_ply`] record by record, whatever the layout (the general path).
pub fn parse_ply_records(data: &[u8]) -> Result<MeshArrays, String> {
    let (format, elements, start) = header(data)?;
    let rest = &data[start..];
    let mut body = match format {
        Format::Ascii => Body::Ascii(
            std::str::from_utf8(rest).map_err(|_| "ASCII data is not text")?.split_ascii_whitespace(),
        ),
        Format::Little | Format::Big => Body::Binary { bytes: rest, at: 0, big: format == Format::Big },
    };
    let mut mesh = MeshArrays::default();
    let mut vertex_count = None;
    for e in &elements {
        let min_bytes: usize = e
            .props
            .iter()
            .map(|p| match p {
                Property::Scalar(_, s) => s.size(),
                Property::List(_, c, _) => c.size(),
            })
            .sum();
        if e.count > body.room(min_bytes, e.props.len(), rest.len()) {
            return Err(format!(
                "the header claims {} {} records, more than the data can hold",
                e.count, e.name
            ));
        }
        match e.name.as_str() {
            "vertex" => read_vertices(&mut body, e, &mut mesh)?,
            "face" => {
                let count = vertex_count.ok_or("faces come before vertices")?;
                read_faces(&mut body, e, count, &mut mesh)?;
            }
            _ => skip(&mut body, e)?,
        }
        if e.name == "vertex" {
            vertex_count = Some(e.count);
        }
    }
    if mesh.triangles.is_empty() {
        return Err("no faces".to_string());
    }
    Ok(mesh)
}

/// Where a vertex record's position, normal and texture coordinates sit among its
/// properties (normals and texture coordinates only when all their components are there).
pub(super) struct VertexLayout {
    pub(super) xyz: [usize; 3],
    pub(super) normal: Option<[usize; 3]>,
    pub(super) uv: Option<[usize; 2]>,
}

impl VertexLayout {
    /// The layout of the `vertex` element `e`; `None` without `x`, `y` and `z`.
    pub(super) fn of(e: &ElementDef) -> Option<VertexLayout> {
        let xyz = [find(e, &["x"])?, find(e, &["y"])?, find(e, &["z"])?];
        let normal = [find(e, &["nx"]), find(e, &["ny"]), find(e, &["nz"])];
        let uv = [find(e, &["u", "s", "texture_u"]), find(e, &["v", "t", "texture_v"])];
        Some(VertexLayout {
            xyz,
            normal: if let [Some(a), Some(b), Some(c)] = normal { Some([a, b, c]) } else { None },
            uv: if let [Some(a), Some(b)] = uv { Some([a, b]) } else { None },
        })
    }

    /// The position, normal and texture coordinates in one record's `values`.
    pub(super) fn read(&self, values: &[f32]) -> (Vec3, Option<Vec3>, Option<Vec2>) {
        let [x, y, z] = self.xyz;
        (
            Vec3::new(values[x], values[y], values[z]),
            self.normal.map(|[a, b, c]| Vec3::new(values[a], values[b], values[c])),
            self.uv.map(|[a, b]| Vec2::new(values[a], values[b])),
        )
    }
}

/// A vertex index as read (any scalar type reads as `f64`): integral and below `vertices`.
pub(super) fn vertex_index(v: f64, vertices: usize) -> Option<u32> {
    ((0.0..vertices as f64).contains(&v) && v.fract() == 0.0).then_some(v as u32)
}

fn read_vertices(body: &mut Body, e: &ElementDef, mesh: &mut MeshArrays) -> Result<(), String> {
    let layout = VertexLayout::of(e).ok_or("vertices need x, y and z")?;
    let (normal, uv) = (layout.normal, layout.uv);
    try_grow(&mut mesh.positions, e.count, "the vertices")?;
    let mut normals = normal.map(|_| try_with_capacity(e.count, "the normals")).transpose()?;
    let mut uvs = uv.map(|_| try_with_capacity(e.count, "the texture coordinates")).transpose()?;
    let mut values = vec![0f32; e.props.len()];
    for i in 0..e.count {
        for (k, p) in e.props.iter().enumerate() {
            values[k] = match p {
                Property::Scalar(_, s) => body.read(*s).map_err(|m| format!("vertex {i}: {m}"))? as f32,
                Property::List(_, c, t) => {
                    let n = body.read(*c).map_err(|m| format!("vertex {i}: {m}"))? as usize;
                    for _ in 0..n {
                        body.read(*t).map_err(|m| format!("vertex {i}: {m}"))?;
                    }
                    0.0
                }
            };
        }
        let (p, normal, uv) = layout.read(&values);
        if !p.is_finite() {
            return Err(format!("vertex {i}: position is not finite"));
        }
        mesh.positions.push(p);
        if let (Some(n), Some(normal)) = (&mut normals, normal) {
            n.push(normal);
        }
        if let (Some(t), Some(uv)) = (&mut uvs, uv) {
            t.push(uv);
        }
    }
    mesh.normals = normals;
    mesh.uvs = uvs;
    Ok(())
}

fn read_faces(body: &mut Body, e: &ElementDef, vertices: usize, mesh: &mut MeshArrays) -> Result<(), String> {
    let list = e
        .props
        .iter()
        .position(|p| matches!(p, Property::List(n, _, _) if n == "vertex_indices" || n == "vertex_index"))
        .ok_or("faces need a vertex_indices list")?;
    try_grow(&mut mesh.triangles, e.count, "the faces")?;
    let mut polygon = Vec::new();
    for i in 0..e.count {
        for (k, p) in e.props.iter().enumerate() {
            match p {
                Property::Scalar(_, s) => {
                    body.read(*s).map_err(|m| format!("face {i}: {m}"))?;
                }
                Property::List(_, c, t) => {
                    let n = body.read(*c).map_err(|m| format!("face {i}: {m}"))?;
                    polygon.clear();
                    for _ in 0..n as usize {
                        let v = body.read(*t).map_err(|m| format!("face {i}: {m}"))?;
                        if k == list {
                            let Some(v) = vertex_index(v, vertices) else {
                                return Err(format!(
                                    "face {i}: vertex index {v} out of range ({vertices} vertices)"
                                ));
                            };
                            polygon.push(v);
                        }
                    }
                    if k == list {
                        for j in 1..polygon.len().saturating_sub(1) {
                            mesh.triangles.push([polygon[0], polygon[j], polygon[j + 1]]);
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

fn skip(body: &mut Body, e: &ElementDef) -> Result<(), String> {
    for i in 0..e.count {
        for p in &e.props {
            let err = |m: String| format!("{} {i}: {m}", e.name);
            match p {
                Property::Scalar(_, s) => {
                    body.read(*s).map_err(err)?;
                }
                Property::List(_, c, t) => {
                    let n = body.read(*c).map_err(err)?;
                    for _ in 0..n as usize {
                        body.read(*t).map_err(err)?;
                    }
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE_ASCII: &str = "ply\nformat ascii 1.0\ncomment a unit square\nelement vertex 4\n\
        property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n\
        property float nz\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
        0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n4 0 1 2 3\n";

    fn binary(big: bool) -> Vec<u8> {
        let order = if big { "binary_big_endian" } else { "binary_little_endian" };
        let mut out = format!(
            "ply\nformat {order} 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
             property float z\nproperty uchar flags\nelement face 1\nproperty uchar extra\n\
             property list uchar uint vertex_indices\nend_header\n"
        )
        .into_bytes();
        let f = |v: f32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
        let u = |v: u32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
        for p in [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0]] {
            for c in p {
                out.extend(f(c));
            }
            out.push(7);
        }
        out.extend([9, 3]);
        for k in [0, 1, 2] {
            out.extend(u(k));
        }
        out
    }

    #[test]
    fn ascii_with_normals_and_a_quad() {
        let m = parse_ply(SQUARE_ASCII.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.normals.as_ref().unwrap()[2], Vec3::Z);
        assert!(m.uvs.is_none());
    }

    #[test]
    fn binary_both_byte_orders_skip_extra_properties() {
        for big in [false, true] {
            let m = parse_ply(&binary(big)).unwrap();
            assert_eq!(m.positions[1], Vec3::new(2.0, 0.0, 0.0));
            assert_eq!(m.positions[2], Vec3::new(0.0, 3.0, 0.0));
            assert_eq!(m.triangles, vec![[0, 1, 2]]);
        }
    }

    #[test]
    fn broken_files_are_refused() {
        let err = |b: &[u8]| parse_ply(b).unwrap_err();
        assert!(err(b"hello").contains("not a PLY"));
        assert!(err(SQUARE_ASCII.replace("4 0 1 2 3", "3 0 1 9").as_bytes()).contains("out of range"));
        assert!(err(SQUARE_ASCII.replace("element vertex 4", "element vertex 4000000000").as_bytes())
            .contains("more than the data can hold"));
        assert!(
            err(SQUARE_ASCII.replace("1 1 0 0 0 1\n", "1 x 0 0 0 1\n").as_bytes()).contains("not a number")
        );
        let truncated = &binary(false)[..binary(false).len() - 3];
        assert!(err(truncated).contains("unexpected end of data"));
        assert!(err(SQUARE_ASCII.replace("float x", "quaternion x").as_bytes())
            .contains("header line 5: unknown type \"quaternion\""));
    }
}
