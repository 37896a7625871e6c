"""The benchmarks of `exo-drake bench` (its suites: margins, plant,
sbc, linearize, tick; closed_loop is plant's): ratios measured side by side
in one run."""
