"""Files in and out: every format boir reads or writes, through the bounded readers.

Bad input becomes a :class:`~boir.errors.BoirError` naming the file and field; the
layers below never touch a file.

=================  ==============================================================================
``files``          input files read safely: regular files only, never more than a size limit
``yamlfile``       the one YAML loader of boir's input files, with its limits
``erl``            the published recordings, in the authors' ``data_collection`` layout
``trials``         boir's own trial folders: plain CSV tables and a JSON manifest (version 2)
``trajectories``   pose tables: ``scenario,trial,step,t,x,y,yaw`` CSV files
``events``         events CSV: intent changes and clicks of your own recordings
``mapfile``        ROS map_server maps (YAML + PGM) ⇄ :class:`~boir.geometry.grid.OccupancyGrid`
``goals``          goal-set YAML files
``paramsfile``     parameter files: named variants of the registered methods (YAML)
``fieldcache``     a folder of solved path-length fields, kept across runs
``results``        an evaluation's CSV files (``per_trial.csv``, ``table1.csv``, ...)
``runrecord``      ``boir-run.json``: what a boir run wrote into its output folder
``outdir``         output folders that never lose what the user had
``groupsfile``     the groups CSV of ``boir fit --groups``: which trials are held out together
``fitfiles``       a fit's ``cv.csv`` and ``fit.json``
``sweepfile``      a sweep's ``sweep.csv``
``observationsfile`` replay's ``observations.csv``: the observations of every step
``bags``           ROS 1 and ROS 2 bags: poses, maps and clicks in, beliefs out (``bag`` extra)
=================  ==============================================================================
"""
