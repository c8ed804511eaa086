"""The physics of the planar humanoid: parameters, kinematics, dynamics, contact law, foot.

Symbolic (CasADi) expressions of one state, written once and used by the transcription,
the initial guesses, the equilibrium poses and the simulator. Imports only :mod:`getup.io`.
"""
