"""The journal: every finished row of a sweep folder, one JSON object a line, appended at once.

``DIR/journal.jsonl`` is appended (and fsync'ed) as each item finishes, so a killed client
loses no finished row. Reading takes the last row of each key; a line cut short by a crash,
or a row whose fields are not of their kinds (:data:`ROW_KINDS`, an edited journal), is
skipped, so its item runs again. Rows of items no longer in the spec stay in the journal
and out of the results.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from getup.io.outputs import JOURNAL as JOURNAL  # the sweep folder's mark (io/outputs.py)
from getup.io.records import ConfigError

_NUMBER = (int, float)
ROW_KINDS = {"key": str, "status": str, "success": bool, "check": str, "run": str,
             "iterations": (int, type(None)), "wall_s": (*_NUMBER, type(None)),
             "objective": (*_NUMBER, type(None)), "stage_iterations": list}
"""The fields of a row the outputs read, and their kinds."""


def well_formed(row: Any) -> bool:
    """Whether ``row`` is an object with every field of :data:`ROW_KINDS` of its kind."""
    if not isinstance(row, dict):
        return False
    for key, kind in ROW_KINDS.items():
        value = row.get(key)
        if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
            return False
    return all(v is None or (isinstance(v, int) and not isinstance(v, bool))
               for v in row["stage_iterations"])


def ok(row: dict[str, Any]) -> bool:
    """An item that solved and did not fail ``getup check`` ('none': not checked)."""
    return bool(row.get("success")) and row.get("check") != "fail"


class Journal:
    """Append-only rows of one sweep folder.

    Parameters
    ----------
    folder : Path
        The sweep folder; the journal is ``folder / "journal.jsonl"``.
    """

    def __init__(self, folder: Path) -> None:
        self.path = Path(folder) / JOURNAL

    def read(self) -> dict[str, dict[str, Any]]:
        """The last row of each key (a truncated or malformed line is skipped).

        Raises
        ------
        ConfigError
            ``field="out"``: the journal is a folder or cannot be read.
        """
        rows: dict[str, dict[str, Any]] = {}
        try:
            lines = self.path.read_bytes().decode("utf-8", errors="replace").splitlines()
        except FileNotFoundError:
            return rows
        except OSError as exc:
            raise ConfigError(f"{self.path}: cannot read the sweep's journal "
                              f"({exc.strerror or exc})", field="out") from None
        for line in lines:
            try:
                row = json.loads(line)
            except (json.JSONDecodeError, RecursionError):
                continue
            if well_formed(row):
                rows[row["key"]] = row
        return rows

    def append(self, row: dict[str, Any]) -> None:
        """Append one row, on disk before this returns."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        data = (json.dumps(row, default=str) + "\n").encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            if os.fstat(fd).st_size and not self._ends_with_newline():
                data = b"\n" + data  # a line cut short by a crash stays a line of its own
            os.write(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)

    def _ends_with_newline(self) -> bool:
        with self.path.open("rb") as fh:
            fh.seek(-1, os.SEEK_END)
            return fh.read(1) == b"\n"
