"""Running the ``getup`` command line in-process for the tests."""

from __future__ import annotations

from getup.cli import main


def run_cli(args: list[str], capsys) -> tuple[int, str, str]:
    """Exit code, stdout and stderr of ``getup ARGS`` (argparse's exits included)."""
    try:
        code = main(args)
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err
