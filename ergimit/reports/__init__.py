"""Reports of the study: HTML pages (a subject each, and an index) and results/summary.md."""
