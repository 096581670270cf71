"""The study's statistics (docs/method.md §6): the paper's paired tests with their Bayes factors (`paired`,
`bayes`) and what a reviewer asks for beside them: non-inferiority, bootstrap CIs and a mixed model
(`robustness`), what each reconstruction did and where each definition puts its density (`runs`), learning
across sets (`learning`), power and sensitivity (`power`). scipy and statsmodels compute every distribution."""

from .paired import (COMPARISON_COLUMNS, COMPARISONS, GROUPS, OUTCOMES, TEST_FIELDS, VALUE_COLUMNS, compare,
                     holm, paired_test, subject_values)

__all__ = ["COMPARISON_COLUMNS", "COMPARISONS", "GROUPS", "OUTCOMES", "TEST_FIELDS", "VALUE_COLUMNS", "compare",
           "holm", "paired_test", "subject_values"]
