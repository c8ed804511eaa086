"""The optimal control problem of one stage, transcribed to an NLP (no solver here).

:mod:`~getup.ocp.stage` builds one interval's rows once, :mod:`~getup.ocp.problem` maps it
over the grid with the decision-vector :mod:`~getup.ocp.layout`, exact derivatives come
from :mod:`~getup.ocp.assembly` and optional C code from :mod:`~getup.ocp.jit`.
"""
