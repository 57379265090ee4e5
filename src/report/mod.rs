//! Reports and pictures. `svg` draws a scene: obstacles and tracks.

pub mod svg;
