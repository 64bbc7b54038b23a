"""The drift benchmark over a fleet's logs, on Dask.

:func:`drift_many` scores every log with :func:`deadreckon.drift` (the same numbers as
``deadreckon drift FILE --json``, log by log) and gathers one row per (log, method, outage
length). Each log is read, scored and dropped inside its task, and only the rows come back,
so memory stays flat in the number of logs. ``python -m deadreckon.fleet`` does the same
from a shell.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple, Union

import pandas as pd

import deadreckon
from deadreckon import _native

__all__ = ["drift_many", "iter_drift", "rows_of", "COLUMNS"]

#: The leading columns of every row; the drift JSON's keys for the method and outage
#: follow, then ``error``.
COLUMNS = ("log", "method", "outage_s")

Path = Union[str, "os.PathLike[str]"]


def _methods(methods: Optional[Union[str, Sequence[str]]]) -> List[str]:
    """The method names in the order asked (the report's order, ``smoothed`` included, by
    default)."""
    if methods is None:
        return list(deadreckon.DRIFT_METHODS)
    names = methods.split(",") if isinstance(methods, str) else list(methods)
    out: List[str] = []
    for n in (str(x).strip().lower() for x in names):
        if n and n not in out:
            out.append(n)
    return out


def _outages(outages: Union[float, str, Sequence[float]]) -> List[float]:
    if isinstance(outages, (int, float)):
        return [float(outages)]
    if isinstance(outages, str):
        return [float(x) for x in outages.split(",") if x.strip()]
    return [float(x) for x in outages]


def _seconds_key(s: float) -> str:
    """The JSON's key for an outage length: ``60.0`` -> ``"60"``, ``7.5`` -> ``"7.5"``."""
    return str(int(s)) if float(s).is_integer() else repr(float(s))


def rows_of(log: str, result: dict, methods: Sequence[str], outages: Sequence[float]) -> List[dict]:
    """The rows of one log's drift JSON: one per method and outage length, in the order
    asked, with ``err_at_s`` flattened to ``err_at_s.10``, ``err_at_s.30``, ... (the
    ``pandas.json_normalize`` names)."""
    rows = []
    for m in methods:
        per = result["methods"].get(m, {})
        for o in outages:
            summary = per.get(_seconds_key(o))
            if summary is None:
                continue
            row: Dict[str, Any] = {"log": log, "method": m, "outage_s": float(o)}
            for k, v in summary.items():
                if isinstance(v, dict):
                    for kk, vv in v.items():
                        row[f"{k}.{kk}"] = vv
                else:
                    row[k] = v
            row["error"] = None
            rows.append(row)
    return rows


def _error_row(log: str, e: BaseException) -> dict:
    return {"log": log, "method": None, "outage_s": None, "error": str(e) or type(e).__name__}


def score(log: str, outages: Sequence[float], methods: Optional[Sequence[str]], options: dict) -> List[dict]:
    """One log's rows; a log that fails gives one row whose ``error`` says why (the
    command line's message)."""
    try:
        result = deadreckon.drift(log, outages=list(outages), methods=methods, **options)
    except Exception as e:  # noqa: BLE001 - every failure becomes a row, the others go on
        return [_error_row(log, e)]
    return rows_of(log, result, _methods(methods), outages)


def _check(outages, methods, options) -> Tuple[List[float], Optional[List[str]]]:
    """Refuses bad arguments once, before any log is read, with the CLI's messages."""
    outs = _outages(outages)
    ms = None if methods is None else _methods(methods)
    _native.drift_check(True, outages=outs, methods=ms, **options)
    return outs, ms


def iter_drift(
    paths: Iterable[Path],
    outages: Union[float, str, Sequence[float]] = (60,),
    methods: Optional[Union[str, Sequence[str]]] = None,
    engine: str = "dask",
    client: Any = None,
    workers: Optional[int] = None,
    processes: bool = False,
    **options: Any,
) -> Iterator[Tuple[int, List[dict]]]:
    """``(index, rows)`` for each log as soon as it is scored (in completion order under
    Dask); :func:`drift_many` collects them."""
    logs = [os.fspath(p) for p in paths]
    outs, ms = _check(outages, methods, options)
    if engine == "local":
        for i, log in enumerate(logs):
            yield i, score(log, outs, ms, options)
        return
    if engine != "dask":
        raise deadreckon.UsageError(f"engine {engine!r}: want 'dask' or 'local'")
    yield from _dask(logs, outs, ms, options, client, workers, processes)


def _dask(logs, outs, ms, options, client, workers, processes) -> Iterator[Tuple[int, List[dict]]]:
    from distributed import Client, LocalCluster, as_completed

    own = client is None
    cluster = None
    if own:
        n = workers or os.cpu_count() or 1
        # Threads by default: a log is scored in Rust without the GIL, so workers in this
        # process run in parallel, and they start in a fraction of the time a process takes.
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes, dashboard_address=":0")
        client = Client(cluster)
    try:
        nthreads = sum(client.nthreads().values()) or 1
        # A few tasks in flight per worker thread: the workers are never idle, and the
        # futures held stay bounded whatever the number of logs.
        window = 4 * nthreads
        todo = iter(enumerate(logs))
        index = {}

        def submit_next():
            nxt = next(todo, None)
            if nxt is None:
                return None
            i, log = nxt
            f = client.submit(score, log, outs, ms, options, pure=False)
            index[f.key] = i
            return f

        first = [f for f in (submit_next() for _ in range(window)) if f is not None]
        ac = as_completed(first)
        for f in ac:
            i = index.pop(f.key)
            try:
                rows = f.result()
            except Exception as e:  # noqa: BLE001 - a lost worker fails one log, not the run
                rows = [_error_row(logs[i], e)]
            f.release()
            nf = submit_next()
            if nf is not None:
                ac.add(nf)
            yield i, rows
    finally:
        if own:
            client.close()
            cluster.close()


def drift_many(
    paths: Iterable[Path],
    outages: Union[float, str, Sequence[float]] = (60,),
    methods: Optional[Union[str, Sequence[str]]] = None,
    engine: str = "dask",
    client: Any = None,
    workers: Optional[int] = None,
    processes: bool = False,
    **options: Any,
) -> pd.DataFrame:
    """The drift benchmark over many logs: one row per (log, method, outage length).

    Columns: ``log`` (the path as given), ``method``, ``outage_s``, then the drift JSON's
    keys for that method and outage (``count``, ``err_end_median_m``, ``err_end_max_m``,
    ``err_mean_m``, ``d_over_s_median_pct``, ``d_over_s_p95_pct``, ``cep50_m``, ``cep95_m``,
    ``err_at_s.10``, ..., ``heading_err_rms_deg``, ``consistency``), and ``error``: None,
    or why the log could not be scored (its one row then has no figures). The figures are
    those of ``deadreckon drift LOG --json``, log by log. ``methods=None``: what the CLI
    scores by default, :data:`deadreckon.DRIFT_METHODS` (``smoothed`` included).

    ``engine="dask"`` runs the logs on a Dask cluster: ``client`` (a
    ``dask.distributed.Client``, local or many machines: nothing else changes), or, with
    ``client=None``, a local cluster of ``workers`` workers (default: one per core) started
    and closed here: threads of this process (the scoring runs in Rust without the GIL), or
    processes with ``processes=True``. ``engine="local"`` runs them one after another in this process.
    ``options`` are :func:`deadreckon.drift`'s (``seed``, ``every``, ``cal``, reader
    options, ...), the same for every log.
    """
    logs = [os.fspath(p) for p in paths]
    got: Dict[int, List[dict]] = {}
    for i, rows in iter_drift(logs, outages, methods, engine, client, workers, processes, **options):
        got[i] = rows
    rows = [r for i in range(len(logs)) for r in got.get(i, [])]
    df = pd.DataFrame(rows)
    if df.empty:
        df = pd.DataFrame(columns=[*COLUMNS, "error"])
    if "count" in df.columns:
        df["count"] = df["count"].astype("Int64")  # a failed log's row has none
    lead = [*COLUMNS]
    rest = [c for c in df.columns if c not in lead and c != "error"]
    return df[lead + rest + ["error"]]
