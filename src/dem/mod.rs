//! The DEM engine for spheres: a pure library (no files, no threads of its own, no CLI types).
//! Owned by the engine work (issue 2).
