//! Verification cases of the engine against analytic solutions (`uq verify`).
//! Owned by the engine work (issue 2).
