//! gemscope: a progressive, physically based CPU renderer of faceted gemstones, and the
//! viewer and command line around it.
//!
//! Data flows one way: [`scene`] (file → validated description → world-space scene) →
//! [`render`] (the progressive loop, session, film, output) → [`integrator`] (the path loop) →
//! [`materials`] (what happens at a stone) → [`optics`] (pure physics), with [`spectrum`],
//! [`geometry`], [`sampling`] and [`io`] below. The viewer (`app`, behind the `gui` feature),
//! the [`cli`] and the [`accuracy`] tools only send parameters down and read images back.
//! `docs/ARCHITECTURE.md` has the layers; `tests/layers.rs` checks them.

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
