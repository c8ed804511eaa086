"""The humanoid as the data formats name it: its five links, joints and contact points.

Every file format of getup (task files, run folders, simulations) is written for this
body; the physics in :mod:`getup.model` and the independent checker in :mod:`getup.check`
take the sizes and names from here.
"""

NLINK = 5
"""Number of links, of actuated joints and of contact points of the humanoid."""

JOINT_NAMES = ("ankle", "knee", "hip", "shoulder", "elbow")
"""Name of joint j = 1..5 (index j - 1); q_j and u_j belong to it."""

CONTACT_NAMES = ("knee", "hip", "shoulder", "elbow", "hand")
"""Name of contact point i = 1..5 (index i - 1), the joint position O_i."""
