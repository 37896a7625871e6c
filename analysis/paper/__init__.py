"""The paper's programs: Figs. 2-3, the inter-foot figures, the testbed's
margins, and `exo-drake reproduce` (Table VI, Figs. 8-10) with its results
and reports."""
