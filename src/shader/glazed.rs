//! Glazed: a Fresnel-weighted mirror coat over any substrate shader.
//!
//! ```xml
//! <shader type="Glazed">
//!   <refractiveIndex>1.5</refractiveIndex>
//!   <substrate type="Phong">…</substrate>      <!-- or <substrate ref="name"/> -->
//! </shader>
//! ```
//! `R = fresnel(n, v, refractiveIndex)` with the raw normal (no inside/outside flip);
//! `L = (1 − R)·substrate + R·trace(2(n·v)n − v)`. An index of 0 makes a pure mirror.

use super::Shader;

#[derive(Clone, Debug, PartialEq)]
pub struct Glazed {
    pub ior: f32,
    pub substrate: Box<Shader>,
}
