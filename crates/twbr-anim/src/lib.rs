//! 3-D animation of a simulation of any model: the bodies of a [`twbr_model::DynModel`]
//! (its `body_poses`) along the rows of a `twbr simulate` CSV, as a self-contained HTML
//! page ([`html::page`], a viewer drawing with WebGL through an inlined three.js, with an
//! orbiting camera) and as an animated GIF ([`gif::render`], rasterised in software with a
//! depth buffer, no browser).
//!
//! The pipeline: [`Run::new`] checks the CSV's columns and rows against the model, then
//! [`Scene::new`] picks the frames (one per 1/fps s of simulated time), draws each body
//! as its shape ([`shapes`]) and evaluates its pose at each frame. The page and the GIF
//! both read the scene; they know no robot.

pub mod camera;
pub mod gif;
pub mod html;
pub mod raster;
mod run;
mod scene;
pub mod shapes;

pub use run::Run;
pub use scene::{Frame, Scene, SceneBody};

/// A user's mistake (wrong columns, a non-finite row, an unusable option): one line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AnimError(pub String);

impl std::fmt::Display for AnimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for AnimError {}

/// Shorthand for a result with an [`AnimError`].
pub type Result<T> = std::result::Result<T, AnimError>;

fn invalid<T>(message: impl Into<String>) -> Result<T> {
    Err(AnimError(message.into()))
}
