//! The repose-box scene, its stages and the study's angle-of-repose measurement (pure).
//! Owned by the scene work (issue 3).
