//! The loader's surface part: spheres, boxes, cylinders, meshes and groups (spec §6, §9).

use super::loader::{Loader, Result, MAX_COORDINATE};
use super::mesh_file::load_mesh;
use super::xml::Element;
use crate::geometry::{cuboid_mesh, Aabb, Cylinder, Instance, Shape, Sphere, Transform};
use crate::math::{Affine3A, Vec3};
use std::sync::Arc;

const SURFACE_TYPES: &[&str] = &["Sphere", "Box", "Cylinder", "Mesh", "Group"];

/// The most primitives a scene may hold, in triangles: each instance of a mesh counts its
/// triangles, a sphere or cylinder counts [`QUADRIC_WEIGHT`]. 2²⁷ (the sixteen-dragon
/// demo has 1.4·10⁷); what the scene itself holds in memory stays below about 4 GB. A few
/// KB of groups that each `ref` the previous one twice would otherwise expand to 2⁴⁰
/// primitives.
pub const MAX_PRIMITIVES: usize = 1 << 27;

/// What a sphere or cylinder counts against [`MAX_PRIMITIVES`]: about its memory
/// (~200 bytes with its transform) in triangles (~24 bytes each).
pub const QUADRIC_WEIGHT: usize = 8;

/// Pushes `x`, failing cleanly (not aborting) when the memory for it cannot be had.
fn push<T>(v: &mut Vec<T>, x: T) -> std::result::Result<(), String> {
    v.try_reserve(1).map_err(|_| "out of memory: the scene's surfaces do not fit".to_string())?;
    v.push(x);
    Ok(())
}

impl<'a> Loader<'a> {
    /// Adds the surface `e` placed by `world_from_parent`.
    pub(super) fn surface(&mut self, e: &'a Element, world_from_parent: &Affine3A) -> Result<()> {
        let e = self.deref(e, "surface")?;
        let kind = self.kind(e, "surface", SURFACE_TYPES)?;
        if kind == "Group" {
            return self.group(e, world_from_parent);
        }
        let known: &[&str] = match kind {
            "Sphere" => &["shader", "center", "radius"],
            "Box" => &["shader", "minPt", "maxPt"],
            "Cylinder" => &["shader", "center", "radius", "height"],
            _ => &["shader", "data"],
        };
        let mut shader = None;
        let (mut a, mut b) = (Vec3::ZERO, Vec3::ZERO);
        let (mut radius, mut height) = (1.0, 1.0);
        let mut data = None;
        for (field, c) in self.fields(e, known)? {
            match field {
                "shader" => shader = Some(self.shader(c)?),
                "center" | "minPt" => a = self.coordinates(c)?,
                "maxPt" => b = self.coordinates(c)?,
                "radius" => radius = self.length(c)?,
                "height" => height = self.length(c)?,
                "data" => data = Some((c, self.file(c)?)),
                _ => unreachable!(),
            }
        }
        let shader = match shader {
            Some(s) => s,
            None => self.default_shader(),
        };
        let transform = Transform::new(*world_from_parent);
        match kind {
            "Sphere" => {
                let sphere = Sphere { center: a, radius, transform };
                self.admit(e, sphere.bounds(), QUADRIC_WEIGHT)?;
                push(&mut self.spheres, sphere).map_err(|m| self.error(e, m))?;
                push(&mut self.sphere_shaders, shader).map_err(|m| self.error(e, m))?;
            }
            "Cylinder" => {
                let cylinder = Cylinder { center: a, radius, height, transform };
                self.admit(e, cylinder.bounds(), QUADRIC_WEIGHT)?;
                push(&mut self.cylinders, cylinder).map_err(|m| self.error(e, m))?;
                push(&mut self.cylinder_shaders, shader).map_err(|m| self.error(e, m))?;
            }
            "Box" => {
                if a.cmpgt(b).any() {
                    return Err(self.error(e, "a Box needs minPt ≤ maxPt on every axis"));
                }
                let mesh = cuboid_mesh(a, b).map_err(|m| self.error(e, m))?.transformed(&transform);
                self.admit(e, mesh.bounds(), mesh.triangles().len())?;
                push(&mut self.meshes, (Shape::Mesh(mesh), shader)).map_err(|m| self.error(e, m))?;
            }
            _ => {
                let (at, path) = data.ok_or_else(|| self.error(e, "a Mesh needs <data>file.obj</data>"))?;
                let mesh = match self.mesh_files.get(&path) {
                    Some(m) => Arc::clone(m),
                    None => {
                        let (m, warnings) = load_mesh(&path)
                            .map_err(|m| self.error(at, format!("{}: {m}", path.display())))?;
                        self.warnings.extend(warnings);
                        let m = Arc::new(m);
                        self.inputs.push(path.clone());
                        self.mesh_files.insert(path, Arc::clone(&m));
                        m
                    }
                };
                let instance = Instance { mesh, transform };
                self.admit(e, instance.bounds(), instance.mesh.triangles().len())?;
                push(&mut self.instances, (instance, shader)).map_err(|m| self.error(e, m))?;
            }
        }
        self.register(e, "surface");
        Ok(())
    }

    /// Admits a new surface of `e` whose world box is `bounds` and which counts `n`
    /// primitives (in triangles, see [`MAX_PRIMITIVES`]): it must lie within
    /// ±[`MAX_COORDINATE`] and keep the scene within the primitive limit. Errors name `e`.
    fn admit(&mut self, e: &Element, bounds: Aabb, n: usize) -> Result<()> {
        let reach = bounds.min.abs().max(bounds.max.abs()).max_element();
        if reach > MAX_COORDINATE {
            let message = format!(
                "the surface reaches {reach:e}, beyond the ±{MAX_COORDINATE:e} that ray2 accepts (Embree's range)"
            );
            return Err(self.error(e, message));
        }
        self.primitives = self.primitives.saturating_add(n);
        if self.primitives > MAX_PRIMITIVES {
            return Err(self.error(
                e,
                format!(
                    "the scene has more than {MAX_PRIMITIVES} primitives (triangles, instances counted \
                     per instance, {QUADRIC_WEIGHT} a sphere or cylinder)"
                ),
            ));
        }
        Ok(())
    }

    /// A group: its transform `M` starts as the identity and each `translate`, `rotate`
    /// (degrees, `Rz·Ry·Rx`) or `scale` is left-multiplied in document order (`M ← X·M`);
    /// children are placed by `world_from_parent · M`.
    fn group(&mut self, e: &'a Element, world_from_parent: &Affine3A) -> Result<()> {
        let fields = self.fields(e, &["translate", "rotate", "scale", "surface"])?;
        let mut m = Affine3A::IDENTITY;
        for &(field, c) in &fields {
            let x = match field {
                "translate" => Affine3A::from_translation(self.coordinates(c)?),
                "rotate" => {
                    let [rx, ry, rz] = self.vec3(c)?.to_array().map(f32::to_radians);
                    Affine3A::from_rotation_z(rz)
                        * Affine3A::from_rotation_y(ry)
                        * Affine3A::from_rotation_x(rx)
                }
                "scale" => Affine3A::from_scale(self.coordinates(c)?),
                _ => continue,
            };
            m = x * m;
        }
        let world = *world_from_parent * m;
        if !Transform::is_invertible(&world) {
            return Err(self.error(e, "the group's transform is not invertible (a zero scale?)"));
        }
        for (field, c) in fields {
            if field == "surface" {
                self.surface(c, &world)?;
            }
        }
        self.register(e, "surface");
        Ok(())
    }
}
