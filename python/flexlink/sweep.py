"""Parameter sweeps of an arm file, on this process or on dask.distributed.

A sweep is a grid or list of key-path overrides of an arm file and the scalar results wanted
(docs/cli.md "Sweeps"; the same file as `flexlink sweep ARM.yaml SWEEP.yaml`). Each case runs in
C++ (flexlink._flexlink.sweep_cases) and gives one row; the table is the CLI's, byte for byte.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _flexlink as _core


@dataclass
class SweepTable:
    """The rows of a sweep, in case order.

    columns: index, the override keys, status, the result columns, message.
    rows:    one dict per case: {"index", "values" (the keys' YAML text), "status" ("ok";
             "outside_model": completed beyond the model's deflection limit, docs/models.md;
             "failed": the run stopped, outputs up to then, or the case failed otherwise, e.g.
             out of memory; "invalid": the case was refused),
             "message", "results" (floats, NaN where not available)}.
    csv:     the table as `flexlink sweep` writes it (the header only for shard 0).
    """
    columns: List[str]
    result_columns: List[str]
    keys: List[str]
    rows: List[dict]
    csv: str

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> np.ndarray:
        """A result column as floats, or a key / status / message column as strings."""
        if name in self.result_columns:
            k = self.result_columns.index(name)
            return np.array([r["results"][k] for r in self.rows], dtype=float)
        if name in self.keys:
            k = self.keys.index(name)
            return np.array([r["values"][k] for r in self.rows], dtype=object)
        if name in ("status", "message"):
            return np.array([r[name] for r in self.rows], dtype=object)
        if name == "index":
            return np.array([r["index"] for r in self.rows], dtype=int)
        raise KeyError(f"no column {name!r} (columns: {', '.join(self.columns)})")

    def to_csv(self, path: Union[str, "os.PathLike[str]"]) -> None:
        with open(path, "w", encoding="utf-8", newline="") as out:
            out.write(self.csv)


def _text_of(source: Any, kind: str) -> Tuple[str, str]:
    """(YAML text, name for messages) of a path, an Arm (the text it was read from), or a dict."""
    if isinstance(source, Mapping):
        return json.dumps(source, indent=1), f"<{kind} dict>"
    if isinstance(source, _core.Arm):
        return source.text, source.path
    path = os.fspath(source)
    with open(path, "r", encoding="utf-8") as f:
        return f.read(), path


#: The largest worker count `sweep` starts a LocalCluster with (docs/cli.md "Limits of arm files").
MAX_WORKERS = 256


def _count(value: Any, name: str, largest: Optional[int] = None) -> Optional[int]:
    """None, or a whole number >= 1 (and <= largest); ValueError naming the argument otherwise."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1 or (
            largest is not None and value > largest):
        bound = f"1..{largest}" if largest is not None else ">= 1"
        raise ValueError(f"{name}: expected None or a whole number {bound}, got {value!r}")
    return int(value)


def _run_chunk(arm_text: str, arm_path: str, spec_text: str, spec_path: str, base: list,
               indices: Sequence[int], links: int) -> list:
    """A worker's task: the rows of `indices` (the spec is re-read: plain text travels)."""
    spec = _core.read_sweep_text(spec_text, spec_path, base)
    return _core.sweep_cases(arm_text, arm_path, spec, list(indices), links)


def sweep(arm: Any, spec: Any, *, scheduler: str = "local", workers: Optional[int] = None,
          client: Any = None, shard: Optional[Tuple[int, int]] = None,
          overrides: Optional[Mapping[str, Any]] = None,
          chunk_size: Optional[int] = None) -> SweepTable:
    """Runs every case of a sweep and gathers one row per case.

    arm:       the arm file (a path, an Arm with the overrides it was loaded with, or a dict in
               the arm schema).
    spec:      the sweep (a path to SWEEP.yaml or a dict), e.g.
               {"scenario": "fig9", "grid": {"payload.mass": [0.0, 0.1, 0.2]},
                "outputs": ["peak_tip_deflection", "frequencies"]}.
    scheduler: "local": a dask.distributed LocalCluster of `workers` processes (default: the
               number of cores), closed afterwards; "serial": this process, no dask; or a
               scheduler address ("tcp://host:8786") of a running cluster.
    client:    an existing dask.distributed Client (overrides scheduler).
    workers:   the LocalCluster's processes, 1..MAX_WORKERS (256); None: the number of cores.
    shard:     (i, n): only the i-th of n contiguous slices, as `flexlink sweep --shard i/n`.
    overrides: {key path: value} applied to every case first (the CLI's --set).
    chunk_size: cases per dask task, >= 1 (None: about four tasks per worker).
    A case that fails is a row with status "failed" or "invalid" and its message, never an
    exception of the sweep.
    """
    from . import _override_pairs
    workers = _count(workers, "workers", MAX_WORKERS)
    chunk_size = _count(chunk_size, "chunk_size")
    arm_text, arm_path = _text_of(arm, "arm")
    spec_text, spec_path = _text_of(spec, "sweep")
    # an Arm's own overrides first (the arm as it was loaded), then the sweep's
    pairs = (list(arm.overrides) if isinstance(arm, _core.Arm) else []) + \
        _override_pairs(overrides)
    parsed = _core.read_sweep_text(spec_text, spec_path, pairs)
    base = _core.arm_from_text(arm_text, arm_path, False, "", pairs)
    if parsed.scenario and parsed.scenario not in base.scenarios:
        base.with_scenario_damping(parsed.scenario)  # raises the CLI's "unknown scenario"
    links = base.links
    count = parsed.cases
    pair = (0, 1) if shard is None else shard
    if not (isinstance(pair, (tuple, list)) and len(pair) == 2 and
            all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in pair) and
            0 <= pair[0] < pair[1] < 10**6):
        raise ValueError(f"shard: expected (i, n), whole numbers with 0 <= i < n <= 999999 (the "
                         f"CLI's --shard I/N), got {shard!r}")
    shard_index, shards = int(pair[0]), int(pair[1])
    first, last = _core.shard_range(count, shard_index, shards)
    indices = list(range(first, last))

    if client is None and scheduler == "serial":
        rows = _run_chunk(arm_text, arm_path, spec_text, spec_path, pairs, indices, links)
    else:
        rows = _run_on_dask(client, scheduler, workers, chunk_size,
                            (arm_text, arm_path, spec_text, spec_path, pairs), indices, links)

    result_columns = list(parsed.columns(links))
    keys = list(parsed.keys)
    header = parsed.csv_header(links)
    csv = (header if shard_index == 0 else "") + "".join(r.pop("csv") for r in rows)
    columns = ["index", *keys, "status", *result_columns, "message"]
    return SweepTable(columns, result_columns, keys, rows, csv)


def _run_on_dask(client, scheduler, workers, chunk_size, texts, indices, links):
    from dask.distributed import Client, LocalCluster

    own_cluster = own_client = None
    try:
        if client is None:
            if scheduler == "local":
                n = workers or os.cpu_count() or 1
                own_cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=None)
                own_client = client = Client(own_cluster)
            else:
                own_client = client = Client(scheduler)
        n_workers = max(1, len(client.scheduler_info().get("workers", {})) or (workers or 1))
        size = chunk_size or max(1, math.ceil(len(indices) / (4 * n_workers)))
        chunks = [indices[k:k + size] for k in range(0, len(indices), size)]
        futures = [client.submit(_run_chunk, *texts, chunk, links, pure=False)
                   for chunk in chunks]
        rows = [row for part in client.gather(futures) for row in part]
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
    rows.sort(key=lambda r: r["index"])
    return rows
