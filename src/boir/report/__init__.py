"""Reports of evaluations: figures (extra ``plot``) and an offline HTML page."""
