"""What reads results: Rerun recordings and viewers (:mod:`.recording`, its 3-D scene in
:mod:`.recording_scene`, columns in :mod:`.rerun_columns`, where they go in :mod:`.targets`),
figures (:mod:`.plot`) and rule surfaces (:mod:`.rule_surface`).

Imports :mod:`rcsmflc.runs` and below; runs no physics of its own.
"""
