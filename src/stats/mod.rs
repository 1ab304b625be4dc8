//! Pure statistics: distributions, designs, sensitivity and Sobol indices, bootstrap, validation.
//! Owned by the statistics work (issue 4).
