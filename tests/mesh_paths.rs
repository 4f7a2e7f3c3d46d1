//! The fast mesh paths against the general ones: every OBJ file the parallel path takes
//! gives the same triangles as tobj, corner by corner, with the same normals and texture
//! coordinates; a gzipped PLY parsed while it inflates gives the general parser's mesh.

use crate::support::conformance_dir;
use ray2::geometry::MeshArrays;
use ray2::math::{Vec2, Vec3};
use ray2::scene::{parse_obj, parse_obj_with_tobj, parse_simple_obj};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Per triangle: its corners, and their normals and texture coordinates when the mesh has them.
type Corners = ([Vec3; 3], Option<[Vec3; 3]>, Option<[Vec2; 3]>);

fn corners(m: &MeshArrays) -> Vec<Corners> {
    m.triangles
        .iter()
        .map(|t| {
            let at = |values: &Vec<Vec3>| t.map(|k| values[k as usize]);
            (at(&m.positions), m.normals.as_ref().map(at), m.uvs.as_ref().map(|uv| t.map(|k| uv[k as usize])))
        })
        .collect()
}

/// Parses `data` both ways; whether the fast path took it.
fn compare(name: &str, data: &[u8]) -> bool {
    let general = parse_obj_with_tobj(data).unwrap_or_else(|e| panic!("{name}: {e}"));
    let (mesh, _) = parse_obj(data).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(corners(&mesh) == corners(&general), "{name}: the two paths disagree");
    parse_simple_obj(data, &|_| ()).unwrap().is_some()
}

fn obj_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        if path.is_dir() {
            found.extend(obj_files(&path));
        } else if path.extension().is_some_and(|e| e == "obj") {
            found.push(path);
        }
    }
    found
}

#[test]
fn every_course_and_demo_mesh_reads_the_same_on_both_paths() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut fast = Vec::new();
    for dir in [conformance_dir().join("meshes"), root.join("scenes/data"), root.join("scenes/assets")] {
        for path in obj_files(&dir) {
            let name = path.display().to_string();
            if compare(&name, &std::fs::read(&path).unwrap()) {
                fast.push(path.file_name().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    fast.sort();
    fast.dedup();
    // The single-index meshes take the fast path; the Blender exports (a separate index per
    // attribute) and the Cornell box (a polygon soup with materials) take tobj's.
    for name in ["bunny.obj", "bunny10k_norms.obj", "bunnyNV.obj", "bunny128v2.obj", "box-offset.obj"] {
        assert!(fast.iter().any(|f| f == name), "{name} did not take the fast path: {fast:?}");
    }
}

#[test]
fn the_dragon_written_as_obj_reads_the_same_on_both_paths_across_chunks() {
    let ply = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/dragon_vrip.ply.gz");
    let (dragon, _) = ray2::scene::load_mesh(&ply)
        .unwrap_or_else(|e| panic!("{}: {e} (run scripts/fetch-assets)", ply.display()));
    // Positions as read, made-up unit normals and texture coordinates per vertex, so the
    // chunks' attribute arrays must join in step; Rust prints floats so they read back exactly.
    let mut text = String::from("# the dragon, from its PLY\nmtllib none.mtl\no dragon\n");
    for p in dragon.positions() {
        let (n, t) = (p.normalize_or_zero(), Vec2::new(p.x.fract(), p.y));
        writeln!(text, "v {} {} {}\nvn {} {} {}\nvt {} {}", p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y).unwrap();
    }
    for t in dragon.triangles() {
        let [a, b, c] = t.map(|k| k + 1);
        writeln!(text, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}").unwrap();
    }
    assert!(compare("the dragon as OBJ", text.as_bytes()), "the dragon did not take the fast path");
    let (mesh, libraries) = parse_obj(text.as_bytes()).unwrap();
    assert_eq!(mesh.positions, dragon.positions());
    assert_eq!(mesh.triangles, dragon.triangles());
    assert_eq!(libraries, ["none.mtl"]);
}

#[test]
fn the_dragon_ply_parsed_while_it_inflates_is_the_general_parsers_mesh() {
    use std::io::Read;
    let ply = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/dragon_vrip.ply.gz");
    let raw =
        std::fs::read(&ply).unwrap_or_else(|e| panic!("{}: {e} (run scripts/fetch-assets)", ply.display()));
    let mut data = Vec::new();
    flate2::read::MultiGzDecoder::new(raw.as_slice()).read_to_end(&mut data).unwrap();
    let general = ray2::scene::parse_ply(&data).unwrap();
    assert_eq!(general.triangles.len(), 871_414);
    // Fed as the inflate hands it over, in blocks of 1 MiB.
    let mut lines = ray2::scene::PlyLines::new();
    for end in (1 << 20..data.len()).step_by(1 << 20) {
        lines.feed(&data[..end], false);
    }
    lines.feed(&data, true);
    let streamed = lines.finish().expect("the dragon did not take the streaming path");
    assert!(streamed == general, "the streamed dragon differs from the general parser's");
    let (loaded, _) = ray2::scene::load_mesh(&ply).unwrap();
    let same = loaded.positions() == general.positions
        && loaded.triangles() == general.triangles
        && loaded.normals == general.normals
        && loaded.uvs == general.uvs;
    assert!(same, "load_mesh's dragon differs from the general parser's");
}

#[test]
fn the_dragon_written_as_binary_ply_loads_from_the_file_as_the_general_parser_reads_it() {
    let ply = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/dragon_vrip.ply.gz");
    let (dragon, _) = ray2::scene::load_mesh(&ply)
        .unwrap_or_else(|e| panic!("{}: {e} (run scripts/fetch-assets)", ply.display()));
    let (nv, nf) = (dragon.positions().len(), dragon.triangles().len());
    let mut data = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n\
         property float z\nelement face {nf}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    for p in dragon.positions() {
        data.extend(p.to_array().iter().flat_map(|c| c.to_le_bytes()));
    }
    for t in dragon.triangles() {
        data.push(3);
        data.extend(t.iter().flat_map(|k| k.to_le_bytes()));
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("dragon.ply");
    std::fs::write(&file, &data).unwrap();
    let (loaded, warnings) = ray2::scene::load_mesh(&file).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let general = ray2::scene::parse_ply_records(&data).unwrap();
    assert!(loaded.positions() == general.positions && loaded.triangles() == general.triangles);
    assert!(loaded.positions() == dragon.positions() && loaded.triangles() == dragon.triangles());
    // A face index out of range: the same message from the file path as from the general one.
    let last = data.len() - 4;
    data[last..].copy_from_slice(&(nv as i32).to_le_bytes());
    std::fs::write(&file, &data).unwrap();
    let message = format!("face {}: vertex index {nv} out of range ({nv} vertices)", nf - 1);
    assert_eq!(ray2::scene::load_mesh(&file).unwrap_err(), message);
    assert!(ray2::scene::parse_ply_records(&data).unwrap_err().contains(&message));
}
