"""Reports of evaluations: figures (extra ``plot``) and an offline HTML page.

=================  ==============================================================================
``tables``         Tables I and II as cells of text: one formatter for terminal and page
``figures``        figures of trials (PNG, PDF, SVG): maps with trajectories, beliefs over time
``plots``          figures of an evaluation, drawn with matplotlib
``pool``           a helper process that draws the figures while this process works on
``html``           ``index.html``: the report page, self-contained and offline
``fitreport``      the report of a fit or a sweep: profile curves, heat-maps, ``index.html``
=================  ==============================================================================
"""
