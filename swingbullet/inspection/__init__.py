"""Inspecting evolved riders: what evolution found and why it works.

Modules: ``source`` (load a genome from best.json, a run directory or, with
trust, a pickle), ``genome_view`` (the network as a graph: table, pruning,
JSON), ``drawing`` (matplotlib network drawing), ``phase`` (pump-phase
analysis, the report's figure 42), ``action_map`` (actions over swing angle and
rate, the report's figures 55/56), ``replay`` (run a genome and analyse the
episode), ``comparison`` (several genomes side by side) and ``export``
(a portable network file).
"""
