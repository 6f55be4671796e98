"""Fitting: the batched engine and everything ``boir fit`` and ``boir sweep`` need.

=================  ==============================================================================
``batch``          every registered method's filter over settings × trials at once (log space)
``space``          fit spaces: the parameters a fit moves, their bounds, BOIR's rates
``objective``      one method's log-loss over trials in log-parameter space, with its gradient
``plan``           fit tasks (one start of one method on one fold), their plan and :func:`fit`
``cv``             folds, default against fitted parameters on held-out trials, profiles
``sweep``          a grid of settings scored on the trials, in chunks a runner executes
``cluster``        the Dask execution backend for fit starts × folds and sweep chunks
=================  ==============================================================================
"""
