"""The MuJoCo engine of ``getup simulate --engine mujoco`` (docs/mujoco.md).

- :mod:`.settings`: :class:`MujocoSettings`, the one documented default of MuJoCo's options;
- :mod:`.mjcf`: the MJCF of a run's body, built from its ``summary.json`` alone;
- :mod:`.measure`: the sole's and the points' contact forces, the foot pose;
- :mod:`.footfalls`: lift / tip / slip judged from the free foot's motion;
- :mod:`.engine`: the loop (the existing controllers fed MuJoCo's joint state and the
  measured sole force), the settle phase and the replay.
"""
