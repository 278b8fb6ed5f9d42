"""Tests of sapomdp.benchmarks."""
