"""Fitting: the batched engine and everything ``boir fit`` and ``boir sweep`` need.

=================  ==============================================================================
``batch``          every registered method's filter over settings × trials at once (log space)
``fit``            fit spaces, the objective, multi-start L-BFGS-B, cross-validation, sweeps
``cluster``        the Dask execution backend for fit starts × folds and sweep chunks
=================  ==============================================================================
"""
