"""Design studies: a base machine and task, axes to vary, their cases run on Dask.

- :mod:`.spec`: the study file, checked before any case runs, and its cases;
- :mod:`.sweep`: the cases in batches on a Dask cluster (local or given), rows as they
  finish;
- :mod:`.store`: the Parquet dataset, one part per finished batch, resumable.
"""
