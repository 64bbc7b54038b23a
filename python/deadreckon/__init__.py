"""Vehicle dead reckoning through GNSS outages, from Python.

The ``deadreckon`` crate's readers, replay, drift benchmark, simulator and fusion filter,
with pandas DataFrames out and the command line's numbers and messages:

- :func:`read_fixes` -- the GNSS epochs of a log (``deadreckon fixes``);
- :func:`replay` -- a log through a navigator, an estimate every few seconds
  (``deadreckon replay``);
- :func:`drift` -- the drift benchmark (``deadreckon drift --json``);
- :func:`simulate` -- a simulated drive with ground truth (``deadreckon simulate``);
- :class:`Fusion` -- the fusion filter fed sample by sample or array by array;
- :mod:`deadreckon.fleet` -- the drift benchmark over many logs, on Dask.

Errors are :class:`UsageError` (a ``ValueError``: a bad argument) and :class:`InputError`
(an ``OSError``: input that cannot be read), with the command line's message.
"""

from __future__ import annotations

import json
import os
from typing import Any, Iterable, Optional, Sequence, Union

import pandas as pd

from . import _native
from ._frames import frame
from ._native import Fusion, InputError, UsageError

__all__ = [
    "Fusion",
    "InputError",
    "UsageError",
    "drift",
    "read_fixes",
    "replay",
    "simulate",
    "METHODS",
    "DRIFT_METHODS",
    "SCENARIOS",
    "READER_OPTIONS",
]

__version__ = "0.1.0"

#: The navigators, in the order the drift benchmark reports them.
METHODS = tuple(_native.METHODS)
#: What the drift benchmark scores by default, in its order: the navigators, then
#: ``"smoothed"`` (the fixed-interval smoother over the fusion filter's run).
DRIFT_METHODS = tuple(_native.DRIFT_METHODS)
#: The simulator's scenarios.
SCENARIOS = tuple(_native.SCENARIOS)
#: The keyword arguments every log-reading function takes (the command line's reader
#: options): ``format`` (``"auto"``, ``"nmea"``, ``"log"``, ``"gnsslogger"``, ``"csv"``),
#: ``date`` (for logs whose sentences carry none), ``map`` (a CSV column mapping),
#: ``mount``, ``rollover_floor``, ``uere_m``, ``time_reset_after``, ``accept_no_checksum``,
#: ``time_jump_s``.
READER_OPTIONS = tuple(_native.READER_OPTIONS)

PathLike = Union[str, "os.PathLike[str]"]


def read_fixes(path: PathLike, **reader_options: Any) -> pd.DataFrame:
    """The GNSS epochs of a log (a file, or a directory of per-sensor files), one row each.

    Columns as ``deadreckon fixes`` prints them -- ``time`` (UTC ``datetime64``, NaT when
    the log gives none), ``lat``, ``lon``, ``alt_m``, ``fix`` (category), ``sats``
    (nullable integer), ``hdop``, ``speed_mps``, ``course_deg``, ``sigma_m`` -- then
    ``t_s``, the log's own clock in seconds. Unknown values are NaN.

    ``df.attrs["reader"]`` holds the accounting: every line accepted or rejected under a
    reason (``rejected_by_reason``), the first rejected lines and the CLI's summary line.
    """
    cols, attrs = _native.read_fixes(os.fspath(path), **reader_options)
    return frame(cols, attrs)


def replay(
    path: PathLike,
    method: str = "fusion",
    every: float = 1.0,
    smooth: bool = False,
    mount: Optional[str] = None,
    cal: Optional[PathLike] = None,
    gnss_latency_s: Optional[float] = None,
    **reader_options: Any,
) -> pd.DataFrame:
    """A log through a navigator: an estimate every ``every`` seconds of log time, during
    outages too, exactly as ``deadreckon replay`` computes them (full precision here; the
    CLI rounds when it prints).

    ``method``: ``"fusion"``, ``"hold"``, ``"cv"`` or ``"paper"``. ``smooth=True``: the
    fixed-interval smoother over the fusion filter's run (``replay --smooth``; fusion
    only), every outage constrained at both ends; ``mode``, ``since_fix_s`` and
    ``dist_since_fix_m`` stay as the forward pass saw them. ``mount``: the sensor mounting,
    ``"auto"`` (the default: found from the data) or fixed (``"x=-z,y=x,z=-y"``,
    ``"rpy=R,P,Y"``, optionally with ``";acc=-"``, ``";gyr=-"``). ``cal``: a calibration
    file from ``deadreckon calibrate``. ``gnss_latency_s``: the receiver's latency
    (default 0). Also ``yaw_source`` (``"z"`` or ``"gravity"``), ``reorder_window_s`` and
    the reader options (:data:`READER_OPTIONS`).

    Columns: ``time`` (UTC), ``lat``, ``lon``, ``heading_deg``, ``speed_mps``,
    ``sigma_e_m``, ``sigma_n_m``, ``radius95_m``, ``mode`` (category: init, gnss, dr,
    degraded), ``since_fix_s``, ``dist_since_fix_m``, then ``t_s`` (the log's clock, s).
    ``df.attrs`` holds the reader's and the dead reckoner's counters, ``mount`` (the
    mounting used, as the CLI's summary line ends) and ``warnings`` (the CLI's
    ``warning:`` lines about the mounting).
    """
    kw = dict(reader_options)
    if mount is not None:
        kw["mount"] = mount
    if cal is not None:
        kw["cal"] = os.fspath(cal)
    if gnss_latency_s is not None:
        kw["gnss_latency_s"] = gnss_latency_s
    cols, attrs = _native.replay(
        os.fspath(path), method=method, every=every, smooth=smooth, **kw
    )
    return frame(cols, attrs)


def drift(
    path: Optional[PathLike] = None,
    outages: Union[float, str, Sequence[float]] = (30, 60, 120),
    methods: Optional[Union[str, Sequence[str]]] = None,
    seed: int = 1,
    **options: Any,
) -> dict:
    """The drift benchmark: the same dict as ``deadreckon drift [FILE] --json`` writes.

    With ``path``, the log is replayed with GNSS withheld in outage windows of each length
    in ``outages`` (seconds), and every method in ``methods`` (default: all of
    :data:`DRIFT_METHODS`, ``"smoothed"`` included, as the CLI) is scored
    against the log's truth records, or the withheld fixes. Without it, a simulated drive
    (``scenario="mixed"``, ``minutes=30``, ``gnss_hz=1``, ``sim_cal="fitted"``,
    ``drives=1``). Other options, as the CLI's: ``every``, ``cal``, ``gnss_latency_s``,
    ``yaw_source``, ``reorder_window_s``, ``sensors`` (``"gnss,speed,gyro"``: the others'
    records left out) and the reader options (``mount`` is ``"auto"`` by default).

    ``{"outages": N, "methods": {method: {"60": {"count", "err_end_median_m",
    "err_end_max_m", "err_mean_m", "d_over_s_median_pct", "d_over_s_p95_pct", "cep50_m", "cep95_m",
    "err_at_s": {"10": m, ...}, "heading_err_rms_deg", "consistency"}}}}``
    """
    p = None if path is None else os.fspath(path)
    return json.loads(
        _native.drift_json(p, outages=outages, methods=methods, seed=seed, **options)
    )


def simulate(
    scenario: str = "mixed",
    minutes: float = 30,
    seed: int = 1,
    **options: Any,
) -> Union[str, list]:
    """A simulated drive with ground truth (``deadreckon simulate``).

    With ``out=PATH`` the log is written there (the crate's own format, byte for byte what
    ``deadreckon simulate --out PATH`` writes) and the path is returned; without it, the
    records, as dicts (``{"kind": "fix" | "mag" | "acc" | "gyr" | "spd" | "truth",
    "t_s": ..., ...}``) that :meth:`Fusion.push_record` takes and ``pandas.DataFrame``
    tabulates. Also ``gnss_hz`` (1--10).
    """
    if "out" in options and options["out"] is not None:
        options["out"] = os.fspath(options["out"])
    return _native.simulate(scenario=scenario, minutes=minutes, seed=seed, **options)
