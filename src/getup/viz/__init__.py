"""Seeing a run: figures, animations and the HTML report. Reads run folders only (through
:mod:`getup.io.runs`) and rebuilds the body from their ``summary.json``."""
