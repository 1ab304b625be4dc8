//! The DEM repose box as a [`super::Model`]. Owned by the scene work (issue 3).
