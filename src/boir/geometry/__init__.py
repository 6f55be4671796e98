"""Geometry: maps, path-length fields and poses turned into observations.

=================  ==============================================================================
``grid``           occupancy grids, world ↔ cell, costmap inflation and planner cell costs
``fields``         path-length fields per goal (cost-aware eikonal solver), bilinear lookup
``observe``        pose + fields + goals → angle, path length, straight-line distance, term
=================  ==============================================================================
"""
