"""The study's statistics (docs/method.md §6): the paper's paired tests (`paired`) and what a reviewer asks
for beside them: equivalence, bootstrap CIs and a mixed model (`robustness`), learning across sets
(`learning`), power and sensitivity (`power`). scipy and statsmodels compute every distribution."""

from .paired import (COMPARISON_COLUMNS, COMPARISONS, GROUPS, OUTCOMES, TEST_FIELDS, VALUE_COLUMNS, compare,
                     format_table, holm, paired_test, subject_values)

__all__ = ["COMPARISON_COLUMNS", "COMPARISONS", "GROUPS", "OUTCOMES", "TEST_FIELDS", "VALUE_COLUMNS", "compare",
           "format_table", "holm", "paired_test", "subject_values"]
