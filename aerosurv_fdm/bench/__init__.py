"""The benchmark: every policy on the same seeded episodes of a suite of scenarios, one cell at a time.

Why a package of its own: a suite (suites.py) is planned and validated before any episode runs, every
(policy, scenario, seed) cell is evaluated through the one evaluation path and stored on its own (cells.py,
runner.py), so a bench resumes after any interruption and gives the same files for any worker count; the
tables, the interval and the picture (report.py, heatmap.py) are computed from the stored cells alone.
"""
