"""Benchmarks: the machine's speed (``sapomdp bench``, :mod:`.speed`) and planning quality
(``sapomdp benchmark`` and ``sapomdp scaling``, :mod:`.planning`)."""
