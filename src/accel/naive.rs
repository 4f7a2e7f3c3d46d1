//! The naive accelerator (`NaiveAccelStruct`): every ray tests every primitive. Slow on
//! purpose and obviously right, it is the oracle the others are checked against.

use super::Accel;
use crate::geometry::Geometry;
use crate::ray::{Hit, Ray};

pub struct Naive {
    geometry: Geometry,
}

impl Naive {
    pub fn new(geometry: Geometry) -> Naive {
        Naive { geometry }
    }
}

impl Accel for Naive {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut ray = *ray;
        let mut best = None;
        for (g, shape) in self.geometry.shapes.iter().enumerate() {
            for p in 0..shape.len() {
                if let Some((t, uv, ng)) = shape.intersect(p, &ray) {
                    ray.t_max = t;
                    best = Some(Hit { t, geom: g as u32, prim: p as u32, uv, ng });
                }
            }
        }
        best
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.geometry.shapes.iter().any(|s| (0..s.len()).any(|p| s.intersect(p, ray).is_some()))
    }
}
