"""Study configuration: the shipped presets, a user's TOML override, and their validation.

A study is described by one TOML document (``presets/<study>.toml`` in this package, the paper's
values). Its tables:

``[study]``
    ``task``, ``backend`` (``"native"`` or ``"fmpy"``), ``seed``, ``runs``, ``trials``,
    ``steps_per_trial``, ``eval_every`` (score after every n-th trial and the last one), ``clock``
    (``"per_trial"`` as the paper, or ``"total"``), ``title``.
``[agent]``
    Parameters shared by all variants (any parameter of any agent; each variant takes the ones its
    agent knows).
``[[variants]]``
    One learner each: ``label`` (unique, readable), ``agent`` (``"olspi"``, ``"oklspi"``,
    ``"aolspi"``), ``enabled``, the agent's parameters in the names of :mod:`lspi.agents`
    (``sigma``, ``grid = {low, high, counts}``, ``action_range``, ``M``, ``actions``, ``mu0``,
    ``sparsification``, ``p_e``, ``gamma``, ``beta``, ``k_theta``, ``epsilon``, ``epsilon_min``,
    ``solver``), and optionally ``sweep = {parameter, values}`` or
    ``sweep = {parameter, low, high, count, scale = "linear" | "log"}``, which expands the variant
    into one variant per value (labelled ``"<label> <parameter>=<value>"``, grouped under ``label``;
    ALD's threshold ``mu0`` is shown as ``delta0``, its name in (10)).
``[reference]``
    The dynamic-programming reference of the pendulum (see :mod:`lspi.studies.reference`).
``[analysis]``
    An a-posteriori analysis: ``leave_one_out = true`` runs the leave-one-out check of the
    extrapolation (31)-(32) on each run's final A and b, with trust radius ``p_e`` (Fig. 8).
``[figures]``
    ``formats`` (``["png", "pdf"]``), ``dpi``, ``ci`` (``"t"``: Student-t 95 % interval of the mean;
    ``"normal"``: 1.96 standard errors).
``[full]``
    The same tables again, applied on top by ``--full`` (the paper's size).

Merging an override into a preset (:func:`merge`): tables merge key by key, recursively; arrays
replace, except ``variants``, which merge by ``label`` (a known label updates that variant, a new
label adds one, ``enabled = false`` drops one). Unknown keys are errors that name the key.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import re
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .agent_factory import make_agent

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python < 3.11
    import tomli as _toml  # type: ignore[no-redef]

__all__ = ["STUDIES", "StudyConfig", "Variant", "load_preset", "preset_text", "read_toml", "merge",
           "resolve", "run_seed", "slugify", "canonical_name"]

PathLike = Union[str, "os.PathLike[str]"]

#: Study name -> preset file in ``lspi/studies/presets``.
STUDIES: Dict[str, str] = {
    "pendulum": "pendulum.toml",
    "car-on-hill": "car_on_hill.toml",
    "sparsification": "sparsification.toml",
    "trust-radius": "trust_radius.toml",
    "extrapolation": "extrapolation.toml",
}

AGENTS = ("olspi", "oklspi", "aolspi")
_COMMON = ("gamma", "beta", "k_theta", "epsilon", "epsilon_min", "solver", "A_start")
#: The kernel agents' kernel and TD system (issue 13): defaults the paper's Gaussian, dense system.
_KERNEL = ("kernel", "kernel_radius", "system")
#: Parameters each agent accepts (the keyword names of lspi.Olspi / Oklspi / Aolspi).
AGENT_PARAMETERS: Dict[str, Tuple[str, ...]] = {
    "olspi": ("sigma", "grid", "centers", "action_range", "M", "actions") + _COMMON,
    "oklspi": ("sigma", "actions", "action_range", "mu0", "sparsification", "p_e") + _KERNEL + _COMMON,
    "aolspi": ("sigma", "action_range", "M", "actions", "mu0", "sparsification", "p_e") + _KERNEL + _COMMON,
}
_ALL_PARAMETERS = tuple(sorted({p for ps in AGENT_PARAMETERS.values() for p in ps}))
_VARIANT_META = ("label", "agent", "enabled", "sweep")
_SWEEP_KEYS = ("parameter", "values", "low", "high", "count", "scale")

_STUDY_KEYS = ("name", "title", "task", "backend", "seed", "runs", "trials", "steps_per_trial", "eval_every",
               "clock")
_REFERENCE_KEYS = ("enabled", "grid", "torques", "gamma", "tolerance", "max_iterations", "horizon")
_ANALYSIS_KEYS = ("leave_one_out", "p_e")
_FIGURE_KEYS = ("formats", "dpi", "ci")
_TOP_KEYS = ("study", "agent", "variants", "reference", "analysis", "figures", "full")

TASKS = ("pendulum_swingup", "car_on_hill")
BACKENDS = ("native", "fmpy")


# ------------------------------------------------------------------------------------------ reading
def canonical_name(name: str) -> str:
    """The study's canonical name (``car_on_hill`` and ``car-on-hill`` are the same study)."""
    key = str(name).strip().lower().replace("_", "-")
    if key not in STUDIES:
        raise ValueError(f"study: expected one of {', '.join(STUDIES)}, got {name!r}")
    return key


def preset_text(name: str) -> str:
    """The shipped preset TOML of study ``name``, as text."""
    return resources.files(__package__).joinpath("presets", STUDIES[canonical_name(name)]).read_text("utf-8")


def load_preset(name: str) -> Dict[str, Any]:
    """The shipped preset of study ``name``, parsed (not yet validated)."""
    return _toml.loads(preset_text(name))


def read_toml(path: PathLike) -> Dict[str, Any]:
    """Parse the TOML file ``path``; errors name the file."""
    try:
        with open(os.fspath(path), "rb") as handle:
            return _toml.load(handle)
    except FileNotFoundError:
        raise ValueError(f"--config: no such file {os.fspath(path)!r}") from None
    except _toml.TOMLDecodeError as exc:
        raise ValueError(f"--config: {os.fspath(path)!r} is not valid TOML: {exc}") from None


def slugify(label: str) -> str:
    """A file-system-safe name for a variant label (``"AOLSPI (p_e=0.5)"`` -> ``"aolspi-p-e-0-5"``)."""
    slug = re.sub(r"[^a-z0-9]+", "-", str(label).lower()).strip("-")
    return slug or "variant"


# ------------------------------------------------------------------------------------------ merging
def merge(base: Mapping[str, Any], override: Mapping[str, Any], _path: str = "") -> Dict[str, Any]:
    """``override`` merged into a copy of ``base`` (see the module docstring for the rules)."""
    out = copy.deepcopy(dict(base))
    for key, value in override.items():
        where = f"{_path}{key}"
        if key == "variants" and _path in ("", "full."):
            out[key] = _merge_variants(out.get(key, []), value, where)
        elif isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value, where + ".")
        else:
            out[key] = copy.deepcopy(value)
    return out


def _merge_variants(base: Any, override: Any, where: str) -> List[Dict[str, Any]]:
    if not isinstance(override, list) or not all(isinstance(v, Mapping) for v in override):
        raise ValueError(f"{where}: expected an array of tables ([[variants]])")
    out = [copy.deepcopy(dict(v)) for v in (base or [])]
    index = {v.get("label"): i for i, v in enumerate(out)}
    for i, variant in enumerate(override):
        label = variant.get("label")
        if not isinstance(label, str) or not label:
            raise ValueError(f"{where}[{i}].label: every variant needs a non-empty string label")
        if label in index:
            out[index[label]] = merge(out[index[label]], variant, f"{where}[{label!r}].")
        else:
            index[label] = len(out)
            out.append(copy.deepcopy(dict(variant)))
    return out


# --------------------------------------------------------------------------------------- validation
def _check_keys(table: Any, allowed: Sequence[str], where: str) -> Dict[str, Any]:
    if not isinstance(table, Mapping):
        raise ValueError(f"{where}: expected a table, got {type(table).__name__}")
    for key in table:
        if key not in allowed:
            raise ValueError(f"{where}.{key}: unknown key {key!r} (known keys: {', '.join(allowed)})")
    return dict(table)


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(float(x))


def _number(x: Any, where: str) -> float:
    if not _is_number(x):
        raise ValueError(f"{where}: expected a finite number, got {x!r}")
    return float(x)


def _integer(x: Any, where: str, minimum: int = 1) -> int:
    if isinstance(x, bool) or not isinstance(x, int) or x < minimum:
        raise ValueError(f"{where}: expected an integer >= {minimum}, got {x!r}")
    return int(x)


def _numbers(x: Any, where: str, length: Optional[int] = None) -> List[float]:
    if not isinstance(x, list) or not x or not all(_is_number(v) for v in x):
        raise ValueError(f"{where}: expected a non-empty array of numbers, got {x!r}")
    if length is not None and len(x) != length:
        raise ValueError(f"{where}: expected {length} numbers, got {len(x)}")
    return [float(v) for v in x]


def _choice(x: Any, choices: Sequence[str], where: str) -> str:
    if x not in choices:
        raise ValueError(f"{where}: expected one of {', '.join(map(repr, choices))}, got {x!r}")
    return str(x)


def run_seed(seed: int, run: int) -> int:
    """Seed of run ``run`` (1-based) of a study started with ``seed``.

    ``numpy.random.SeedSequence(seed, spawn_key=(run,)).generate_state(1)[0]``: independent
    streams for different runs, reproducible from ``(seed, run)`` alone, the same for every variant.
    """
    return int(np.random.SeedSequence(int(seed), spawn_key=(int(run),)).generate_state(1, np.uint32)[0])


@dataclass(frozen=True)
class Variant:
    """One learner of a study: a label and the complete keyword arguments of its agent class."""

    label: str
    slug: str
    group: str
    agent: str
    params: Dict[str, Any]
    sweep_parameter: Optional[str] = None
    sweep_value: Optional[float] = None

    def describe(self) -> Dict[str, Any]:
        """The columns of the tidy table that describe this variant."""
        p = self.params
        return {
            "algorithm": self.label,
            "group": self.group,
            "agent": self.agent,
            "sparsification": p.get("sparsification", "none" if self.agent == "olspi" else "coherence"),
            "threshold": float(p["mu0"]) if "mu0" in p else float("nan"),
            "p_e": float(p["p_e"]) if "p_e" in p else float("nan"),
        }


@dataclass
class StudyConfig:
    """A validated, resolved study: what runs, with which seeds, and how its results are drawn."""

    name: str
    title: str
    task: str
    backend: str
    seed: int
    runs: int
    trials: int
    steps_per_trial: int
    eval_every: int
    clock: str
    variants: List[Variant]
    reference: Dict[str, Any]
    analysis: Dict[str, Any]
    figures: Dict[str, Any]
    full: bool = False
    document: Dict[str, Any] = field(default_factory=dict)

    def seeds(self) -> Dict[int, int]:
        """Run (1-based) -> seed."""
        return {k: run_seed(self.seed, k) for k in range(1, self.runs + 1)}

    def run_spec(self, variant: Variant, run: int) -> Dict[str, Any]:
        """Everything that determines the numbers of one run (hashed to recognise finished runs)."""
        from .. import __version__

        return {
            "study": self.name, "task": self.task, "trials": self.trials, "steps_per_trial": self.steps_per_trial,
            "eval_every": self.eval_every, "clock": self.clock, "agent": variant.agent, "params": variant.params,
            "analysis": self.analysis, "seed": run_seed(self.seed, run), "lspi": __version__,
        }

    def run_hash(self, variant: Variant, run: int) -> str:
        """sha256 of :meth:`run_spec`: a stored run with the same hash is reused, never recomputed."""
        text = json.dumps(self.run_spec(variant, run), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def to_dict(self) -> Dict[str, Any]:
        """JSON-friendly description (for the manifest)."""
        return {
            "name": self.name, "title": self.title, "task": self.task, "backend": self.backend, "seed": self.seed,
            "runs": self.runs, "trials": self.trials, "steps_per_trial": self.steps_per_trial,
            "eval_every": self.eval_every, "clock": self.clock, "full": self.full,
            "variants": [{"label": v.label, "slug": v.slug, "group": v.group, "agent": v.agent, "params": v.params,
                          "sweep_parameter": v.sweep_parameter, "sweep_value": v.sweep_value}
                         for v in self.variants],
            "reference": self.reference, "analysis": self.analysis, "figures": self.figures,
            "document": self.document,
        }


def _sweep_values(sweep: Any, where: str) -> Tuple[str, List[float]]:
    sweep = _check_keys(sweep, _SWEEP_KEYS, where)
    parameter = sweep.get("parameter")
    if parameter not in ("mu0", "p_e", "beta", "gamma", "k_theta", "M"):
        raise ValueError(f"{where}.parameter: expected one of 'mu0', 'p_e', 'beta', 'gamma', 'k_theta', 'M', "
                         f"got {parameter!r}")
    if "values" in sweep:
        extra = [k for k in ("low", "high", "count", "scale") if k in sweep]
        if extra:
            raise ValueError(f"{where}.{extra[0]}: give either `values` or `low`/`high`/`count`, not both")
        return parameter, _numbers(sweep["values"], f"{where}.values")
    for key in ("low", "high", "count"):
        if key not in sweep:
            raise ValueError(f"{where}.{key}: missing (give `values`, or `low`, `high` and `count`)")
    low, high = _number(sweep["low"], f"{where}.low"), _number(sweep["high"], f"{where}.high")
    count = _integer(sweep["count"], f"{where}.count")
    scale = _choice(sweep.get("scale", "linear"), ("linear", "log"), f"{where}.scale")
    if scale == "log":
        if low <= 0 or high <= 0:
            raise ValueError(f"{where}.low: a log-spaced sweep needs positive low and high, got {low}, {high}")
        values = np.logspace(math.log10(low), math.log10(high), count)
    else:
        values = np.linspace(low, high, count)
    return parameter, [float(v) for v in values]


def _variant_params(agent: str, shared: Mapping[str, Any], variant: Mapping[str, Any], where: str) -> Dict[str, Any]:
    allowed = AGENT_PARAMETERS[agent]
    params = {k: copy.deepcopy(v) for k, v in shared.items() if k in allowed}
    for key, value in variant.items():
        if key in _VARIANT_META:
            continue
        if key not in allowed:
            raise ValueError(f"{where}.{key}: unknown parameter {key!r} for agent {agent!r} "
                             f"(known: {', '.join(allowed)})")
        params[key] = copy.deepcopy(value)
    # A variant's own action set or interval wins over the other one shared by all variants (an
    # [agent] action_range meant for OLSPI/AOLSPI does not reach OKLSPI's discrete actions).
    for own, other in (("actions", "action_range"), ("action_range", "actions")):
        if own in variant and other in params and other not in variant:
            del params[other]
    if "sigma" not in params:
        raise ValueError(f"{where}.sigma: missing (the diagonal of the kernel variance of (34))")
    params["sigma"] = _numbers(params["sigma"], f"{where}.sigma")
    for key in ("action_range",):
        if key in params:
            params[key] = _numbers(params[key], f"{where}.{key}", 2)
    if "actions" in params:
        params["actions"] = _numbers(params["actions"], f"{where}.actions")
    if "grid" in params:
        grid = _check_keys(params["grid"], ("low", "high", "counts"), f"{where}.grid")
        for key in ("low", "high", "counts"):
            if key not in grid:
                raise ValueError(f"{where}.grid.{key}: missing")
        n = len(params["sigma"])
        counts = grid["counts"]
        if not isinstance(counts, list) or len(counts) != n or not all(
                isinstance(c, int) and not isinstance(c, bool) and c >= 1 for c in counts):
            raise ValueError(f"{where}.grid.counts: expected {n} positive integers, got {counts!r}")
        params["grid"] = {"low": _numbers(grid["low"], f"{where}.grid.low", n),
                          "high": _numbers(grid["high"], f"{where}.grid.high", n), "counts": list(counts)}
    if "kernel" in params:
        params["kernel"] = _choice(params["kernel"], ("gaussian", "wendland", "tapered"), f"{where}.kernel")
    if "system" in params:
        params["system"] = _choice(params["system"], ("dense", "sparse"), f"{where}.system")
    for key in ("gamma", "beta", "epsilon", "epsilon_min", "mu0", "p_e", "kernel_radius"):
        if key in params:
            params[key] = _number(params[key], f"{where}.{key}")
    for key in ("k_theta", "M"):
        if key in params:
            params[key] = _integer(params[key], f"{where}.{key}", 0 if key == "M" else 1)
    if "sparsification" in params:
        params["sparsification"] = _choice(params["sparsification"], ("coherence", "ald", "babel"),
                                           f"{where}.sparsification")
    if "solver" in params:
        params["solver"] = _choice(params["solver"], ("direct", "sherman-morrison"), f"{where}.solver")
    if "A_start" in params:
        params["A_start"] = _choice(params["A_start"], ("beta", "zero"), f"{where}.A_start")
    return params


def _format_value(value: float) -> str:
    return f"{value:.3g}"


def _expand_variants(doc: Mapping[str, Any]) -> List[Variant]:
    raw = doc.get("variants", [])
    if not isinstance(raw, list) or not raw:
        raise ValueError("variants: expected at least one [[variants]] table")
    shared = _check_keys(doc.get("agent", {}), _ALL_PARAMETERS, "agent")
    variants: List[Variant] = []
    for i, entry in enumerate(raw):
        where = f"variants[{i}]"
        if not isinstance(entry, Mapping):
            raise ValueError(f"{where}: expected a table")
        label = entry.get("label")
        if not isinstance(label, str) or not label.strip():
            raise ValueError(f"{where}.label: expected a non-empty string")
        where = f"variants[{label!r}]"
        enabled = entry.get("enabled", True)
        if not isinstance(enabled, bool):
            raise ValueError(f"{where}.enabled: expected true or false, got {enabled!r}")
        agent = _choice(entry.get("agent"), AGENTS, f"{where}.agent")
        for key in entry:
            if key not in _VARIANT_META and key not in _ALL_PARAMETERS:
                raise ValueError(f"{where}.{key}: unknown key {key!r} (known: {', '.join(_VARIANT_META)}, and "
                                 f"the agent's parameters {', '.join(AGENT_PARAMETERS[agent])})")
        params = _variant_params(agent, shared, entry, where)
        if not enabled:
            continue
        if "sweep" in entry:
            parameter, values = _sweep_values(entry["sweep"], f"{where}.sweep")
            if parameter not in AGENT_PARAMETERS[agent]:
                raise ValueError(f"{where}.sweep.parameter: agent {agent!r} has no parameter {parameter!r}")
            shown = "delta0" if parameter == "mu0" and params.get("sparsification") == "ald" else parameter
            for value in values:
                p = dict(params)
                p[parameter] = int(value) if parameter in ("k_theta", "M") else value
                sub = f"{label} {shown}={_format_value(value)}"
                variants.append(Variant(sub, slugify(sub), label, agent, p, parameter, float(value)))
        else:
            variants.append(Variant(label, slugify(label), label, agent, params))
    if not variants:
        raise ValueError("variants: every variant is disabled; enable at least one")
    slugs: Dict[str, str] = {}
    for v in variants:
        if v.slug in slugs:
            raise ValueError(f"variants: labels {slugs[v.slug]!r} and {v.label!r} give the same file name "
                             f"{v.slug!r}; make them differ in letters or digits")
        slugs[v.slug] = v.label
    return variants


def _validate_agent(variant: Variant, state_dim: int) -> None:
    try:
        make_agent(variant, seed=0)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"variants[{variant.label!r}]: {exc}") from None
    sigma = variant.params["sigma"]
    expected = state_dim + 1 if variant.agent == "oklspi" else state_dim
    if len(sigma) != expected:
        raise ValueError(f"variants[{variant.label!r}].sigma: expected {expected} variances for agent "
                         f"{variant.agent!r} on this task, got {len(sigma)}")


def _validate_document(doc: Mapping[str, Any], where: str = "") -> None:
    _check_keys(doc, _TOP_KEYS if not where else tuple(k for k in _TOP_KEYS if k != "full"), where.rstrip(".")
                or "config")
    for key, allowed in (("study", _STUDY_KEYS), ("reference", _REFERENCE_KEYS), ("analysis", _ANALYSIS_KEYS),
                         ("figures", _FIGURE_KEYS), ("agent", _ALL_PARAMETERS)):
        if key in doc:
            _check_keys(doc[key], allowed, f"{where}{key}")
    if "full" in doc:
        _validate_document(doc["full"], "full.")


def resolve(
    name: str,
    config: Optional[Union[PathLike, Mapping[str, Any]]] = None,
    *,
    full: bool = False,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    trials: Optional[int] = None,
    backend: Optional[str] = None,
) -> StudyConfig:
    """The validated configuration of study ``name``.

    Parameters
    ----------
    name : str
        One of :data:`STUDIES`.
    config : path or mapping, optional
        A TOML file (or its parsed content) merged into the preset.
    full : bool
        Apply the ``[full]`` tables (the paper's size).
    runs, seed, trials, backend : optional
        Command-line overrides of ``study.runs``, ``study.seed``, ``study.trials``, ``study.backend``.

    Raises
    ------
    ValueError
        An unknown study, key or value; the message names it.
    """
    study = canonical_name(name)
    preset = load_preset(study)
    _validate_document(preset)
    override: Dict[str, Any] = {}
    if config is not None:
        override = copy.deepcopy(dict(config)) if isinstance(config, Mapping) else read_toml(config)
        _validate_document(override)
        if "name" in override.get("study", {}) and canonical_name(override["study"]["name"]) != study:
            raise ValueError(f"study.name: the config is for study {override['study']['name']!r}, not {study!r}")
    document = merge(preset, override)  # what the manifest records: preset and override, both sizes

    def size(doc: Mapping[str, Any]) -> Dict[str, Any]:
        body = {k: v for k, v in doc.items() if k != "full"}
        return merge(body, doc.get("full", {})) if full else body

    # Precedence: preset, the preset's [full] (with --full), the override, the override's [full]
    # (with --full), and the command line last.
    doc = merge(size(preset), size(override))

    s = dict(doc.get("study", {}))
    cli = {"runs": runs, "seed": seed, "trials": trials, "backend": backend}
    for key, value in cli.items():
        if value is not None:
            s[key] = value
    where = "study" if all(v is None for v in cli.values()) else "study (or its command-line option)"
    task = _choice(s.get("task"), TASKS, f"{where}.task")
    cfg = StudyConfig(
        name=study,
        title=str(s.get("title", study)),
        task=task,
        backend=_choice(s.get("backend", "native"), BACKENDS, "--backend/study.backend"),
        seed=_integer(s.get("seed", 1), "--seed/study.seed", 0),
        runs=_integer(s.get("runs", 1), "--runs/study.runs"),
        trials=_integer(s.get("trials", 1), "--trials/study.trials"),
        steps_per_trial=_integer(s.get("steps_per_trial", 1), "study.steps_per_trial"),
        eval_every=_integer(s.get("eval_every", 1), "study.eval_every"),
        clock=_choice(s.get("clock", "per_trial"), ("per_trial", "total"), "study.clock"),
        variants=_expand_variants(doc),
        reference=_reference(doc.get("reference", {}), task),
        analysis=_analysis(doc.get("analysis", {})),
        figures=_figures(doc.get("figures", {})),
        full=bool(full),
        document=document,
    )
    state_dim = 2
    for variant in cfg.variants:
        _validate_agent(variant, state_dim)
    return cfg


def _reference(table: Mapping[str, Any], task: str) -> Dict[str, Any]:
    t = _check_keys(table, _REFERENCE_KEYS, "reference")
    enabled = t.get("enabled", False)
    if not isinstance(enabled, bool):
        raise ValueError(f"reference.enabled: expected true or false, got {enabled!r}")
    if enabled and task != "pendulum_swingup":
        raise ValueError("reference.enabled: the dynamic-programming reference exists for the pendulum task only")
    grid = t.get("grid", [201, 201])
    if not isinstance(grid, list) or len(grid) != 2 or not all(
            isinstance(n, int) and not isinstance(n, bool) and n >= 3 for n in grid):
        raise ValueError(f"reference.grid: expected two integers >= 3 (angle, velocity points), got {grid!r}")
    torques = t.get("torques", 7)
    if isinstance(torques, list):
        torques = _numbers(torques, "reference.torques")
        if len(torques) < 2:
            raise ValueError("reference.torques: expected at least 2 torques")
    else:
        torques = _integer(torques, "reference.torques", 2)
    gamma = _number(t.get("gamma", 0.99), "reference.gamma")
    if not 0.0 < gamma < 1.0:
        raise ValueError(f"reference.gamma: expected 0 < gamma < 1, got {gamma}")
    tolerance = _number(t.get("tolerance", 1e-6), "reference.tolerance")
    if tolerance <= 0:
        raise ValueError(f"reference.tolerance: expected a positive number, got {tolerance}")
    return {"enabled": enabled, "grid": list(grid), "torques": torques, "gamma": gamma, "tolerance": tolerance,
            "max_iterations": _integer(t.get("max_iterations", 20000), "reference.max_iterations"),
            "horizon": _integer(t.get("horizon", 50), "reference.horizon")}


def _analysis(table: Mapping[str, Any]) -> Dict[str, Any]:
    t = _check_keys(table, _ANALYSIS_KEYS, "analysis")
    out: Dict[str, Any] = {}
    if "leave_one_out" in t:
        if not isinstance(t["leave_one_out"], bool):
            raise ValueError(f"analysis.leave_one_out: expected true or false, got {t['leave_one_out']!r}")
        out["leave_one_out"] = t["leave_one_out"]
    if "p_e" in t:
        p_e = _number(t["p_e"], "analysis.p_e")
        if not 0.0 < p_e <= 1.0:
            raise ValueError(f"analysis.p_e: expected 0 < p_e <= 1, got {p_e}")
        out["p_e"] = p_e
    return out


def _figures(table: Mapping[str, Any]) -> Dict[str, Any]:
    t = _check_keys(table, _FIGURE_KEYS, "figures")
    formats = t.get("formats", ["png", "pdf"])
    if not isinstance(formats, list) or not formats or not all(f in ("png", "pdf", "svg") for f in formats):
        raise ValueError(f"figures.formats: expected a list of 'png', 'pdf', 'svg', got {formats!r}")
    return {"formats": list(formats), "dpi": _integer(t.get("dpi", 150), "figures.dpi", 10),
            "ci": _choice(t.get("ci", "t"), ("t", "normal"), "figures.ci")}
