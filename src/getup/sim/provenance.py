"""The provenance of a simulation or a Monte Carlo: versions, platform and date."""

from __future__ import annotations

import platform
from datetime import UTC, datetime

import casadi as ca
import numpy as np

from getup import numerics
from getup._version import __version__


def provenance() -> dict:
    """Versions and platform for a simulation's or Monte Carlo's JSON."""
    return {"getup": __version__, "casadi": ca.__version__, "numpy": np.__version__,
            "numerics": numerics.report(),
            "python": platform.python_version(), "platform": platform.platform(),
            "date": datetime.now(UTC).isoformat(timespec="seconds")}
