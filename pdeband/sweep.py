"""Parameter sweeps: many runs of one scene, on dask.distributed.

A *sweep* is a TOML file (format in ``docs/sweeps.md``) that names a base scene
(a preset or a scene file), common overrides and the parameters to vary, each a
list of values or a range. Parameters of the same ``zip`` group vary together;
the others form a cartesian product. A file may instead hold several
``[[study]]`` blocks, each its own base, overrides and parameters (the thesis's
one-at-a-time studies of Table 5.1): its points are the union of the studies'.

:func:`run_sweep` validates every point (it builds every point's scene with
:func:`~pdeband.scene.load_scene` before anything is computed), then runs each
point with :func:`~pdeband.run.run_scene` into ``out/points/<index>-<slug>/``
on a dask.distributed cluster (a local one by default), and writes one table,
``out/summary.h5``, with a row per point. A point that fails (an infeasible
free surface, a blow-up, any :class:`~pdeband.errors.PdebandError`) is recorded
with its error and does not stop the others; a rerun skips finished points and
redoes failed ones only when asked.

What is shared between points:

* compiled kernels: on the disk cache of :mod:`pdeband.pdes.kernels` (and
  numba's), which every worker reads; before the points start, one worker runs
  a tiny version of each distinct model structure (species count, variant,
  tables) and then every other worker does, so that the kernels are generated
  once and every worker has compiled them before its first point;
* free surfaces: points whose surface-relevant keys (drum, operation, material,
  surface, coefficient, species and model sections) agree form a group; one
  task per group solves its free surface and computes ``K`` and any ``D(C)``
  or ``D(g)`` table once, and the group's points reuse them through
  :func:`shared_surfaces` instead of solving again.

.. autosummary::
   :nosignatures:

   Sweep
   SweepPoint
   SweepResult
   load_sweep
   list_sweep_presets
   run_sweep
   read_summary
   load_result
   plot_sweep
   trend_table
   point_table
   shared_surfaces
"""

from __future__ import annotations

import contextlib
import itertools
import json
import logging
import math
import os
import re
import time
import tomllib
import traceback
import uuid
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .coefficient import COEFFICIENT_CACHE
from .errors import ParameterError, PdebandError
from .parametric import THESIS_BAND_TRENDS
from .scene import SCHEMA, Scene, list_presets, load_scene, scene_from_dict, toml_value

SUMMARY_FILE = "summary.h5"
"""Name of the sweep's table in its output directory."""

POINT_SUMMARY = "summary.json"
"""A point's summary, written by :func:`~pdeband.run.run_scene`: the point is finished."""

POINT_ERROR = "error.json"
"""A failed point's error, written in its directory."""

POINT_RECORD = "point.json"
"""A point's record (status, worker, attempts, task times), written in its directory."""

TEST_CRASH_ENV = "PDEBAND_SWEEP_TEST_CRASH_ONCE"
"""Test-only hook: when this environment variable holds a path that does not
exist, the first point to start creates it and kills its own worker process
(``os._exit``), so that tests can check that a lost worker's point is retried."""

DEFAULT_ONSET_PURITY = 0.6
"""Band purity from which stored bands count as developed (measured onset)."""

DERIVED_COLUMNS = ("mean_friction", "rotation_rate_rad_s", "fraction_of_critical")
"""Columns computed from every point's scene, besides the swept keys."""

_SWEEP_KEYS = ("name", "description", "base", "set", "parameter", "output", "x", "thesis_trend")
_STUDY_KEYS = ("name", "description", "base", "set", "parameter", "x", "thesis_trend")
_PARAMETER_KEYS = ("key", "values", "range", "zip", "thesis")
_RANGE_KEYS = ("start", "stop", "num", "scale")
_OUTPUT_KEYS = ("band_times", "onset_purity")
_SCALES = ("linear", "log")

log = logging.getLogger(__name__)


# --------------------------------------------------------------------------- file format


@dataclass
class SweepPoint:
    """One point of a sweep.

    Attributes:
        index: Position in the sweep (0-based).
        study: Name of the study the point belongs to (the sweep's name if
            the file has no ``[[study]]`` blocks).
        base: The base scene (preset name or resolved path).
        overrides: All ``section.key=value`` overrides, in the order applied:
            the sweep's ``[sweep.set]``, the study's ``set``, the parameters.
        parameters: The swept keys of this point and their values.
        thesis: What the thesis reports for this point (from the parameters'
            ``thesis`` lists), or ``""``.
        name: Directory name ``<index>-<slug>`` under ``out/points/``.
        scene: The point's validated scene.
    """

    index: int
    study: str
    base: str
    overrides: tuple[str, ...]
    parameters: dict[str, Any]
    thesis: str
    name: str
    scene: Scene = field(repr=False)

    @property
    def label(self) -> str:
        """str: ``key = value`` of the swept keys, for tables and legends."""
        return ", ".join(f"{key} = {_short(value)}" for key, value in self.parameters.items())


@dataclass
class Study:
    """One block of a sweep: a base scene and the parameters varied on it.

    Attributes:
        name: Study name.
        description: What it is for.
        base: Base scene (preset name or resolved path).
        overrides: Common overrides of the study's points.
        parameters: Validated ``[[parameter]]`` tables (``key``, ``values``,
            ``zip``, ``thesis``).
        x: Column to plot against and to judge the trend on.
        thesis_trend: The thesis's band-count trend as words, or ``""``.
    """

    name: str
    description: str
    base: str
    overrides: tuple[str, ...]
    parameters: list[dict]
    x: str
    thesis_trend: str


@dataclass
class Sweep:
    """A validated sweep (build it with :func:`load_sweep`).

    Attributes:
        name: Sweep name.
        description: What it is for.
        source: Where it came from (preset name or path).
        text: The sweep file's TOML text.
        studies: Its studies (one if the file has no ``[[study]]`` blocks).
        points: Every point, in order.
        band_times: Times in s at which to report the band count (empty: the end only).
        onset_purity: Band purity from which bands count as developed.
    """

    name: str
    description: str
    source: str
    text: str
    studies: list[Study]
    points: list[SweepPoint]
    band_times: tuple[float, ...] = ()
    onset_purity: float = DEFAULT_ONSET_PURITY

    @property
    def keys(self) -> list[str]:
        """list of str: The swept keys of all studies, in order of appearance."""
        keys: list[str] = []
        for study in self.studies:
            for parameter in study.parameters:
                if parameter["key"] not in keys:
                    keys.append(parameter["key"])
        return keys

    def study(self, name: str) -> Study:
        """The study called ``name``."""
        for study in self.studies:
            if study.name == name:
                return study
        raise ParameterError("study", name, f"one of {', '.join(s.name for s in self.studies)}")


def list_sweep_presets() -> dict[str, str]:
    """The shipped sweep presets (``pdeband/scenes/sweeps/``) and their descriptions.

    Returns:
        dict: Preset name -> description.
    """
    presets = {}
    folder = resources.files("pdeband").joinpath("scenes", "sweeps")
    for entry in sorted(folder.iterdir(), key=str):
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text())
            presets[entry.name[:-5]] = data.get("sweep", {}).get("description", "")
    return presets


def _read_sweep_source(source: str | Path) -> tuple[str, str, Path | None]:
    """Text, label and directory (for relative bases) of a sweep preset or file."""
    text_source = str(source)
    preset = resources.files("pdeband").joinpath("scenes", "sweeps", f"{text_source}.toml")
    if not text_source.endswith(".toml") and preset.is_file():
        return preset.read_text(), text_source, None
    path = Path(source)
    if path.is_file():
        return path.read_text(), str(path), path.parent
    raise ParameterError(
        "sweep", text_source,
        f"a sweep TOML file or a sweep preset name ({', '.join(list_sweep_presets())})",
    )


def _resolve_base(base: Any, where: str, directory: Path | None) -> str:
    if not isinstance(base, str) or not base:
        raise ParameterError(where, base, "a scene preset name or a scene TOML file")
    if not base.endswith(".toml") and base in list_presets():
        return base
    path = Path(base)
    if not path.is_absolute() and directory is not None and (directory / path).is_file():
        return str(directory / path)
    if path.is_file():
        return str(path)
    raise ParameterError(
        where, base, f"a scene preset name ({', '.join(list_presets())}) or a scene TOML file"
        + (f" (relative paths are read from {directory})" if directory else ""),
    )


_toml_value = toml_value  # a value as TOML text, for ``section.key=value`` overrides


def _short(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _flatten(table: dict, prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` and ``{"a.b": 1}`` alike as ``{"a.b": 1}``."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(_flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def _check_scene_key(key: Any, where: str) -> str:
    """A scene key ``section.key`` or ``species.<index or name>.key``."""
    if not isinstance(key, str):
        raise ParameterError(where, key, 'a scene key "section.key" (a string)')
    parts = key.split(".")
    if parts[0] == "species":
        if len(parts) != 3 or parts[2] not in SCHEMA["species"]:
            raise ParameterError(
                where, key, f"species.<index or name>.<{' | '.join(SCHEMA['species'])}>"
            )
        return key
    if len(parts) != 2 or parts[0] not in SCHEMA or parts[1] not in SCHEMA[parts[0]]:
        if len(parts) == 2 and parts[0] in SCHEMA:
            allowed = f"a key of [{parts[0]}]: {', '.join(SCHEMA[parts[0]])}"
        else:
            allowed = f"section.key with a section among {', '.join(SCHEMA)}"
        raise ParameterError(where, key, allowed)
    return key


def _check_table(table: Any, where: str, allowed: Sequence[str]) -> dict:
    if not isinstance(table, dict):
        raise ParameterError(where, table, "a table")
    for key, value in table.items():
        if key not in allowed:
            raise ParameterError(f"{where}.{key}", value, f"one of the keys {', '.join(allowed)}")
    return table


def _scalar(value: Any) -> bool:
    return isinstance(value, bool | int | float | str)


def _range_values(spec: Any, where: str) -> list[float]:
    spec = _check_table(spec, where, _RANGE_KEYS)
    for key in ("start", "stop", "num"):
        if key not in spec:
            raise ParameterError(f"{where}.{key}", None, "a value (required)")
    start, stop, num = spec["start"], spec["stop"], spec["num"]
    scale = spec.get("scale", "linear")
    for key, value in (("start", start), ("stop", stop)):
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
                value):
            raise ParameterError(f"{where}.{key}", value, "a finite number")
    if isinstance(num, bool) or not isinstance(num, int) or num < 1:
        raise ParameterError(f"{where}.num", num, "an integer >= 1")
    if num > 1 and start == stop:
        raise ParameterError(f"{where}.stop", stop, f"a number other than start = {start!r}")
    if scale not in _SCALES:
        raise ParameterError(f"{where}.scale", scale, "linear or log")
    if scale == "log":
        if not (start > 0 and stop > 0):
            bad = "start" if not start > 0 else "stop"
            raise ParameterError(f"{where}.{bad}", spec[bad], "a number > 0 for scale = log")
        values = np.geomspace(start, stop, num)
    else:
        values = np.linspace(start, stop, num)
    # 12 significant digits: 0.3, not 0.30000000000000004
    return [float(f"{v:.12g}") for v in values]


def _parameter(spec: Any, where: str) -> dict:
    spec = _check_table(spec, where, _PARAMETER_KEYS)
    if "key" not in spec:
        raise ParameterError(f"{where}.key", None, 'a scene key "section.key" (required)')
    key = _check_scene_key(spec["key"], f"{where}.key")
    if ("values" in spec) == ("range" in spec):
        raise ParameterError(f"{where}.values", spec.get("values"),
                             "exactly one of values = [...] and range = {start, stop, num}")
    if "values" in spec:
        values = spec["values"]
        if not isinstance(values, list) or not values:
            raise ParameterError(f"{where}.values", values, "a non-empty array of values")
        for value in values:
            if not _scalar(value):
                raise ParameterError(f"{where}.values", values,
                                     "numbers, strings or booleans (one per point)")
    else:
        values = _range_values(spec["range"], f"{where}.range")
    group = spec.get("zip")
    if group is not None and (not isinstance(group, str) or not group):
        raise ParameterError(f"{where}.zip", group, "a group name (a non-empty string)")
    thesis = spec.get("thesis")
    if thesis is not None:
        if not isinstance(thesis, list) or len(thesis) != len(values):
            raise ParameterError(f"{where}.thesis", thesis,
                                 f"an array of {len(values)} entries, one per value")
        thesis = [str(t) for t in thesis]
    return {"key": key, "values": list(values), "zip": group, "thesis": thesis, "where": where}


def _overrides(table: Any, where: str) -> tuple[str, ...]:
    if table is None:
        return ()
    if not isinstance(table, dict):
        raise ParameterError(where, table, 'a table of scene keys, e.g. "numerics.cells" = 64')
    result = []
    for key, value in _flatten(table).items():
        _check_scene_key(key, f"{where}.{key}")
        if not _scalar(value):
            raise ParameterError(f"{where}.{key}", value, "a number, string or boolean")
        result.append(f"{key}={_toml_value(value)}")
    return tuple(result)


def _trend_words(value: Any, where: str) -> str:
    if value is None:
        return ""
    if not isinstance(value, str):
        raise ParameterError(where, value, "a key of THESIS_BAND_TRENDS or the trend in words")
    return THESIS_BAND_TRENDS.get(value, value)


def _axes(parameters: list[dict], where: str) -> list[list[dict]]:
    """Parameters grouped into the axes of the product (a zip group is one axis)."""
    axes: list[list[dict]] = []
    groups: dict[str, list[dict]] = {}
    keys = set()
    for parameter in parameters:
        if parameter["key"] in keys:
            raise ParameterError(f"{parameter['where']}.key", parameter["key"],
                                 f"a key not varied twice in {where}")
        keys.add(parameter["key"])
        group = parameter["zip"]
        if group is None:
            axes.append([parameter])
        elif group in groups:
            first = groups[group][0]
            if len(parameter["values"]) != len(first["values"]):
                raise ParameterError(
                    f"{parameter['where']}.values", parameter["values"],
                    f"{len(first['values'])} values, as many as {first['key']} of zip group "
                    f"'{group}'",
                )
            groups[group].append(parameter)
        else:
            groups[group] = [parameter]
            axes.append(groups[group])
    return axes


def _slug(text: str, limit: int = 72) -> str:
    slug = re.sub(r"[^A-Za-z0-9._=+-]+", "-", text).strip("-")
    return slug[:limit].rstrip("-") or "point"


def _study(table: dict, where: str, defaults: dict, directory: Path | None) -> Study:
    name = table.get("name", defaults.get("name"))
    if not isinstance(name, str) or not name:
        raise ParameterError(f"{where}.name", name, "a non-empty string (required)")
    description = table.get("description", defaults.get("description", ""))
    if not isinstance(description, str):
        raise ParameterError(f"{where}.description", description, "a string")
    base = table.get("base", defaults.get("base"))
    if base is None:
        raise ParameterError(f"{where}.base", None,
                             "a base scene (here or in [sweep]): a preset name or a TOML file")
    base = _resolve_base(base, f"{where}.base", directory)
    overrides = defaults.get("overrides", ()) + _overrides(table.get("set"), f"{where}.set")
    specs = table.get("parameter")
    if not isinstance(specs, list) or not specs:
        raise ParameterError(f"{where}.parameter", specs,
                             f"one or more [[{where}.parameter]] tables")
    parameters = [_parameter(spec, f"{where}.parameter[{i}]") for i, spec in enumerate(specs)]
    _axes(parameters, where)
    x = table.get("x", parameters[0]["key"])
    allowed_x = [p["key"] for p in parameters] + list(DERIVED_COLUMNS)
    if x not in allowed_x:
        raise ParameterError(f"{where}.x", x, f"one of {', '.join(allowed_x)}")
    return Study(name, description, base, overrides, parameters, x,
                 _trend_words(table.get("thesis_trend"), f"{where}.thesis_trend"))


def load_sweep(source: str | Path | Sweep) -> Sweep:
    """Read and validate a sweep; build and validate every point's scene.

    Nothing is computed: every error in the file (unknown keys, empty values,
    bad ranges, unknown scene keys, values a scene rejects) is raised here, as
    a :class:`~pdeband.errors.ParameterError` naming the key.

    Args:
        source: A sweep preset name (:func:`list_sweep_presets`), a path to a
            sweep TOML file, or a :class:`Sweep` (returned as is).

    Returns:
        Sweep: The sweep with its points.
    """
    if isinstance(source, Sweep):
        return source
    text, label, directory = _read_sweep_source(source)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise PdebandError(f"{label} is not valid TOML: {err}") from None
    for key in data:
        if key not in ("sweep", "study"):
            raise ParameterError(f"[{key}]", data[key], "the tables [sweep] and [[study]]")
    if "sweep" not in data:
        raise ParameterError("[sweep]", None, "a [sweep] table (required)")
    sweep = _check_table(data["sweep"], "sweep", _SWEEP_KEYS)
    name = sweep.get("name")
    if not isinstance(name, str) or not name:
        raise ParameterError("sweep.name", name, "a non-empty string (required)")
    description = sweep.get("description", "")
    if not isinstance(description, str):
        raise ParameterError("sweep.description", description, "a string")
    output = _check_table(sweep.get("output", {}), "sweep.output", _OUTPUT_KEYS)
    band_times = output.get("band_times", [])
    if not isinstance(band_times, list) or not all(
        isinstance(t, int | float) and not isinstance(t, bool) and math.isfinite(t) and t >= 0
        for t in band_times
    ):
        raise ParameterError("sweep.output.band_times", band_times,
                             "an array of times >= 0 in s")
    onset_purity = output.get("onset_purity", DEFAULT_ONSET_PURITY)
    if isinstance(onset_purity, bool) or not isinstance(onset_purity, int | float) or not (
            0.5 <= onset_purity <= 1):
        raise ParameterError("sweep.output.onset_purity", onset_purity, "a number in [0.5, 1]")
    common = _overrides(sweep.get("set"), "sweep.set")
    studies_data = data.get("study")
    if studies_data is not None and "parameter" in sweep:
        raise ParameterError("sweep.parameter", sweep["parameter"],
                             "absent when the file has [[study]] blocks (give each study its "
                             "parameters)")
    if studies_data is None:
        defaults = {"name": name, "description": description, "overrides": common}
        if "base" in sweep:
            defaults["base"] = sweep["base"]
        table = {k: v for k, v in sweep.items() if k in _STUDY_KEYS and k != "set"}
        table.setdefault("name", name)
        studies = [_study(table, "sweep", defaults, directory)]
    else:
        if not isinstance(studies_data, list) or not studies_data:
            raise ParameterError("study", studies_data, "one or more [[study]] tables")
        for key in ("x", "thesis_trend"):
            if key in sweep:
                raise ParameterError(f"sweep.{key}", sweep[key], "given per [[study]]")
        defaults = {"overrides": common}
        if "base" in sweep:
            defaults["base"] = sweep["base"]
        studies = []
        for i, table in enumerate(studies_data):
            _check_table(table, f"study[{i}]", _STUDY_KEYS)
            studies.append(_study(table, f"study[{i}]", defaults, directory))
        names = [s.name for s in studies]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ParameterError("study.name", duplicates, "distinct study names")
    points = _build_points(studies, len(studies) > 1)
    return Sweep(name, description, label, text, studies, points,
                 tuple(float(t) for t in band_times), float(onset_purity))


def _build_points(studies: list[Study], several: bool) -> list[SweepPoint]:
    combos = []
    for study in studies:
        axes = _axes(study.parameters, study.name)
        for choice in itertools.product(*(range(len(axis[0]["values"])) for axis in axes)):
            parameters: dict[str, Any] = {}
            thesis = []
            for axis, position in zip(axes, choice, strict=True):
                for parameter in axis:
                    parameters[parameter["key"]] = parameter["values"][position]
                    if parameter["thesis"] is not None:
                        thesis.append(parameter["thesis"][position])
            combos.append((study, parameters, "; ".join(thesis)))
    width = max(3, len(str(len(combos) - 1)))
    points = []
    for index, (study, parameters, thesis) in enumerate(combos):
        overrides = study.overrides + tuple(
            f"{key}={_toml_value(value)}" for key, value in parameters.items()
        )
        try:
            scene = load_scene(study.base, overrides)
        except ParameterError as err:
            hint = (f"in sweep point {index} ({study.name}: "
                    + ", ".join(f"{k}={_short(v)}" for k, v in parameters.items()) + ")")
            raise ParameterError(err.parameter, err.value, err.allowed,
                                 f"{err.hint}; {hint}" if err.hint else hint) from None
        words = [f"{key.split('.')[-1]}={_short(value)}" for key, value in parameters.items()]
        slug = _slug("-".join([study.name, *words]) if several else "-".join(words))
        points.append(SweepPoint(index, study.name, study.base, overrides, parameters, thesis,
                                 f"{index:0{width}d}-{slug}", scene))
    return points


# --------------------------------------------------------------------------- shared surfaces

@contextlib.contextmanager
def shared_surfaces(entries: dict | None = None, *, record: bool = False) -> Iterator[dict]:
    """Reuse free-surface results (``K``, ``D(C)`` and ``D(g)`` tables) across processes.

    The results live in :data:`pdeband.coefficient.COEFFICIENT_CACHE`, keyed by
    the surface model (its class, drum, operation, material and reading), the
    species and the coefficient settings. This adds ``entries`` computed by
    another process (a sweep's surface-group task) and, with ``record``,
    collects what the block looks up, to hand to other processes.

    Args:
        entries: Results computed elsewhere, to add to the cache first.
        record: Collect the results looked up inside the block.

    Yields:
        dict: The results looked up inside the block (empty unless ``record``).
    """
    if entries:
        COEFFICIENT_CACHE.update(entries)
    if not record:
        yield {}
        return
    with COEFFICIENT_CACHE.record() as recorded:
        yield recorded


def surface_group_key(scene: Scene) -> str:
    """Points with equal keys share their free surface, ``K`` and tables.

    Args:
        scene: A point's scene.

    Returns:
        str: JSON of the scene's drum, operation, material, surface,
        coefficient, model and species sections.
    """
    data = scene.data
    sections = ("drum", "operation", "material", "surface", "coefficient", "model", "species")
    return json.dumps({s: data[s] for s in sections}, sort_keys=True, default=str)


# --------------------------------------------------------------------------- worker side


def _apply_environment(task: dict) -> None:
    if task.get("kernel_cache"):
        os.environ["PDEBAND_CACHE_DIR"] = str(task["kernel_cache"])


def _scene_of(task: dict) -> Scene:
    text = task["scene"]
    return scene_from_dict(tomllib.loads(text), text=text, source=task["source"])


def _test_crash_hook() -> None:
    """Kill this worker process once, if the test hook asks for it (:data:`TEST_CRASH_ENV`)."""
    marker = os.environ.get(TEST_CRASH_ENV)
    if not marker:
        return
    try:
        with open(marker, "x") as stream:
            stream.write(f"worker process {os.getpid()} killed itself\n")
    except FileExistsError:
        return
    os._exit(70)


def _count_attempt(point_dir: Path, token: str) -> int:
    path = point_dir / "attempts.json"
    attempts = 0
    with contextlib.suppress(OSError, ValueError):
        stored = json.loads(path.read_text())
        if stored.get("token") == token:
            attempts = int(stored["attempts"])
    attempts += 1
    path.write_text(json.dumps({"token": token, "attempts": attempts}) + "\n")
    return attempts


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"pid {os.getpid()}"


def _band_records(run_file: str | Path) -> dict[str, np.ndarray]:
    import h5py

    with h5py.File(run_file, "r") as f:
        if "pdeband/bands" not in f:
            return {}
        group = f["pdeband/bands"]
        return {key: np.array(group[key]) for key in group}


def _run_events(run_file: str | Path) -> dict:
    import h5py

    with h5py.File(run_file, "r") as f:
        if "pdeband/events" not in f:
            return {}
        return {k: json.loads(v) for k, v in f["pdeband/events"].attrs.items()}


def point_results(summary: dict, band_times: Sequence[float] = (),
                  onset_purity: float = DEFAULT_ONSET_PURITY) -> dict:
    """The sweep table's measured values of one finished point.

    * ``bands_at``: the band count of the last band record at or before each
      of ``band_times`` (``None`` if the run ended earlier);
    * ``onset_measured_s``: the first stored time at which there is more than
      one band and the band purity is at least ``onset_purity`` (seeded noise
      counts as many bands of purity near 1/2 from the start, so the count
      alone does not tell an onset); ``None`` if that never happens;
    * the predicted onset, final band count, wavelength, purity, wall time,
      end time and stop reason from the run's summary.

    Args:
        summary: The run summary of :func:`~pdeband.run.run_scene`.
        band_times: Times in s.
        onset_purity: Purity from which bands count as developed.

    Returns:
        dict: The values.
    """
    records = _band_records(summary["run_file"])
    times = records.get("times", np.array([]))
    counts = records.get("count", np.array([]))
    purity = records.get("purity", np.full(len(times), np.nan))
    bands_at = []
    for t in band_times:
        mask = times <= t * (1 + 1e-9) + 1e-12
        if not mask.any() or t > summary["t_final"] * (1 + 1e-9) + 1e-12:
            bands_at.append(None)
        else:
            bands_at.append(int(counts[np.flatnonzero(mask)[-1]]))
    onset = None
    developed = np.flatnonzero((counts > 1) & (purity >= onset_purity))
    if len(developed):
        onset = float(times[developed[0]])
    prediction = summary.get("prediction") or {}
    return {
        "bands_final": summary.get("bands_final"),
        "bands_at": bands_at,
        "onset_predicted_s": prediction.get("onset_time_s"),
        "onset_measured_s": onset,
        "expected_bands_predicted": prediction.get("expected_bands"),
        "wavelength_m": summary.get("wavelength_m"),
        "purity_final": summary.get("purity_final"),
        "wall_time_s": summary.get("wall_time_s"),
        "t_final_s": summary.get("t_final"),
        "stop_reason": summary.get("stop_reason", ""),
        "run_file": summary.get("run_file", ""),
    }


def _write_error(point_dir: Path, record: dict) -> None:
    point_dir.mkdir(parents=True, exist_ok=True)
    payload = {k: record.get(k) for k in ("index", "name", "error", "error_type", "attempts",
                                          "worker", "traceback")}
    (point_dir / POINT_ERROR).write_text(json.dumps(payload, indent=2) + "\n")


def _write_record(point_dir: Path, record: dict) -> None:
    """``point.json``: the point's record (worker, attempts, times) for later calls."""
    payload = {k: v for k, v in record.items() if k not in ("results", "traceback")}
    (point_dir / POINT_RECORD).write_text(json.dumps(payload, indent=2) + "\n")


def _run_point(task: dict, shared: dict | None = None) -> dict:
    """Run one point on a worker (the sweep's dask task)."""
    _apply_environment(task)
    point_dir = Path(task["dir"])
    point_dir.mkdir(parents=True, exist_ok=True)
    attempts = _count_attempt(point_dir, task["token"])
    _test_crash_hook()
    for stale in (POINT_SUMMARY, POINT_ERROR, POINT_RECORD):
        (point_dir / stale).unlink(missing_ok=True)
    record = {"index": task["index"], "name": task["name"], "attempts": attempts,
              "worker": _worker_name(), "status": "done", "error": "", "error_type": ""}
    record["task_started"] = time.time()
    start = time.perf_counter()
    misses = COEFFICIENT_CACHE.stats["misses"]
    try:
        scene = _scene_of(task)
        with shared_surfaces(shared):
            summary = run_scene_quietly(scene, point_dir)
        # free-surface results the point computed itself (0: all reused)
        record["surface_solves"] = COEFFICIENT_CACHE.stats["misses"] - misses
    except PdebandError as err:
        record.update(status="failed", error=str(err), error_type=type(err).__name__,
                      task_time_s=time.perf_counter() - start, task_finished=time.time())
        _write_error(point_dir, record)
        _write_record(point_dir, record)
        return record
    record["task_time_s"] = time.perf_counter() - start
    record["task_finished"] = time.time()
    record["results"] = point_results(summary, task["band_times"], task["onset_purity"])
    events = _run_events(summary["run_file"])
    if events and not events.get("successful", True):
        record.update(status="failed", error=f"the run stopped: {summary['stop_reason']}",
                      error_type="RunStopped")
        _write_error(point_dir, record)
    _write_record(point_dir, record)
    return record


def run_scene_quietly(scene: Scene, out_dir: Path) -> dict:
    """:func:`~pdeband.run.run_scene` without a progress bar (as sweep points run)."""
    from .run import run_scene

    return run_scene(scene, out_dir, progress=False)


def _prepare_surfaces(task: dict) -> dict:
    """Solve a surface group's free surface, ``K`` and tables once (a dask task)."""
    _apply_environment(task)
    from .run import plan_run

    try:
        with shared_surfaces(record=True) as recorded:
            plan_run(_scene_of(task))
    except PdebandError:
        return {}  # the group's points fail on their own, each with its message
    return dict(recorded)


def _warm_up(tasks: list[list[dict]]) -> float:
    """Run a tiny version of one point per model structure, so that its kernels are
    generated and compiled in this worker process (a dask task).

    Args:
        tasks: Per structure, candidate point tasks, tried in turn until one
            runs (an infeasible point warms nothing up).

    Returns:
        float: Wall time in s.
    """
    import tempfile

    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="pdeband-warm-up-") as directory:
        for candidates in tasks:
            for task in candidates:
                _apply_environment(task)
                data = tomllib.loads(task["scene"])
                data.setdefault("numerics", {}).update(cells=16, end_time=1.0)
                data["numerics"].pop("end_rotations", None)
                data.setdefault("output", {}).update(frames=2, pictures=False, progress=False,
                                                     live=False, file="warm-up.h5")
                for key in ("steady_time", "target_count"):
                    data["output"].pop(key, None)
                try:
                    scene = scene_from_dict(data, source=task["source"])
                    with shared_surfaces():
                        run_scene_quietly(scene, Path(directory) / str(task["index"]))
                except PdebandError:
                    continue
                break
    return time.perf_counter() - start


# --------------------------------------------------------------------------- client side


@dataclass
class SweepResult:
    """The outcome of :func:`run_sweep`: one row per point.

    Attributes:
        sweep: The sweep.
        out_dir: Its output directory.
        summary_file: ``out/summary.h5``.
        rows: One dict per point (the columns of the table).
        ran: Points computed by this call.
        skipped: Points taken from an earlier call (finished, or failed and
            not retried).
        workers: Workers the points ran on (0 if nothing ran).
        wall_time_s: Wall time of the call in s.
        warm_up_s: Wall time of the warm-up in s.
        surface_groups: Distinct free-surface groups among the points run.
    """

    sweep: Sweep
    out_dir: Path
    summary_file: Path
    rows: list[dict]
    ran: int = 0
    skipped: int = 0
    workers: int = 0
    wall_time_s: float = 0.0
    warm_up_s: float = 0.0
    surface_groups: int = 0

    @property
    def done(self) -> int:
        """int: Points with status ``"done"``."""
        return sum(row["status"] == "done" for row in self.rows)

    @property
    def failed(self) -> int:
        """int: Points with status ``"failed"``."""
        return sum(row["status"] == "failed" for row in self.rows)

    @property
    def retried(self) -> int:
        """int: Points of this call started more than once (a worker was lost)."""
        return sum(row["attempts"] > 1 for row in self.rows if not row["reused"])

    def __len__(self) -> int:
        return len(self.rows)

    def columns(self) -> dict[str, np.ndarray]:
        """The table as ``{column: array}`` (floats with NaN for missing, str for text)."""
        return _columns(self.rows)

    def column(self, name: str) -> np.ndarray:
        """One column of :meth:`columns`."""
        columns = self.columns()
        if name not in columns:
            raise ParameterError("column", name, f"one of {', '.join(columns)}")
        return columns[name]

    def to_dataframe(self):
        """The table as a pandas DataFrame, or a dict of arrays without pandas.

        Returns:
            pandas.DataFrame or dict: One row per point.
        """
        columns = self.columns()
        try:
            import pandas as pd
        except ImportError:
            return columns
        return pd.DataFrame(columns)

    def to_dict(self) -> dict:
        """A JSON-ready summary of the call and its rows."""
        return {
            "name": self.sweep.name,
            "description": self.sweep.description,
            "source": self.sweep.source,
            "out_dir": str(self.out_dir),
            "summary_file": str(self.summary_file),
            "points": len(self.rows),
            "done": self.done,
            "failed": self.failed,
            "ran": self.ran,
            "skipped": self.skipped,
            "retried": self.retried,
            "workers": self.workers,
            "surface_groups": self.surface_groups,
            "wall_time_s": self.wall_time_s,
            "warm_up_s": self.warm_up_s,
            "rows": [_json_row(row) for row in self.rows],
        }


def _json_row(row: dict) -> dict:
    def clean(value):
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, np.generic):
            return value.item()
        return value

    return {key: clean(value) for key, value in row.items()}


def _scene_value(data: dict, key: str) -> Any:
    parts = key.split(".")
    if parts[0] == "species":
        for i, species in enumerate(data["species"]):
            if str(i) == parts[1] or species.get("name") == parts[1]:
                return species.get(parts[2])
        return None
    return data.get(parts[0], {}).get(parts[1])


def _derived(scene: Scene) -> dict:
    operation = scene.operation
    return {
        "mean_friction": scene.mixture.mean_friction,
        "rotation_rate_rad_s": operation.rotation_rate,
        "fraction_of_critical": operation.fraction_of_critical(scene.drum,
                                                               scene.material.grain_size),
    }


def _band_column(t: float) -> str:
    return f"bands_at_{t:g}s"


def _row(sweep: Sweep, point: SweepPoint, record: dict, *, reused: bool) -> dict:
    row: dict[str, Any] = {
        "index": point.index, "study": point.study, "point": point.name,
        "status": record["status"], "error": record.get("error", ""),
        "error_type": record.get("error_type", ""),
    }
    for key in sweep.keys:
        row[key] = _scene_value(point.scene.data, key)
    row.update(_derived(point.scene))
    row["thesis"] = point.thesis
    results = record.get("results") or {}
    row["bands_final"] = results.get("bands_final")
    purity = results.get("purity_final")
    row["bands_developed"] = None if row["bands_final"] is None else (
        row["bands_final"] if purity is not None and purity >= sweep.onset_purity else 0)
    for t, n in zip(sweep.band_times, results.get("bands_at") or [None] * len(sweep.band_times),
                    strict=True):
        row[_band_column(t)] = n
    for key in ("onset_predicted_s", "onset_measured_s", "expected_bands_predicted",
                "wavelength_m", "purity_final", "wall_time_s", "t_final_s"):
        row[key] = results.get(key)
    for key in ("surface_solves", "task_time_s", "task_started", "task_finished"):
        row[key] = record.get(key)
    row["stop_reason"] = results.get("stop_reason", "")
    row["run_file"] = results.get("run_file", "")
    row["attempts"] = int(record.get("attempts", 0))
    row["reused"] = reused
    row["worker"] = record.get("worker", "")
    return row


_TEXT_COLUMNS = ("study", "point", "status", "error", "error_type", "thesis", "stop_reason",
                 "run_file", "worker")


def _columns(rows: list[dict]) -> dict[str, np.ndarray]:
    names: list[str] = []
    for row in rows:
        names.extend(key for key in row if key not in names)
    columns = {}
    for name in names:
        values = [row.get(name) for row in rows]
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, bool | np.bool_) for v in present) and len(
                present) == len(values):
            columns[name] = np.array(values, dtype=bool)
        elif name in ("index", "attempts") and len(present) == len(values):
            columns[name] = np.array(values, dtype=np.int64)
        elif name not in _TEXT_COLUMNS and all(
                isinstance(v, int | float | np.number) and not isinstance(v, bool)
                for v in present):
            columns[name] = np.array([np.nan if v is None else float(v) for v in values])
        else:
            columns[name] = np.array(["" if v is None else _short(v) if not isinstance(v, str)
                                      else v for v in values], dtype=object)
    return columns


def _write_summary(result: SweepResult) -> None:
    import h5py

    from . import __version__

    columns = result.columns()
    path = result.summary_file
    temporary = path.with_suffix(f".{os.getpid()}.tmp")
    with h5py.File(temporary, "w", track_order=True) as f:
        for name, values in columns.items():
            if values.dtype == object:
                f.create_dataset(name, data=[str(v) for v in values],
                                 dtype=h5py.string_dtype("utf-8"))
            else:
                f.create_dataset(name, data=values)
        f.attrs["columns"] = json.dumps(list(columns))
        f.attrs["sweep"] = result.sweep.name
        f.attrs["description"] = result.sweep.description
        f.attrs["source"] = result.sweep.source
        f.attrs["sweep_toml"] = result.sweep.text
        f.attrs["pdeband_version"] = __version__
        f.attrs["written"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        f.attrs["counts"] = json.dumps({k: v for k, v in result.to_dict().items()
                                        if k != "rows"})
    os.replace(temporary, path)


def read_summary(path: str | Path) -> dict[str, np.ndarray]:
    """Read a sweep table ``summary.h5`` back (h5py only).

    Args:
        path: The file, or the sweep's output directory.

    Returns:
        dict: ``{column: array}`` in the table's order (text as ``str``).
    """
    import h5py

    path = Path(path)
    if path.is_dir():
        path = path / SUMMARY_FILE
    with h5py.File(path, "r") as f:
        names = json.loads(f.attrs["columns"]) if "columns" in f.attrs else list(f)
        columns = {}
        for name in names:
            dataset = f[name]
            if h5py.check_string_dtype(dataset.dtype) is not None:
                columns[name] = np.array(dataset.asstr()[()], dtype=object)
            else:
                columns[name] = dataset[()]
    return columns


def load_result(out_dir: str | Path, sweep: str | Path | Sweep | None = None) -> SweepResult:
    """A :class:`SweepResult` from a sweep's output directory, without running anything.

    Args:
        out_dir: The output directory of :func:`run_sweep`.
        sweep: The sweep (default: ``out_dir/sweep.toml`` as written by :func:`run_sweep`).

    Returns:
        SweepResult: The stored rows.
    """
    out_dir = Path(out_dir)
    sweep = load_sweep(out_dir / "sweep.toml" if sweep is None else sweep)
    columns = read_summary(out_dir)
    rows = []
    for i in range(len(columns["index"])):
        row = {}
        for name, values in columns.items():
            value = values[i]
            if isinstance(value, np.generic):
                value = value.item()
            if isinstance(value, float) and math.isnan(value):
                value = None
            row[name] = value
        rows.append(row)
    return SweepResult(sweep, out_dir, out_dir / SUMMARY_FILE, rows, skipped=len(rows))


def _stored_record(point: SweepPoint, point_dir: Path, sweep: Sweep) -> dict | None:
    """The record of a point finished or failed in an earlier call, if any."""
    summary_path, error_path = point_dir / POINT_SUMMARY, point_dir / POINT_ERROR
    record: dict | None = None
    attempts = 0
    with contextlib.suppress(OSError, ValueError, KeyError):
        attempts = int(json.loads((point_dir / "attempts.json").read_text())["attempts"])
    stored: dict = {}
    with contextlib.suppress(OSError, ValueError):
        stored = json.loads((point_dir / POINT_RECORD).read_text())
    stored = {k: stored[k] for k in ("worker", "surface_solves", "task_time_s", "task_started",
                                     "task_finished") if k in stored}
    if summary_path.is_file():
        try:
            summary = json.loads(summary_path.read_text())
            results = point_results(summary, sweep.band_times, sweep.onset_purity)
        except (OSError, ValueError, KeyError):
            return None  # unreadable: run it again
        record = {**stored, "status": "done", "results": results, "attempts": attempts}
    if error_path.is_file():
        try:
            error = json.loads(error_path.read_text())
        except (OSError, ValueError):
            error = {"error": "unreadable error.json", "error_type": ""}
        record = {**stored, **(record or {}), "status": "failed",
                  "error": error.get("error", ""),
                  "error_type": error.get("error_type", ""), "attempts": attempts,
                  "worker": error.get("worker") or ""}
    return record


def _start_client(scheduler, workers: int | None, to_run: int):
    """A dask client and what to close afterwards."""
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise PdebandError('sweeps need dask.distributed: python3 -m pip install '
                           '"pdeband[distributed]"') from None
    if scheduler is None:
        n_workers = workers or min(os.cpu_count() or 1, max(to_run, 1))
        with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
            cluster = LocalCluster(n_workers=n_workers, processes=True, threads_per_worker=1,
                                   dashboard_address=":0", silence_logs=logging.ERROR)
        client = Client(cluster)
        return client, [client, cluster]
    if isinstance(scheduler, Client):
        client, closing = scheduler, []
    else:
        try:
            client = Client(scheduler)
        except (OSError, TimeoutError) as err:
            raise PdebandError(f"cannot reach the dask scheduler {scheduler}: {err}") from None
        closing = [client]
    if workers:
        client.wait_for_workers(workers)
    return client, closing


def _task(sweep: Sweep, point: SweepPoint, point_dir: Path, token: str,
          kernel_cache: Path | None) -> dict:
    return {
        "index": point.index, "name": point.name, "dir": str(point_dir),
        "scene": point.scene.to_toml(), "source": f"{sweep.name}[{point.index}]",
        "band_times": list(sweep.band_times), "onset_purity": sweep.onset_purity,
        "token": token, "kernel_cache": str(kernel_cache) if kernel_cache else None,
    }


def _structure(scene: Scene) -> tuple:
    return (len(scene.mixture.species), scene.model.variant, scene.composition_dependence)


def _warm_workers(client, sweep: Sweep, pending: list[SweepPoint], token: str,
                  kernel_cache: Path | None) -> None:
    """Warm every worker up at once: each compiles (or loads) each model structure once.

    The kernel files and numba's caches are written atomically, so workers that
    compile the same kernel at the same time do not disturb each other; with a
    warm disk cache every worker only loads.
    """
    workers = _worker_addresses(client)
    candidates: dict[tuple, list[dict]] = {}
    for point in pending:
        tasks = candidates.setdefault(_structure(point.scene), [])
        if len(tasks) < 3:
            tasks.append(_task(sweep, point, Path("."), token, kernel_cache))
    futures = [
        client.submit(_warm_up, list(candidates.values()), workers=[worker],
                      allow_other_workers=False, pure=False, key=f"pdeband-warm-{token}-{n}")
        for n, worker in enumerate(workers)
    ]
    client.gather(futures, errors="skip")


def _worker_addresses(client) -> list[str]:
    try:
        info = client.scheduler_info(n_workers=-1)
    except TypeError:  # distributed before the n_workers argument
        info = client.scheduler_info()
    return sorted(info["workers"])


def _running(client, keys: set[str]) -> int:
    try:
        processing = client.processing()
    except Exception:  # noqa: BLE001 - the bar is a convenience
        return 0
    return sum(1 for tasks in processing.values() for key in tasks if str(key) in keys)


def run_sweep(
    sweep: str | Path | Sweep,
    out_dir: str | Path,
    *,
    scheduler=None,
    workers: int | None = None,
    retry_failed: bool = False,
    progress: bool = True,
    kernel_cache: str | Path | None = None,
    warm_up: bool = True,
) -> SweepResult:
    """Run every point of a sweep on dask.distributed and write ``out/summary.h5``.

    Each point runs :func:`~pdeband.run.run_scene` into
    ``out/points/<index>-<slug>/`` (its run file, pictures, ``summary.json``).
    Points with a ``summary.json`` from an earlier call are skipped; failed
    points (an ``error.json``) are kept as failed unless ``retry_failed``.

    Args:
        sweep: A sweep preset name, a sweep file or a :class:`Sweep`.
        out_dir: Output directory (on a filesystem the workers share).
        scheduler: ``None`` starts a ``LocalCluster(processes=True,
            threads_per_worker=1, n_workers=workers or os.cpu_count())`` (at
            most one worker per point to run); an address
            (``"tcp://host:8786"``), a ``distributed.Client`` or a cluster
            object uses that cluster.
        workers: Number of local workers; with ``scheduler``, wait until that
            many workers are connected.
        retry_failed: Run points that failed in an earlier call again.
        progress: Show a progress bar (points done, running, failed).
        kernel_cache: Directory of the compiled-kernel cache for the workers
            (``PDEBAND_CACHE_DIR``); default: the workers' own setting.
        warm_up: Compile the kernels on every worker before the points start.

    Returns:
        SweepResult: One row per point.
    """
    start = time.perf_counter()
    sweep = load_sweep(sweep)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ParameterError("--workers", workers, "an integer >= 1")
    out_dir = Path(out_dir).resolve()
    points_dir = out_dir / "points"
    points_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "sweep.toml").write_text(sweep.text)
    kernel_cache = Path(kernel_cache).resolve() if kernel_cache else None
    token = uuid.uuid4().hex[:12]
    records: dict[int, dict] = {}
    reused: set[int] = set()
    pending: list[SweepPoint] = []
    for point in sweep.points:
        stored = _stored_record(point, points_dir / point.name, sweep)
        if stored is not None and (stored["status"] == "done" or not retry_failed):
            records[point.index] = stored
            reused.add(point.index)
        else:
            pending.append(point)
    result = SweepResult(sweep, out_dir, out_dir / SUMMARY_FILE, [], ran=len(pending),
                         skipped=len(reused))
    if pending:
        _run_pending(result, pending, records, points_dir, token, scheduler, workers,
                     progress, kernel_cache, warm_up)
    result.rows = [_row(sweep, point, records[point.index], reused=point.index in reused)
                   for point in sweep.points]
    result.wall_time_s = time.perf_counter() - start
    _write_summary(result)
    return result


def _run_pending(result: SweepResult, pending: list[SweepPoint], records: dict[int, dict],
                 points_dir: Path, token: str, scheduler, workers: int | None, progress: bool,
                 kernel_cache: Path | None, warm_up: bool) -> None:
    from distributed import as_completed
    from tqdm.auto import tqdm

    sweep = result.sweep
    client, closing = _start_client(scheduler, workers, len(pending))
    try:
        result.workers = len(_worker_addresses(client))
        if warm_up:
            started = time.perf_counter()
            _warm_workers(client, sweep, pending, token, kernel_cache)
            result.warm_up_s = time.perf_counter() - started
        groups: dict[str, Any] = {}
        futures = {}
        for point in pending:
            group = surface_group_key(point.scene)
            task = _task(sweep, point, points_dir / point.name, token, kernel_cache)
            if group not in groups:
                groups[group] = client.submit(
                    _prepare_surfaces, task, pure=False, retries=1,
                    key=f"pdeband-surface-{token}-{len(groups)}")
            future = client.submit(_run_point, task, groups[group], pure=False, retries=1,
                                   key=f"pdeband-point-{token}-{point.index}")
            futures[future] = point
        result.surface_groups = len(groups)
        keys = {str(f.key) for f in futures}
        bar = tqdm(total=len(futures), desc=f"sweep {sweep.name}", unit="point",
                   disable=not progress, leave=True)
        failed = 0
        completed = as_completed(futures)
        last_poll = 0.0
        while not completed.is_empty():
            batch = completed.next_batch(block=False)
            for future in batch:
                point = futures[future]
                record = _collect(future, point, points_dir / point.name)
                records[point.index] = record
                keys.discard(str(future.key))
                failed += record["status"] == "failed"
                bar.update(1)
            now = time.perf_counter()
            if batch or now - last_poll > 0.5:
                last_poll = now
                bar.set_postfix_str(f"running {_running(client, keys)}, failed {failed}, "
                                    f"skipped {result.skipped}", refresh=True)
            if not batch:
                time.sleep(0.1)
        bar.close()
    finally:
        for item in closing:
            with contextlib.suppress(Exception):
                item.close()


def _collect(future, point: SweepPoint, point_dir: Path) -> dict:
    """A finished future's record; a task that raised (or lost its workers) failed."""
    if future.status == "finished":
        return future.result()
    try:
        error = future.exception()
    except Exception as err:  # noqa: BLE001 - e.g. a cancelled future
        error = err
    name = type(error).__name__
    if name == "KilledWorker":
        message = ("the worker running this point was lost twice (killed, out of memory or "
                   f"crashed); dask gave up: {error}")
    else:
        message = f"{name}: {error}"
    record = {"index": point.index, "name": point.name, "status": "failed", "error": message,
              "error_type": name, "attempts": 0, "worker": "",
              "traceback": "".join(traceback.format_exception(error)) if isinstance(
                  error, BaseException) else ""}
    with contextlib.suppress(OSError, ValueError, KeyError):
        record["attempts"] = int(json.loads((point_dir / "attempts.json").read_text())[
            "attempts"])
    with contextlib.suppress(OSError):
        _write_error(point_dir, record)
    return record


# --------------------------------------------------------------------------- tables and plots


def _trend(xs: Sequence[float], ys: Sequence[float]) -> str:
    """Band-count trend over increasing x: increase, decrease, none, rises, then falls, ..."""
    def number(value):
        return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(
            value)

    if not all(number(x) for x in xs if x is not None):
        xs = list(range(len(xs)))  # text values: in the order given
    pairs = sorted((x, y) for x, y in zip(xs, ys, strict=True)
                   if number(x) and number(y))
    if len(pairs) < 2:
        return "undetermined"
    ys = [y for _, y in pairs]
    steps = [b - a for a, b in zip(ys, ys[1:], strict=False)]
    signs = [s for s in (math.copysign(1, d) if d else 0 for d in steps) if s]
    if not signs:
        return "none"
    if all(s > 0 for s in signs):
        return "increase"
    if all(s < 0 for s in signs):
        return "decrease"
    changes = sum(1 for a, b in zip(signs, signs[1:], strict=False) if a != b)
    if changes == 1:
        return "rises, then falls" if signs[0] > 0 else "falls, then rises"
    return "non-monotonic"


def _agrees(model: str, thesis: str) -> bool | None:
    if not thesis or model == "undetermined":
        return None
    for word in ("increase", "decrease", "rises, then falls", "falls, then rises"):
        if thesis.startswith(word):
            return model == word
    return None


def _study_rows(result: SweepResult, study: Study) -> list[dict]:
    return [row for row in result.rows if row["study"] == study.name]


def _number(value, spec: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec)


def trend_table(result: SweepResult, y: str = "bands_developed") -> str:
    """One row per study: values, band counts, pdeband's trend beside the thesis's.

    The trend is judged on ``y``, by default ``bands_developed``: the final band
    count where the final band purity reaches the sweep's ``onset_purity``, and
    0 where it does not (a mixture that stays mixed still shows the seeded
    noise as many "bands" of purity near 1/2). The band counts column shows
    ``bands_final``, starred where the bands did not develop.

    Args:
        result: A sweep result.
        y: The column whose trend is judged.

    Returns:
        str: A Markdown table.
    """
    lines = [
        "| study | x | values | bands (end) | measured onset (s) | pdeband trend | thesis trend "
        "| agrees |",
        "|---|---|---|---|---|---|---|---|",
    ]
    purity = result.sweep.onset_purity

    def count(row):
        if row["status"] == "failed":
            return "failed"
        text = _number(row["bands_final"], "g")
        developed = row.get("purity_final") is not None and row["purity_final"] >= purity
        return text if developed else f"{text}*"

    for study in result.sweep.studies:
        rows = sorted(_study_rows(result, study), key=lambda r: (r[study.x] is None, r[study.x]))
        xs = [row[study.x] for row in rows]
        ys = [row.get(y) if row["status"] == "done" else None for row in rows]
        model = _trend(xs, ys)
        agrees = {True: "yes", False: "**no**", None: "-"}[_agrees(model, study.thesis_trend)]
        values = " / ".join(_short(x) for x in xs)
        counts = " / ".join(count(row) for row in rows)
        onsets = " / ".join(_number(row["onset_measured_s"], ".3g") for row in rows)
        lines.append(f"| {study.name} | {study.x} | {values} | {counts} | {onsets} | {model} | "
                     f"{study.thesis_trend or '-'} | {agrees} |")
    if any(row["status"] == "done" and (row.get("purity_final") is None
                                        or row["purity_final"] < purity)
           for row in result.rows):
        lines.append("")
        lines.append(f"\\* no developed bands: the final purity stays below {purity:g} (the count "
                     "is seeded noise); the trend counts such a point as 0 bands.")
    return "\n".join(lines)


def point_table(result: SweepResult) -> str:
    """One row per point: the swept values, the thesis's remark and pdeband's answer.

    Args:
        result: A sweep result.

    Returns:
        str: A Markdown table.
    """
    thesis = any(row.get("thesis") for row in result.rows)
    several = len(result.sweep.studies) > 1
    head = ["point", "parameters"] + (["thesis"] if thesis else []) + [
        "bands (end)", "predicted onset (s)", "measured onset (s)", "purity", "status"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row, point in zip(result.rows, result.sweep.points, strict=True):
        label = f"{point.study}: {point.label}" if several else point.label
        cells = [str(row["index"]), label] + ([row.get("thesis") or "-"] if thesis else [])
        status = row["status"] if row["status"] == "done" else (
            f"failed: {row['error_type'] or row['error'][:60]}")
        cells += [_number(row["bands_final"], "g"), _number(row["onset_predicted_s"], ".3g"),
                  _number(row["onset_measured_s"], ".3g"), _number(row["purity_final"], ".3f"),
                  status]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot_sweep(result: SweepResult, x: str | None = None, y: str = "bands_final", *,
               ax=None, predicted: bool = True):
    """Plot a column against a swept key: one panel per study, or one axes for ``x``.

    Finished points are filled markers; points whose final purity stays below
    the sweep's ``onset_purity`` (no developed bands: what is counted is the
    seeded noise) are open markers; failed points are red crosses on the
    bottom axis.

    Args:
        result: A sweep result.
        x: The column on the horizontal axis; ``None`` draws one panel per
            study against its own ``x`` (the first swept key unless the study
            names one).
        y: The column on the vertical axis.
        ax: Axes to draw into (only with one panel).
        predicted: With ``y = "bands_final"``, draw the bands expected from
            linear stability (``expected_bands_predicted``) as a dashed line.

    Returns:
        matplotlib.figure.Figure: The figure.
    """
    from matplotlib.figure import Figure

    studies = result.sweep.studies
    if x is not None:
        panels = [(f"{result.sweep.name}", x, [s for s in studies if any(
            row.get(x) is not None for row in _study_rows(result, s))])]
        if not panels[0][2]:
            raise ParameterError("x", x, f"a column of the sweep: {', '.join(result.rows[0])}")
    else:
        panels = [(s.name, s.x, [s]) for s in studies]
    if ax is not None:
        if len(panels) != 1:
            raise ParameterError("ax", "axes", "None for a sweep with several studies")
        figure, axes = ax.figure, [ax]
    else:
        ncols = min(4, len(panels))
        nrows = math.ceil(len(panels) / ncols)
        figure = Figure(figsize=(3.6 * ncols + 0.4, 3.2 * nrows), layout="constrained")
        axes = list(np.atleast_1d(figure.subplots(nrows, ncols, squeeze=False).ravel()))
        for extra in axes[len(panels):]:
            extra.set_axis_off()
    import textwrap

    from matplotlib.ticker import MaxNLocator

    purity = result.sweep.onset_purity
    for axis, (title, column, members) in zip(axes, panels, strict=False):
        tops = [1.0]
        for number, study in enumerate(members):
            rows = sorted((r for r in _study_rows(result, study) if r.get(column) is not None),
                          key=lambda r: r[column])
            color = f"C{number}"
            done = [r for r in rows if r["status"] == "done" and r.get(y) is not None]
            tops += [r[y] for r in done]
            axis.plot([r[column] for r in done], [r[y] for r in done], "-", color=color,
                      alpha=0.5, label=study.name if len(members) > 1 else None)
            developed = [r for r in done if (r.get("purity_final") or 0) >= purity]
            noise = [r for r in done if (r.get("purity_final") or 0) < purity]
            axis.plot([r[column] for r in developed], [r[y] for r in developed], "o",
                      color=color)
            if noise:
                axis.plot([r[column] for r in noise], [r[y] for r in noise], "o", color=color,
                          markerfacecolor="none",
                          label=f"no developed bands (purity < {purity:g}): seeded noise")
            expected = [r for r in done if r.get("expected_bands_predicted") is not None]
            if predicted and y == "bands_final" and expected:
                tops += [r["expected_bands_predicted"] for r in expected]
                axis.plot([r[column] for r in expected],
                          [r["expected_bands_predicted"] for r in expected], "--", color=color,
                          alpha=0.6, label="predicted (linear stability)" if number == 0
                          else None)
            failed = [r for r in rows if r["status"] == "failed"]
            if failed:
                axis.plot([r[column] for r in failed], [0] * len(failed), "x", color="red",
                          markersize=9, clip_on=False, label="failed")
        axis.set_xlabel(column)
        axis.set_ylabel(y)
        trend = members[0].thesis_trend if len(members) == 1 else ""
        heading = title + ("\n" + textwrap.fill(f"thesis: {trend}", 48) if trend else "")
        axis.set_title(heading, fontsize=9)
        axis.set_ylim(0, max(tops) * 1.15 + 0.5)
        axis.yaxis.set_major_locator(MaxNLocator(integer=True))
        axis.grid(alpha=0.3)
        if axis.get_legend_handles_labels()[0]:
            axis.legend(fontsize=7)
    return figure


def format_result(result: SweepResult) -> str:
    """The text that ``pdeband sweep`` prints: counts, the point table, the trend table."""
    lines = [
        f"sweep          {result.sweep.name}: {result.sweep.description}",
        f"points         {len(result)}: {result.done} done, {result.failed} failed "
        f"({result.ran} run now, {result.skipped} from an earlier call, "
        f"{result.retried} retried after a lost worker)",
    ]
    if result.ran:
        lines.append(f"workers        {result.workers}, {result.surface_groups} free-surface "
                     f"group(s), warm-up {result.warm_up_s:.1f} s")
    lines += [f"wall time      {result.wall_time_s:.1f} s", "", point_table(result), "",
              trend_table(result), ""]
    for row in result.rows:
        if row["status"] == "failed":
            lines.append(f"failed {row['point']}: {row['error']}")
    lines.append(f"summary        {result.summary_file}")
    return "\n".join(lines)


__all__ = [
    "Sweep", "SweepPoint", "SweepResult", "Study", "format_result", "list_sweep_presets",
    "load_result", "load_sweep", "plot_sweep", "point_results", "point_table", "read_summary",
    "run_sweep", "shared_surfaces", "surface_group_key", "trend_table",
]
