//! The one XML escape, shared by the SVG figures and the VTK snapshots.

/// `s` with `&`, `<`, `>` and `"` replaced by their entities: enough for text and for attribute
/// values in double quotes, which is all uq writes.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
