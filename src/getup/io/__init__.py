"""Formats: typed TOML records, the shipped data files, tasks, run folders and time grids.

The bottom layer: it imports nothing else of getup, so the physics (:mod:`getup.model`)
and the independent checker (:mod:`getup.check`) can both build on it.
"""
