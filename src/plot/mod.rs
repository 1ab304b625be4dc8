//! Figures as self-contained SVG: no fonts, no system libraries, text a browser renders.
//! [`svg`] is the drawing surface; [`chart`] lays out axes and legends on it; each figure kind
//! (histogram, CDF, p-box, input scatters, tornado, line plot, bands, parity) is one file that draws into
//! a chart.

pub mod bands;
pub mod cdf;
pub mod chart;
pub mod histogram;
pub mod intervals;
pub mod lines;
pub mod parity;
pub mod pbox;
pub mod scatter;
pub mod svg;
pub mod tornado;
