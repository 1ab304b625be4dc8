//! What a run looks like, as text and bytes for `uq sim` to write: the heap side-on
//! ([`picture`], SVG through [`crate::plot::svg`], PNG through [`raster`]) and ParaView snapshots
//! ([`vtk`]).

pub mod picture;
pub mod raster;
pub mod vtk;
