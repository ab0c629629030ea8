"""The sweep spec (TOML) and its expansion into cells and runs.

A *cell* is one configuration: env × preset × one combination of the
`[grid]` values × one variant. A *run* is a cell with a seed; its directory is
`OUT/<cell>/seed<N>`. Every key of the spec is documented in
`examples/sweep_documented.toml`; this module checks them all, and an error
names the key and what was wrong with it.

Cell names are built only from the spec's values (never from the order runs
finish in), with the grid keys sorted, so the same spec always gives the same
directories and a resumed sweep finds its runs again.
"""

from __future__ import annotations

import itertools
import json
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python < 3.11
    import tomli as tomllib

PRESETS = ("paper", "paper-literal", "authors")

TOP_KEYS = {
    "out": "output directory",
    "envs": "list of env ids",
    "seeds": "list of seeds, or { first = N, count = M }",
    "presets": "list of presets",
    "steps": "steps per run, or a table env id → steps",
    "cpus_per_run": "CPUs Ray reserves for each run",
    "set": "--set overrides of every run",
    "grid": "lists of --set values whose cartesian product makes cells",
    "variants": "named sets of --set overrides",
    "options": "table env id → its env options",
}
VARIANT_KEYS = {"name", "set", "envs"}

# What may appear in a cell's name: the rest of a value becomes '_'.
_NAME_UNSAFE = re.compile(r"[^A-Za-z0-9._=+,-]")
_VARIANT_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
CELL_SEPARATOR = "__"


class SpecError(ValueError):
    """A spec that cannot be run; the message names the key."""


@dataclass(frozen=True)
class Cell:
    """One configuration; its runs differ only by seed."""

    name: str
    env: str
    preset: str
    steps: int
    # (key, value) in the order they are passed; values are TOML values.
    overrides: tuple = ()
    options: tuple = ()
    variant: str = ""
    grid: tuple = ()  # the (key, value) pairs of the grid point alone

    def set_args(self) -> list[str]:
        """`--set k=v` arguments; values as JSON, which `train --set` parses."""
        args = []
        for key, value in self.overrides:
            args += ["--set", f"{key}={json.dumps(value)}"]
        return args

    def option_args(self) -> list[str]:
        args = []
        for key, value in self.options:
            args += ["--option", f"{key}={_option_text(value)}"]
        return args


@dataclass(frozen=True)
class Run:
    cell: Cell
    seed: int
    dir: Path
    # `--threads` of its train and eval: the CPUs Ray reserves for it (not
    # part of the run's identity: the results do not depend on it).
    threads: int = 1

    @property
    def label(self) -> str:
        return f"{self.cell.name}/seed{self.seed}"


@dataclass
class Spec:
    out: Path
    envs: list
    seeds: list
    presets: list
    steps: dict  # env id → steps
    cpus_per_run: float
    fixed: dict  # [set]
    grid: dict  # key → list of values
    variants: list  # [(name, overrides dict, envs or None)]
    options: dict  # env id → dict
    cells: list = field(default_factory=list)

    def runs(self) -> list[Run]:
        return [
            Run(cell, seed, self.out / cell.name / f"seed{seed}", max(1, int(self.cpus_per_run)))
            for cell in self.cells
            for seed in self.seeds
        ]


def load(path: Path, out: Path | None = None) -> Spec:
    """Reads and checks a spec file; `out` (the command line's --out) wins over the file's."""
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise SpecError(f"cannot read the spec {path}: {e.strerror}") from None
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path} is not valid TOML: {e}") from None
    return parse(table, out)


def parse(table: dict, out: Path | None = None) -> Spec:
    """Checks a parsed spec and expands it into cells."""
    unknown = sorted(set(table) - set(TOP_KEYS))
    if unknown:
        known = ", ".join(TOP_KEYS)
        raise SpecError(f"unknown key(s) {', '.join(map(repr, unknown))} (known: {known})")

    if out is None:
        if "out" not in table:
            raise SpecError("`out` is missing (or give --out DIR)")
        out = _string(table["out"], "out")
    envs = _string_list(table.get("envs"), "envs", required=True)
    seeds = _seeds(table.get("seeds"))
    presets = _string_list(table.get("presets", ["paper"]), "presets", required=True)
    for p in presets:
        if p not in PRESETS:
            raise SpecError(f"`presets`: unknown preset {p!r} (known: {', '.join(PRESETS)})")
    steps = _steps(table.get("steps"), envs)
    cpus = table.get("cpus_per_run", 1)
    if isinstance(cpus, bool) or not isinstance(cpus, (int, float)) or not cpus > 0:
        raise SpecError(f"`cpus_per_run` must be a positive number, not {cpus!r}")

    fixed = _overrides(table.get("set", {}), "set")
    grid = _grid(table.get("grid", {}))
    for key in grid:
        if key in fixed:
            raise SpecError(f"`grid.{key}`: also in [set]; give it in one of them")
    variants = _variants(table.get("variants"), envs, grid)
    options = _options(table.get("options", {}), envs)

    spec = Spec(
        out=Path(out),
        envs=envs,
        seeds=seeds,
        presets=presets,
        steps=steps,
        cpus_per_run=cpus,
        fixed=fixed,
        grid=grid,
        variants=variants,
        options=options,
    )
    spec.cells = expand(spec)
    return spec


def expand(spec: Spec) -> list[Cell]:
    """envs × presets × grid points × variants, in the spec's order (grid keys sorted)."""
    keys = sorted(spec.grid)
    points = [tuple(zip(keys, values)) for values in itertools.product(*(spec.grid[k] for k in keys))]
    cells = []
    for env in spec.envs:
        for preset in spec.presets:
            for point in points:
                for name, variant_set, variant_envs in spec.variants:
                    if variant_envs is not None and env not in variant_envs:
                        continue
                    # Later wins: [set], then the grid point, then the variant.
                    merged = dict(spec.fixed)
                    merged.update(point)
                    merged.update(variant_set)
                    parts = [env, preset] + [f"{k}={_name_text(v)}" for k, v in point]
                    if name:
                        parts.append(name)
                    cells.append(
                        Cell(
                            name=_NAME_UNSAFE.sub("_", CELL_SEPARATOR.join(parts)),
                            env=env,
                            preset=preset,
                            steps=spec.steps[env],
                            overrides=tuple(merged.items()),
                            options=tuple(spec.options.get(env, {}).items()),
                            variant=name,
                            grid=point,
                        )
                    )
    seen = {}
    for c in cells:
        if c.name in seen:
            raise SpecError(
                f"two cells get the same directory name {c.name!r}: grid values that differ "
                "only in characters a directory name cannot hold"
            )
        seen[c.name] = c
    return cells


# --- the checks of single keys ------------------------------------------------


def _string(value, key: str) -> str:
    if not isinstance(value, str) or not value:
        raise SpecError(f"`{key}` must be a non-empty string, not {value!r}")
    return value


def _string_list(value, key: str, required: bool = False) -> list:
    if value is None:
        if required:
            raise SpecError(f"`{key}` is missing")
        return []
    if not isinstance(value, list) or (required and not value):
        raise SpecError(f"`{key}` must be a non-empty list of strings, not {value!r}")
    for v in value:
        if not isinstance(v, str) or not v:
            raise SpecError(f"`{key}`: {v!r} is not a non-empty string")
    if len(set(value)) != len(value):
        raise SpecError(f"`{key}` lists a value twice: {value!r}")
    return list(value)


def _seeds(value) -> list:
    if value is None:
        raise SpecError("`seeds` is missing")
    if isinstance(value, dict):
        extra = sorted(set(value) - {"first", "count"})
        if extra or "count" not in value:
            raise SpecError(f"`seeds` as a table takes `first` (default 0) and `count`, not {value!r}")
        first, count = value.get("first", 0), value["count"]
        for k, v in (("first", first), ("count", count)):
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise SpecError(f"`seeds.{k}` must be a non-negative integer, not {v!r}")
        if count == 0:
            raise SpecError("`seeds.count` must be at least 1")
        value = list(range(first, first + count))
    if not isinstance(value, list) or not value:
        raise SpecError(f"`seeds` must be a non-empty list of integers or {{ first, count }}, not {value!r}")
    for s in value:
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < 2**64:
            raise SpecError(f"`seeds`: {s!r} is not an integer in 0..2^64")
    if len(set(value)) != len(value):
        raise SpecError(f"`seeds` lists a seed twice: {value!r}")
    return list(value)


def _steps(value, envs: list) -> dict:
    def check(v, key):
        if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
            raise SpecError(f"`{key}` must be a positive integer, not {v!r}")
        return v

    if value is None:
        raise SpecError("`steps` is missing")
    if isinstance(value, dict):
        extra = sorted(set(value) - set(envs))
        if extra:
            raise SpecError(f"`steps`: {', '.join(map(repr, extra))} not in `envs`")
        missing = [e for e in envs if e not in value]
        if missing:
            raise SpecError(f"`steps`: no steps for {', '.join(map(repr, missing))}")
        return {e: check(value[e], f"steps.{e}") for e in envs}
    return {e: check(value, "steps") for e in envs}


def _value(v, key: str):
    """A --set value: a number, bool, string or list of them (what config.json holds)."""
    if isinstance(v, float) and not math.isfinite(v):
        raise SpecError(f"`{key}`: {v!r} is not a finite number")
    if isinstance(v, (bool, int, float, str)):
        return v
    if isinstance(v, list):
        return [_value(x, key) for x in v]
    raise SpecError(f"`{key}`: {v!r} is not a number, boolean, string or list")


def _overrides(value, key: str) -> dict:
    if not isinstance(value, dict):
        raise SpecError(f"`{key}` must be a table of hyper-parameter = value, not {value!r}")
    return {k: _value(v, f"{key}.{k}") for k, v in value.items()}


def _grid(value) -> dict:
    if not isinstance(value, dict):
        raise SpecError(f"`grid` must be a table of hyper-parameter = [values], not {value!r}")
    grid = {}
    for k, values in value.items():
        if not isinstance(values, list) or not values:
            raise SpecError(f"`grid.{k}` must be a non-empty list of values, not {values!r}")
        checked = [_value(v, f"grid.{k}") for v in values]
        if len({json.dumps(v) for v in checked}) != len(checked):
            raise SpecError(f"`grid.{k}` lists a value twice: {values!r}")
        grid[k] = checked
    return grid


def _variants(value, envs: list, grid: dict) -> list:
    if value is None:
        return [("", {}, None)]
    if not isinstance(value, list) or not value:
        raise SpecError("`variants` must be a non-empty array of tables ([[variants]])")
    variants, names = [], set()
    for i, v in enumerate(value):
        where = f"variants[{i}]"
        if not isinstance(v, dict):
            raise SpecError(f"`{where}` must be a table, not {v!r}")
        extra = sorted(set(v) - VARIANT_KEYS)
        if extra:
            raise SpecError(f"`{where}`: unknown key(s) {', '.join(map(repr, extra))} (known: name, set, envs)")
        name = v.get("name")
        if not isinstance(name, str) or not _VARIANT_NAME.match(name):
            raise SpecError(
                f"`{where}.name` must be a name of letters, digits, '.', '_', '-' (not {name!r})"
            )
        if name in names:
            raise SpecError(f"`{where}.name`: {name!r} is used twice")
        names.add(name)
        overrides = _overrides(v.get("set", {}), f"{where}.set")
        for k in overrides:
            if k in grid:
                raise SpecError(f"`{where}.set.{k}`: also a grid key; a cell would have two values")
        only = v.get("envs")
        if only is not None:
            only = _string_list(only, f"{where}.envs", required=True)
            extra = [e for e in only if e not in envs]
            if extra:
                raise SpecError(f"`{where}.envs`: {', '.join(map(repr, extra))} not in `envs`")
        variants.append((name, overrides, only))
    return variants


def _options(value, envs: list) -> dict:
    if not isinstance(value, dict):
        raise SpecError(f"`options` must be a table env id → {{ key = value }}, not {value!r}")
    options = {}
    for env, opts in value.items():
        if env not in envs:
            raise SpecError(f"`options.{env}`: {env!r} is not in `envs`")
        if not isinstance(opts, dict):
            raise SpecError(f"`options.{env}` must be a table of option = value, not {opts!r}")
        for k, v in opts.items():
            if isinstance(v, (list, dict)) or (isinstance(v, float) and not math.isfinite(v)):
                raise SpecError(f"`options.{env}.{k}`: {v!r} is not a single finite value")
        options[env] = dict(opts)
    return options


def _option_text(v) -> str:
    """Env options are strings on the command line (`--option k=v`)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def _name_text(v) -> str:
    """A grid value as it appears in a cell's name."""
    if isinstance(v, str):
        return v
    if isinstance(v, list):
        return ",".join(_name_text(x) for x in v)
    return json.dumps(v)
