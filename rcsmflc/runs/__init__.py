"""Runs: scenario files and their schema (:mod:`.scenario`), the law tables checked against
the registry (:mod:`.laws`), the run loops that wire a controller to a plant
(:mod:`.runner`, :mod:`.rover_run`), traces and summaries (:mod:`.trace`), metrics
(:mod:`.metrics`), sweeps (:mod:`.sweep`) and how a run is stopped (:mod:`.stops`).

Imports :mod:`rcsmflc.control` and :mod:`rcsmflc.plants`, never :mod:`rcsmflc.views`.
"""
