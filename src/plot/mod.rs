//! Figures as self-contained SVG: no fonts, no system libraries, text a browser renders.
//! [`svg`] is the drawing surface; charts (axes, histograms, CDFs, scatters, tornados) build on it.

pub mod svg;
