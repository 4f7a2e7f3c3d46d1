//! Mesh files by extension: `.obj` and `.ply`, each optionally gzip-compressed (`.gz`).

use super::obj::parse_obj_telling;
use super::obj_fast::Done;
use super::ply::parse_ply;
use super::ply_binary::read_binary_ply;
use super::ply_lines::PlyLines;
use crate::geometry::{Mesh, MeshArrays};
use std::io::Read;
use std::path::Path;

/// The largest decompressed mesh file read: 4 GiB.
pub const MAX_MESH_BYTES: u64 = 4 << 30;

/// A mesh file's parser: the mesh and the material libraries the file names, telling the
/// [`Done`] hook which bytes it is done with.
type Parser = fn(&[u8], Done) -> Result<(MeshArrays, Vec<String>), String>;

/// Loads a mesh (object space, default shader), with warnings about the file; errors
/// are plain messages.
pub fn load_mesh(path: &Path) -> Result<(Mesh, Vec<String>), String> {
    let name = path.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let (inner, gz) = match name.strip_suffix(".gz") {
        Some(inner) => (inner.to_string(), true),
        None => (name.clone(), false),
    };
    let is_ply = inner.ends_with(".ply");
    let parse: Parser = if inner.ends_with(".obj") {
        parse_obj_telling
    } else if is_ply {
        |data, _| Ok((parse_ply(data)?, Vec::new()))
    } else {
        return Err("unknown mesh format (expected .obj, .ply, .obj.gz or .ply.gz)".to_string());
    };
    let (file, size) = crate::input::open(path)?;
    if is_ply && !gz {
        if let Some(mesh) = read_binary_file(&file, size)? {
            return finish(path, mesh, Vec::new());
        }
    }
    // Parsed where the page cache holds it (mapped), or inflated into memory first.
    let raw = crate::mapped::map(&file, size, path)?;
    let inflated;
    let (data, streamed): (&[u8], _) = if gz {
        // A gzipped ASCII PLY is parsed while it inflates.
        let mut lines = PlyLines::new();
        inflated = inflate(&raw, |data, last| {
            if is_ply {
                lines.feed(data, last)
            }
        })?;
        (&inflated, lines.finish())
    } else {
        // A text mesh's arrays take about as much memory as its text.
        crate::memory::check_budget(raw.len() as u64, "the mesh")?;
        (&raw, None)
    };
    // The mapped file's pages leave this process's memory as they are parsed (the OBJ's
    // text would otherwise stay resident beside the arrays made from it).
    let done: Done = if gz { &|_| () } else { &|range| raw.release(range) };
    let (mesh, libraries) = match streamed {
        Some(mesh) => (mesh, Vec::new()),
        None => parse(data, done)?,
    };
    finish(path, mesh, libraries)
}

/// A binary PLY of the common layout read from `file` (`size` bytes) straight into the
/// mesh's arrays (`ply_binary`); `None` for any other file, which is then parsed whole.
fn read_binary_file(file: &std::fs::File, size: u64) -> Result<Option<MeshArrays>, String> {
    const PREFIX: u64 = 1 << 16;
    let mut prefix = Vec::new();
    let cannot_read = |e: std::io::Error| format!("cannot read: {}", crate::input::io_reason(&e));
    file.take(PREFIX).read_to_end(&mut prefix).map_err(cannot_read)?;
    read_binary_ply(file, &prefix, size)
}

/// The loaded mesh with the warnings about `path`'s attributes and material libraries.
fn finish(path: &Path, mesh: MeshArrays, libraries: Vec<String>) -> Result<(Mesh, Vec<String>), String> {
    let mut warnings = Vec::new();
    if let Some(w) = check_attributes(&mesh)? {
        warnings.push(format!("{}: {w}", path.display()));
    }
    // ray2 takes shading from the scene, so a missing library is only worth a warning.
    let dir = path.parent().unwrap_or(Path::new("."));
    warnings.extend(libraries.into_iter().filter(|lib| !dir.join(lib).is_file()).map(|lib| {
        format!("{}: material library {lib} not found (ray2 does not use OBJ materials)", path.display())
    }));
    Ok((mesh.finish()?, warnings))
}

/// Inflates gzip data (members concatenated) on a second thread, one block at a time,
/// calling `consume` with all the data so far after each block and once more at the end
/// (`last`), so parsing can overlap the inflate. At most [`MAX_MESH_BYTES`].
fn inflate(raw: &[u8], mut consume: impl FnMut(&[u8], bool)) -> Result<Vec<u8>, String> {
    const BLOCK: u64 = 1 << 20;
    let (blocks, received) = std::sync::mpsc::sync_channel::<Result<Vec<u8>, String>>(4);
    std::thread::scope(|scope| {
        scope.spawn(move || {
            let mut gz = flate2::read::MultiGzDecoder::new(raw).take(MAX_MESH_BYTES + 1);
            loop {
                let mut block = Vec::with_capacity(BLOCK as usize);
                let sent = match (&mut gz).take(BLOCK).read_to_end(&mut block) {
                    Ok(0) => break,
                    Ok(_) => blocks.send(Ok(block)),
                    Err(e) => blocks.send(Err(format!("cannot decompress: {e}"))),
                };
                // Stop when the receiver has stopped (an error, on either side).
                if sent.is_err() {
                    break;
                }
            }
        });
        let mut data: Vec<u8> = Vec::new();
        for block in received {
            let block = block?;
            data.try_reserve(block.len()).map_err(|_| "cannot decompress: out of memory".to_string())?;
            data.extend_from_slice(&block);
            if data.len() as u64 > MAX_MESH_BYTES {
                return Err(format!("decompresses to more than {MAX_MESH_BYTES} bytes"));
            }
            consume(&data, false);
        }
        consume(&data, true);
        Ok(data)
    })
}

/// Refuses vertex normals and texture coordinates that are not finite (they would reach
/// shading as NaN); zero-length normals are accepted with a warning (where the normals
/// interpolate to zero the geometric normal shades, see `Mesh::interpolated_normal`).
fn check_attributes(mesh: &MeshArrays) -> Result<Option<String>, String> {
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
