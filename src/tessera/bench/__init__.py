"""`tessera bench`: the configuration matrix, the measuring loop, statistics and the result format.

matrix.py   which technique subsets to run, by name (data, not code)
runner.py   warm-up + measured run per configuration, with a timer from tessera.gl.timing
stats.py    pure functions from per-frame samples to the published figures
intervals.py  distribution-free confidence intervals across rounds (median; ratio of two runs)
stability.py  per-configuration figures across rounds, and the warnings a result carries
schema.py   the versioned JSON document ("tessera.bench/2", reads /1 too), its validator, and CSV
device.py   what machine and software produced the numbers, and how busy the machine was
"""
