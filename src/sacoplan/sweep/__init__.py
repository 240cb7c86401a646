"""Failure sweeps: many what-if variants re-planned in parallel and compared with the baseline
(docs/sweep.md). The variants are ``sacoplan.whatif`` change records; the tasks run through
``sacoplan.execute`` (a local process pool or a Dask cluster)."""
