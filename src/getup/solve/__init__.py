"""Solving: IPOPT (:mod:`~getup.solve.ipopt`, the one module that calls ``nlpsol``), stage
plans and strategies, the runner that folds a plan over its stages, equilibrium poses."""
