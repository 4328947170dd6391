"""Run-control helpers that a deck alone does awkwardly (LIGGGHTS scripts have no while loop
with a live progress line): e.g. consolidating until the kinetic energy has decayed."""

from __future__ import annotations

import sys
import time
from typing import Callable, Optional, TextIO


def run_until_below(lmp, read_value: Callable[[], float], threshold: float, chunk: int,
                    max_steps: int, label: str = "value", out: Optional[TextIO] = sys.stdout) -> int:
    """Run ``chunk`` steps at a time until ``read_value() < threshold`` or ``max_steps``.

    Returns the number of steps run. Prints one progress line per chunk (steps, value, rate).
    Raises RuntimeError when the threshold is not reached, so a pipeline never continues
    from an unconsolidated state.
    """
    if chunk <= 0 or max_steps <= 0:
        raise ValueError(f"chunk ({chunk}) and max_steps ({max_steps}) must be positive")
    done = 0
    start = time.monotonic()
    value = read_value()
    while value >= threshold:
        if done >= max_steps:
            raise RuntimeError(f"{label} = {value:.4g} still >= {threshold:.4g} after {done} steps")
        lmp.command(f"run {chunk} pre no post no")
        done += chunk
        value = read_value()
        if out is not None:
            rate = done / max(time.monotonic() - start, 1e-9)
            print(f"[consolidate] steps {done} {label} {value:.4g} (target < {threshold:.4g}) "
                  f"{rate:.0f} steps/s", file=out, flush=True)
    return done
