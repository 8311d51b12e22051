"""Campaigns: many lockstep runs of one scenario (Monte Carlo, sweeps), on Dask distributed.

``spec`` (the campaign file), ``runlist`` (rows), ``execute`` (one run), ``engine`` (Dask),
``results`` (results.parquet), ``report`` (report.md, PNGs, sensitivity), ``refly``.
"""
