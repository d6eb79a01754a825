//! From scene to pixels: the film and its waves, the progressive session, and image output.

pub mod adaptive;
pub mod denoise;
pub mod film;
mod light_wave;
pub mod offline;
pub mod output;
pub mod progressive;
pub mod session;
pub mod tone;
pub mod views;

pub use film::Film;
pub use progressive::{Budget, Ended, render_film};
pub use session::{RenderSession, SessionOptions, Snapshot};
