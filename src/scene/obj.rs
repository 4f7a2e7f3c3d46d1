//! Wavefront OBJ meshes: `v`, `vt`, `vn`, `f` in all four index forms; polygons are
//! triangulated; negative (relative) indices are accepted; materials are ignored. The plain
//! subset most large meshes use is read by the parallel fast path (`obj_fast`), every other
//! file by tobj.

use super::obj_fast::{parse_simple_obj, Done};
use crate::geometry::MeshArrays;
use crate::math::{Vec2, Vec3};

/// Parses OBJ text into one mesh (object space, default shader) over all its objects, and
/// the names of the material libraries it names. Vertex normals and texture coordinates
/// are kept only when every object has them; `mtllib` files are not read (shading comes
/// from the scene).
pub fn parse_obj(data: &[u8]) -> Result<(MeshArrays, Vec<String>), String> {
    parse_obj_telling(data, &|_| ())
}

/// Parses OBJ text as [`parse_obj`] does, telling `done` which bytes the parse has read and
/// will not read again.
pub fn parse_obj_telling(data: &[u8], done: Done) -> Result<(MeshArrays, Vec<String>), String> {
    match parse_simple_obj(data, done)? {
        Some(found) => Ok(found),
        None => Ok((parse_obj_with_tobj(data)?, material_libraries(data))),
    }
}

/// Parses OBJ text as [`parse_obj`] does, always with tobj (the general path).
pub fn parse_obj_with_tobj(data: &[u8]) -> Result<MeshArrays, String> {
    let options =
        tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true };
    let (models, _materials) = tobj::load_obj_buf(&mut std::io::Cursor::new(data), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| format!("cannot read OBJ: {e}"))?;
    let with_normals = models.iter().all(|m| !m.mesh.normals.is_empty());
    let with_uvs = models.iter().all(|m| !m.mesh.texcoords.is_empty());
    let mut mesh = MeshArrays {
        normals: with_normals.then(Vec::new),
        uvs: with_uvs.then(Vec::new),
        ..MeshArrays::default()
    };
    for m in &models {
        let m = &m.mesh;
        let base = mesh.positions.len() as u32;
        let count = m.positions.len() / 3;
        mesh.positions.extend(m.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])));
        if let Some(n) = &mut mesh.normals {
            n.extend(m.normals.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])));
        }
        if let Some(t) = &mut mesh.uvs {
            t.extend(m.texcoords.chunks_exact(2).map(|p| Vec2::new(p[0], p[1])));
        }
        for f in m.indices.chunks_exact(3) {
            if let Some(bad) = f.iter().find(|&&k| k as usize >= count) {
                return Err(format!("face refers to vertex {} but the file has {count}", bad + 1));
            }
            mesh.triangles.push([base + f[0], base + f[1], base + f[2]]);
        }
    }
    let n = mesh.positions.len();
    if mesh.normals.as_ref().is_some_and(|v| v.len() != n) || mesh.uvs.as_ref().is_some_and(|v| v.len() != n)
    {
        return Err("inconsistent vertex attributes".to_string());
    }
    if mesh.positions.iter().any(|p| !p.is_finite()) {
        return Err("vertex position is not a finite number".to_string());
    }
    if mesh.triangles.is_empty() {
        return Err("no faces".to_string());
    }
    Ok(mesh)
}

/// The files the `mtllib` lines of an OBJ name.
fn material_libraries(data: &[u8]) -> Vec<String> {
    String::from_utf8_lossy(data)
        .lines()
        .filter_map(|l| l.trim().strip_prefix("mtllib "))
        .flat_map(|names| names.split_whitespace().map(str::to_string).collect::<Vec<_>>())
        .collect()
}
