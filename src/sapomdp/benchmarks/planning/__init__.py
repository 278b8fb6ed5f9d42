"""Planning-quality benchmarks: named suites with paired comparisons, and the scaling study."""
