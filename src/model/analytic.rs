//! Analytic test models (Ishigami, Sobol G) with exact sensitivity indices.
//! Owned by the study-runner work (issue 4).
