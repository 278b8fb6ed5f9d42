"""Tests of sapomdp.benchmarks.planning."""
