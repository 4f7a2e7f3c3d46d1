//! Mesh files by extension: `.obj` and `.ply`, each optionally gzip-compressed (`.gz`).

use super::obj::parse_obj;
use super::ply::parse_ply;
use crate::geometry::Mesh;
use std::io::Read;
use std::path::Path;

/// The largest decompressed mesh file read: 4 GiB.
pub const MAX_MESH_BYTES: u64 = 4 << 30;

/// A mesh file's parser: the mesh and the material libraries the file names.
type Parser = fn(&[u8]) -> Result<(Mesh, Vec<String>), String>;

/// Loads a mesh (object space, default shader), with warnings about the file; errors
/// are plain messages.
pub fn load_mesh(path: &Path) -> Result<(Mesh, Vec<String>), String> {
    let name = path.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let (inner, gz) = match name.strip_suffix(".gz") {
        Some(inner) => (inner.to_string(), true),
        None => (name.clone(), false),
    };
    let parse: Parser = if inner.ends_with(".obj") {
        parse_obj
    } else if inner.ends_with(".ply") {
        |data| Ok((parse_ply(data)?, Vec::new()))
    } else {
        return Err("unknown mesh format (expected .obj, .ply, .obj.gz or .ply.gz)".to_string());
    };
    let raw = crate::input::read(path)?;
    let data = if gz {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(raw.as_slice())
            .take(MAX_MESH_BYTES + 1)
            .read_to_end(&mut out)
            .map_err(|e| format!("cannot decompress: {e}"))?;
        if out.len() as u64 > MAX_MESH_BYTES {
            return Err(format!("decompresses to more than {MAX_MESH_BYTES} bytes"));
        }
        out
    } else {
        raw
    };
    let (mesh, libraries) = parse(&data)?;
    let mut warnings = Vec::new();
    if let Some(w) = check_attributes(&mesh)? {
        warnings.push(format!("{}: {w}", path.display()));
    }
    // ray2 takes shading from the scene, so a missing library is only worth a warning.
    let dir = path.parent().unwrap_or(Path::new("."));
    warnings.extend(libraries.into_iter().filter(|lib| !dir.join(lib).is_file()).map(|lib| {
        format!("{}: material library {lib} not found (ray2 does not use OBJ materials)", path.display())
    }));
    Ok((mesh, warnings))
}

/// Refuses vertex normals and texture coordinates that are not finite (they would reach
/// shading as NaN); zero-length normals are accepted with a warning (where the normals
/// interpolate to zero the geometric normal shades, see `Mesh::interpolated_normal`).
fn check_attributes(mesh: &Mesh) -> Result<Option<String>, String> {
    let normals = mesh.normals.as_deref().unwrap_or_default();
    if let Some(i) = normals.iter().position(|n| !n.is_finite()) {
        return Err(format!("vertex {i}: normal is not finite"));
    }
    if let Some(i) = mesh.uvs.as_deref().unwrap_or_default().iter().position(|t| !t.is_finite()) {
        return Err(format!("vertex {i}: texture coordinate is not finite"));
    }
    let zero = normals.iter().filter(|n| n.try_normalize().is_none()).count();
    Ok((zero > 0).then(|| {
        format!(
            "{zero} of the vertex normals {} zero length (the face normal shades there)",
            if zero == 1 { "has" } else { "have" }
        )
    }))
}
