//! The loader's surface part: spheres, boxes, cylinders, meshes and groups
//! (docs/scene-format.md §6, §9).

use super::loader::{Loader, Result, MAX_COORDINATE};
use super::mesh_file::load_mesh;
use super::names::{names, Names};
use super::xml::Element;
use crate::accel::MIN_BYTES_PER_PRIMITIVE;
use crate::geometry::{cuboid_mesh, Aabb, Cylinder, Instance, Shape, Sphere, Transform};
use crate::math::{Affine3A, Vec3};
use crate::memory::size;
use crate::shader::ShaderId;
use std::sync::Arc;

names! {
    enum SurfaceType {
        Sphere = "Sphere",
        Box = "Box",
        Cylinder = "Cylinder",
        Mesh = "Mesh",
        Group = "Group",
    }
}

names! {
    /// The children of a `<surface>` that is not a group (each type takes some).
    enum SurfaceField {
        Shader = "shader",
        Bsdf = "bsdf",
        Center = "center",
        MinPt = "minPt",
        MaxPt = "maxPt",
        Radius = "radius",
        Height = "height",
        Data = "data",
    }
}

names! {
    enum GroupField {
        Translate = "translate",
        Rotate = "rotate",
        Scale = "scale",
        Surface = "surface",
    }
}

/// The bytes a surface costs against the memory budget: its own data and the least an
/// acceleration structure takes per primitive over it ([`MIN_BYTES_PER_PRIMITIVE`]). A
/// scene may hold what the budget holds (`memory::budget`, read when loading starts): a
/// few KB of groups that each `ref` the previous one twice would otherwise expand to 2⁴⁰
/// surfaces. (The mesh readers check the budget before they allocate a mesh's arrays.)
fn surface_bytes<T>(primitives: usize) -> u64 {
    (std::mem::size_of::<T>() as u64 + MIN_BYTES_PER_PRIMITIVE).saturating_mul(primitives as u64)
}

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
        let kind = self.kind(e, "surface")?;
        use SurfaceField::*;
        let known: &[SurfaceField] = match kind {
            SurfaceType::Group => return self.group(e, world_from_parent),
            SurfaceType::Sphere => &[Shader, Bsdf, Center, Radius],
            SurfaceType::Box => &[Shader, Bsdf, MinPt, MaxPt],
            SurfaceType::Cylinder => &[Shader, Bsdf, Center, Radius, Height],
            SurfaceType::Mesh => &[Shader, Bsdf, Data],
        };
        let mut shader = None;
        let (mut a, mut b) = (Vec3::ZERO, Vec3::ZERO);
        let (mut radius, mut height) = (1.0, 1.0);
        let mut data = None;
        for (field, c) in self.fields(e, known)? {
            match field {
                Shader => shader = Some(self.shader(c)?),
                Bsdf => shader = Some(self.bsdf(c)?),
                Center | MinPt => a = self.coordinates(c)?,
                MaxPt => b = self.coordinates(c)?,
                Radius => radius = self.length(c)?,
                Height => height = self.length(c)?,
                Data => data = Some((c, self.file(c)?)),
            }
        }
        let shader = match shader {
            Some(s) => s,
            None => self.default_shader(),
        };
        let transform = Transform::new(*world_from_parent);
        match kind {
            SurfaceType::Sphere => {
                let sphere = Sphere { center: a, radius, transform };
                self.admit(e, sphere.bounds(), surface_bytes::<(Sphere, ShaderId)>(1))?;
                push(&mut self.spheres, sphere).map_err(|m| self.error(e, m))?;
                push(&mut self.sphere_shaders, shader).map_err(|m| self.error(e, m))?;
            }
            SurfaceType::Cylinder => {
                let cylinder = Cylinder { center: a, radius, height, transform };
                self.admit(e, cylinder.bounds(), surface_bytes::<(Cylinder, ShaderId)>(1))?;
                push(&mut self.cylinders, cylinder).map_err(|m| self.error(e, m))?;
                push(&mut self.cylinder_shaders, shader).map_err(|m| self.error(e, m))?;
            }
            SurfaceType::Box => {
                // The box the two corners span, as the course's framework renders one
                // whose minPt exceeds its maxPt on an axis.
                let mesh =
                    cuboid_mesh(a.min(b), a.max(b)).map_err(|m| self.error(e, m))?.transformed(&transform);
                self.admit(e, mesh.bounds(), surface_bytes::<[u32; 4]>(mesh.triangles().len()))?;
                push(&mut self.meshes, (Shape::Mesh(mesh), shader)).map_err(|m| self.error(e, m))?;
            }
            // (A group returned above.)
            SurfaceType::Mesh | SurfaceType::Group => {
                let (at, path) = data.ok_or_else(|| self.error(e, "a Mesh needs <data>file.obj</data>"))?;
                let mesh = match self.mesh_files.get(&path) {
                    Some(m) => Arc::clone(m),
                    None => {
                        let (m, warnings) = load_mesh(&path)
                            .map_err(|m| self.error(at, format!("{}: {m}", path.display())))?;
                        self.warnings.extend(warnings);
                        let arrays = m.positions().len() * 12 + m.triangles().len() * 12;
                        self.charge(e, surface_bytes::<()>(m.triangles().len()) + arrays as u64)?;
                        let m = Arc::new(m);
                        self.inputs.push(path.clone());
                        self.mesh_files.insert(path, Arc::clone(&m));
                        m
                    }
                };
                let instance = Instance { mesh, transform };
                self.admit(e, instance.bounds(), surface_bytes::<(Instance, ShaderId)>(1))?;
                push(&mut self.instances, (instance, shader)).map_err(|m| self.error(e, m))?;
            }
        }
        self.register(e, "surface");
        Ok(())
    }

    /// Admits a new surface of `e` whose world box is `bounds` and which costs `bytes` (see
    /// [`surface_bytes`]): it must lie within ±[`MAX_COORDINATE`] and keep the scene within
    /// the memory budget. Errors name `e`.
    fn admit(&mut self, e: &Element, bounds: Aabb, bytes: u64) -> Result<()> {
        let reach = bounds.min.abs().max(bounds.max.abs()).max_element();
        if reach > MAX_COORDINATE {
            let message = format!(
                "the surface reaches {reach:e}, beyond the ±{MAX_COORDINATE:e} that ray2 accepts (Embree's range)"
            );
            return Err(self.error(e, message));
        }
        self.charge(e, bytes)
    }

    /// Counts `bytes` more against the memory budget for surface `e`.
    fn charge(&mut self, e: &Element, bytes: u64) -> Result<()> {
        self.bytes = self.bytes.saturating_add(bytes);
        if self.bytes > self.budget {
            let message = format!(
                "the scene's surfaces and the least acceleration structure over them need more than the {} \
                 of memory available",
                size(self.budget)
            );
            return Err(self.error(e, message));
        }
        Ok(())
    }

    /// A group: its transform `M` starts as the identity and each `translate`, `rotate`
    /// (degrees, `Rz·Ry·Rx`) or `scale` is left-multiplied in document order (`M ← X·M`);
    /// children are placed by `world_from_parent · M`.
    fn group(&mut self, e: &'a Element, world_from_parent: &Affine3A) -> Result<()> {
        let fields = self.fields(e, GroupField::ALL)?;
        let mut m = Affine3A::IDENTITY;
        for &(field, c) in &fields {
            let x = match field {
                GroupField::Translate => Affine3A::from_translation(self.coordinates(c)?),
                GroupField::Rotate => {
                    let [rx, ry, rz] = self.vec3(c)?.to_array().map(f32::to_radians);
                    Affine3A::from_rotation_z(rz)
                        * Affine3A::from_rotation_y(ry)
                        * Affine3A::from_rotation_x(rx)
                }
                GroupField::Scale => Affine3A::from_scale(self.coordinates(c)?),
                GroupField::Surface => continue,
            };
            m = x * m;
        }
        let world = *world_from_parent * m;
        if !Transform::is_invertible(&world) {
            return Err(self.error(e, "the group's transform is not invertible (a zero scale?)"));
        }
        for (field, c) in fields {
            if field == GroupField::Surface {
                self.surface(c, &world)?;
            }
        }
        self.register(e, "surface");
        Ok(())
    }
}
