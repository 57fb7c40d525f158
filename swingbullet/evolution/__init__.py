"""Neuroevolution of swing riders: NEAT (neat-python 2.0.0) and a fixed-structure GA.

Modules: ``network`` (fixed MLP and the network controller), ``fitness``
(named presets returning named terms), ``ga`` (the report's GA done right),
``neat_run`` (neat-python with its determinism bugs worked around),
``evaluate`` (serial, process pool and Dask evaluation), ``checkpoint``,
``genome_io`` (best.json / best.pkl), ``reporting`` (stats.csv, plots) and
``runner`` (the generation loop behind ``swingbullet evolve``).
"""
