//! Study files and plans (`uq plan`). Owned by the study-runner work (issue 4).
