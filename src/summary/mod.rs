//! Summaries (`uq summarize`): distribution, validation and sensitivity tables, reports, figures.
//! Owned by the summary work (issue 4).
