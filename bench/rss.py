"""Resident memory of this process between marks (Linux ``/proc/self``), for the benchmarks.

:class:`StageMemory` records, at every :meth:`~StageMemory.mark`, the resident set now
(``VmRSS``) and the highest one since the previous mark (``VmHWM``, reset after each mark
by writing 5 to ``/proc/self/clear_refs``), so every stage gets its own peak.  The reset
also resets what ``getrusage`` reports as ``ru_maxrss``: use :attr:`~StageMemory.peak_mb`
(the largest stage peak) for the peak of the whole run.
"""

from __future__ import annotations

from pathlib import Path

STATUS, CLEAR = Path("/proc/self/status"), Path("/proc/self/clear_refs")


def status_mb() -> dict:
    """VmRSS and VmHWM of this process [MB] (0 where /proc is missing)."""
    try:
        lines = STATUS.read_text().splitlines()
    except OSError:
        return {"VmRSS": 0.0, "VmHWM": 0.0}
    found = {}
    for line in lines:
        key, _, rest = line.partition(":")
        if key in ("VmRSS", "VmHWM"):
            found[key] = int(rest.split()[0]) / 1024
    return found


class StageMemory:
    """The resident memory at every mark and its peak since the previous one [MB]."""

    def __init__(self):
        self.stages: dict[str, dict] = {}
        self.peak_mb = 0.0
        self.mark("start")

    def mark(self, name: str) -> dict:
        """Record ``name`` (RSS now, peak since the last mark) and reset the peak."""
        s = status_mb()
        entry = {"rss_mb": round(s["VmRSS"], 1), "peak_mb": round(s["VmHWM"], 1)}
        key, i = name, 2
        while key in self.stages:
            key, i = f"{name} ({i})", i + 1
        self.stages[key] = entry
        self.peak_mb = max(self.peak_mb, s["VmHWM"])
        try:
            CLEAR.write_text("5")
        except OSError:
            pass
        return entry
