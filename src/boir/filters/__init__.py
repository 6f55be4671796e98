"""The numeric core: observation models, the Bayes filter and every recogniser.

Arrays in, arrays out: no file, no printing, no global state but the method registry.

=================  ==============================================================================
``models``         observation likelihoods (angle, path length, RBII-1, ECF, CTG), the sticky
                   transition and the AIRM action vector: pure functions (paper Eq. 1-8)
``bayes``          predict and update in log space, normalisation
``params``         the parameter objects of every method (one set of defaults, units, ranges)
``recognizers``    the class and function forms of each method family, and the optional
                   capabilities of a class form as protocols (fast step, goal changes, timing)
``kernels``        each family's step log-likelihood over settings × trials (the batched kernel)
``fitrules``       the coordinates a method is fitted in (BOIR's rates, AIRM's tB/λ)
``methods``        the registry: a :class:`~boir.filters.methods.Method` owns all a method can do
``config``         :class:`~boir.filters.config.MethodConfig` and named variants: which
                   parameters each method runs with
=================  ==============================================================================
"""
