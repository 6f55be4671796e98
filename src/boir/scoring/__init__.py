"""Scoring: per-trial metrics, the paper's statistics and the evaluation of many trials.

=================  ==============================================================================
``metrics``        accuracy, log-loss, earliness and switches of one trial and its segments
``stats``          Table I aggregates, paired tests with Bonferroni correction, effect sizes, η²
``evaluation``     :func:`~boir.scoring.evaluation.evaluate`: methods × trials → tables;
                   :class:`~boir.scoring.evaluation.MethodConfig`, the parameters it runs with
=================  ==============================================================================
"""
