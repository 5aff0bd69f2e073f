"""One-sample measurement: run one scene's decks and read them back into its result.

A lattice run and its spectral ratio, a packing's preparation, its strain probe, the plan and the
analysis of its wave (receivers, coherent slabs, space-time FFT, modes), the packing spectral
ratio and the batch-job stages. Multi-sample loops live in :mod:`granwave.studies`; nothing here
imports from there.
"""
