//! gemscope: a progressive, physically based CPU renderer of faceted gemstones, and the
//! viewer and command line around it.
//!
//! Data flows one way: [`scene`] (file → validated description → world-space scene) →
//! [`render`] (session, film, output) → [`integrator`] (the path loop) → [`optics`] (pure
//! physics), with [`geometry`] and [`sampling`] beside. The viewer (`app`, behind the `gui`
//! feature) and the [`cli`] only send parameters down and read images back.

pub mod accuracy;
pub mod cli;
pub mod geometry;
pub mod integrator;
pub mod io;
pub mod materials;
pub mod optics;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod spectrum;

#[cfg(feature = "gui")]
pub mod app;
