//! The resumable batch runner (`uq run`): work pool, atomic claims, Parquet part files.
//! Owned by the study-runner work (issue 4).
