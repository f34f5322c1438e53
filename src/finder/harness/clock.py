"""Clock times of a recorded day: "HH:MM" <-> seconds since the day's start."""

from __future__ import annotations


def clock_seconds(clock: str) -> float:
    """ "HH:MM" or "HH:MM:SS" -> seconds since midnight."""
    parts = [float(x) for x in clock.strip().split(":")]
    while len(parts) < 3:
        parts.append(0.0)
    return parts[0] * 3600 + parts[1] * 60 + parts[2]


def format_clock(seconds: float, start_clock: str = "00:00") -> str:
    """Seconds since the day's start -> "HH:MM" on the clock."""
    t = clock_seconds(start_clock) + seconds
    h, m = divmod(int(round(t / 60.0)), 60)
    return f"{h % 24:02d}:{m:02d}"
