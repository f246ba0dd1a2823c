"""Pipeline configuration: load, validate (schema, then physics), and derive the runs.

Every error is a :class:`ConfigError` whose message is ONE line naming the key path and the allowed
range, e.g. ``config error: figures.fig03.panels.a.beta = 0.5: must be >= 1``. Validation happens
before any solve (the Snakefile validates while it is parsed).

Runs
----
One run per panel, or per curve when a panel has ``curves`` (fig06). Names: ``<fig><panel>`` or
``<fig><panel>_<curve>``. A deflation or peel run ``R`` needs the adhesive inflation state it starts
from: a parent run ``R_inflation`` (adhesive inflation to ``p_start`` / ``p_inflate``).
"""
from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path
from typing import Iterable, Mapping

from .types import RENAMED_SETTINGS, Settings, renamed

#: the repository's schema (the Snakefile passes its own path explicitly)
SCHEMA_PATH = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"

PHYSICS_KEYS = ("alpha", "beta", "k", "l", "contact")
STAGES = ("inflation", "deflation", "peel")


class ConfigError(ValueError):
    """A configuration value is invalid; ``str(err)`` is one line naming the key and the range."""


# ----------------------------------------------------------------------------------------------
# loading and validation


# jsonschema and yaml are imported where used: a solve job imports this module for
# settings_of only


def _safe_load(fh):
    """``yaml.safe_load`` with libyaml's parser where installed (the same constructor, so the
    same objects; the schema's parse costs every Snakefile parse ~0.1 s in pure Python)."""
    import yaml

    return yaml.load(fh, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def load_schema(path: str | Path | None = None) -> dict:
    with open(path or SCHEMA_PATH) as fh:
        return _safe_load(fh)


def load(path: str | Path, schema: str | Path | dict | None = None) -> dict:
    """Read a YAML config file and :func:`validate` it."""
    import yaml

    try:
        with open(path) as fh:
            cfg = _safe_load(fh)
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"config error: cannot read {path}: {' '.join(str(exc).split())}") from None
    return validate(cfg if cfg is not None else {}, schema)


def validate(config: Mapping, schema: str | Path | dict | None = None) -> dict:
    """Validate ``config`` against the schema and the physics rules; return it with defaults set.

    Raises :class:`ConfigError` (one line) on the first problem found.
    """
    if not isinstance(schema, dict):
        schema = load_schema(schema)
    cfg = copy.deepcopy(dict(config))
    solver = cfg.get("solver")
    for old in RENAMED_SETTINGS:
        if isinstance(solver, Mapping) and old in solver:
            raise ConfigError(f"config error: solver.{old}: renamed to "
                              f"{renamed(old, 'solver.')}")
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(cfg), key=lambda e: (list(map(str, e.absolute_path)),
                                                                 str(e.validator)))
    if errors:
        raise ConfigError(_format(_deepest(errors[0])))
    _fill_defaults(cfg, schema, schema)
    _check_physics(cfg)
    return canonical(cfg)


def canonical(obj):
    """``obj`` with every mapping's keys in sorted order, recursively.

    Snakemake compares ``params`` by their representation; sorting makes a config that differs
    only in key order (e.g. a copy written by ``yaml.safe_dump``) plan no rerun.
    """
    if isinstance(obj, Mapping):
        return {k: canonical(obj[k]) for k in sorted(obj)}
    if isinstance(obj, (list, tuple)):
        return [canonical(v) for v in obj]
    return obj


def _deepest(err):
    """Descend into ``anyOf``/``$ref`` contexts to the most specific error."""
    while err.context:
        err = sorted(err.context, key=lambda e: -len(e.absolute_path))[0]
    return err


def _keypath(parts: Iterable) -> str:
    return ".".join(str(p) for p in parts) or "(top level)"


_BOUNDS = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}


def _format(err) -> str:
    path = _keypath(err.absolute_path)
    v, kind, val = err.validator_value, err.validator, err.instance
    shown = _show(val)
    if kind in _BOUNDS:
        return f"config error: {path} = {shown}: must be {_BOUNDS[kind]} {_show(v)}"
    if kind == "enum":
        return f"config error: {path} = {shown}: must be one of {', '.join(map(str, v))}"
    if kind == "type":
        return f"config error: {path} = {shown}: must be of type {v}"
    if kind == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        extra = sorted(set(val) - set(allowed))
        return (f"config error: {_keypath([*err.absolute_path, extra[0]])}: unknown key "
                f"(allowed: {', '.join(allowed)})")
    if kind == "required":
        missing = [r for r in v if r not in val]
        return f"config error: {_keypath([*err.absolute_path, missing[0]])}: required key is missing"
    if kind == "propertyNames":
        return f"config error: {path}: key {err.instance!r} is not a valid name ({err.message})"
    if kind == "pattern":
        return f"config error: {path} = {shown}: must match {v}"
    if kind in ("minItems", "maxItems", "minProperties"):
        return f"config error: {path}: {kind} {v} ({' '.join(err.message.split())})"
    return f"config error: {path}: {' '.join(err.message.split())}"


def _show(v) -> str:
    s = repr(v) if isinstance(v, str) else str(v)
    return s if len(s) <= 60 else s[:57] + "..."


def _resolve(schema: dict, root: dict) -> dict:
    while "$ref" in schema:
        ref = schema["$ref"]
        node = root
        for part in ref.lstrip("#/").split("/"):
            node = node[part]
        schema = node
    return schema


def _fill_defaults(inst, schema: dict, root: dict) -> None:
    """Set the schema's ``default`` values for missing keys (recursively)."""
    schema = _resolve(schema, root)
    if isinstance(inst, dict):
        props = schema.get("properties", {})
        for key, sub in props.items():
            sub = _resolve(sub, root)
            if key not in inst and "default" in sub:
                inst[key] = copy.deepcopy(sub["default"])
        for key, val in inst.items():
            if key in props:
                _fill_defaults(val, props[key], root)
            elif isinstance(schema.get("additionalProperties"), dict):
                _fill_defaults(val, schema["additionalProperties"], root)
    elif isinstance(inst, list) and isinstance(schema.get("items"), dict):
        for val in inst:
            _fill_defaults(val, schema["items"], root)


def key_error(path, msg, value=None) -> ConfigError:
    """The one-line error for the key at ``path`` (a list of keys), e.g.
    ``config error: figures.fig03.panels.a.beta = 0.5: must be >= 1`` (also used by studies)."""
    shown = "" if value is None else f" = {_show(value)}"
    return ConfigError(f"config error: {_keypath(path)}{shown}: {msg}")


def _check_physics(cfg: dict) -> None:
    """Cross-key checks the schema cannot express (ranges that depend on other keys)."""
    figures = cfg["figures"]
    for i, t in enumerate(cfg.get("targets", [])):
        if t not in figures:
            raise key_error(["targets", i], f"no such figure (defined: {', '.join(sorted(figures))})", t)
    for fig, entry in figures.items():
        for pan, panel in entry["panels"].items():
            base = ["figures", fig, "panels", pan]
            stage, pressures = panel["stage"], panel["pressures"]
            for key, allowed in (("p_end", "inflation"), ("p_start", "deflation"),
                                 ("p_inflate", "peel")):
                if key in panel and stage != allowed:
                    raise key_error(base + [key], f"only allowed with stage {allowed} "
                                             f"(stage is {stage})", panel[key])
            if stage == "inflation":
                if not pressures and "p_end" not in panel:
                    raise key_error(base + ["pressures"], "must list at least one pressure > 0 "
                                                     "(or set p_end)", pressures)
                if "p_end" in panel and pressures and max(pressures) > panel["p_end"]:
                    j = pressures.index(max(pressures))
                    raise key_error(base + ["pressures", j], f"must be <= p_end = {panel['p_end']}",
                               pressures[j])
                if max(pressures, default=panel.get("p_end", 0.0)) <= 0.0:
                    raise key_error(base + ["pressures"], "the path needs a pressure > 0", pressures)
            else:
                key = "p_start" if stage == "deflation" else "p_inflate"
                if key not in panel:
                    raise key_error(base + [key], f"required with stage {stage} (pressure of the "
                                             f"adhesive inflation state to start from, > 0)")
                if not pressures:
                    raise key_error(base + ["pressures"], "must list at least one pressure", pressures)
                for j, p in enumerate(pressures):
                    if p > panel[key]:
                        raise key_error(base + ["pressures", j], f"must be <= {key} = {panel[key]} "
                                                            f"({stage} lowers the pressure)", p)
            curves = panel.get("curves") or [None]
            names = [c["name"] for c in curves if c is not None]
            if len(set(names)) != len(names):
                dup = next(n for n in names if names.count(n) > 1)
                raise key_error(base + ["curves"], "curve names must be unique", dup)
            for j, curve in enumerate(curves):
                eff = _effective(cfg, panel, curve)
                where = base if curve is None else base + ["curves", j]
                for key in ("alpha", "beta", "contact"):
                    if key not in eff:
                        raise key_error(where + [key], "required (set it on the panel"
                                                  + ("" if curve is None else " or the curve")
                                                  + ")")
                if stage in ("deflation", "peel") and eff["contact"] != "adhesive":
                    raise key_error(where + ["contact"], f"must be adhesive with stage {stage}",
                               eff["contact"])
                for key in ("alpha", "beta", "l"):  # k: .inf is the rigid substrate (rigid.py)
                    if not math.isfinite(float(eff[key])):
                        raise key_error(where + [key], "must be finite", eff[key])
                if math.isnan(float(eff.get("k", 0.0))):
                    raise key_error(where + ["k"], "must be a number >= 0 (.inf: rigid)", eff["k"])


def _effective(cfg: Mapping, panel: Mapping, curve: Mapping | None = None) -> dict:
    """Physical parameters of one run: defaults < panel < curve."""
    eff = {k: v for k, v in cfg.get("defaults", {}).items()}
    eff.update({k: panel[k] for k in PHYSICS_KEYS if k in panel})
    if curve is not None:
        eff.update({k: curve[k] for k in PHYSICS_KEYS if k in curve})
    return eff


# ----------------------------------------------------------------------------------------------
# runs


def run_name(fig: str, panel: str, curve: str | None = None) -> str:
    return f"{fig}{panel}" + (f"_{curve}" if curve else "")


def _case(eff: Mapping, name: str) -> dict:
    return {"alpha": float(eff["alpha"]), "beta": float(eff["beta"]), "k": float(eff["k"]),
            "l": float(eff["l"]), "contact": str(eff["contact"]), "name": name}


def figure_runs(config: Mapping, fig: str) -> dict[str, dict]:
    """Runs of one figure: name -> run spec (see :func:`runs_for`)."""
    entry = config["figures"][fig]
    runs: dict[str, dict] = {}
    for pan, panel in entry["panels"].items():
        for curve in panel.get("curves") or [None]:
            name = run_name(fig, pan, None if curve is None else curve["name"])
            eff = _effective(config, panel, curve)
            stage = panel["stage"]
            pressures = [float(p) for p in panel["pressures"]]
            spec = {"case": _case(eff, name), "stage": stage, "pressures": pressures,
                    "p_end": None, "parent": None}
            if stage == "inflation":
                spec["p_end"] = float(panel["p_end"]) if "p_end" in panel else None
            else:
                p0 = float(panel["p_start"] if stage == "deflation" else panel["p_inflate"])
                parent = f"{name}_inflation"
                runs[parent] = {"case": _case({**eff, "contact": "adhesive"}, parent),
                                "stage": "inflation", "pressures": [p0], "p_end": None,
                                "parent": None}
                spec["parent"] = parent
                if stage == "deflation":
                    spec["p_start"] = p0
                    if "peel_dx" in panel:
                        spec["peel_dx"] = float(panel["peel_dx"])
                else:
                    spec["p_inflate"] = p0
                    spec["n_extent"] = int(panel["n_extent"])
            runs[name] = spec
    return runs


def runs_for(config: Mapping, targets: Iterable[str] | None = None) -> dict[str, dict]:
    """The runs the figures ``targets`` (default: ``config['targets']``) need.

    Returns ``name -> {case: {alpha, beta, k, l, contact, name}, stage, pressures, p_end, parent,
    [p_start], [p_inflate, n_extent]}`` with parents listed before their children.
    """
    targets = list(config.get("targets", config["figures"]) if targets is None else targets)
    runs: dict[str, dict] = {}
    for fig in targets:
        if fig not in config["figures"]:
            raise ConfigError(f"config error: targets: no such figure {fig!r} "
                              f"(defined: {', '.join(sorted(config['figures']))})")
        runs.update(figure_runs(config, fig))
    return runs


def stage_runs(config: Mapping, fig: str, stage: str) -> dict[str, dict]:
    """The runs of figure ``fig`` at one ``stage`` (the workflow's solve job of ``fig`` computes
    every stage of :func:`figure_runs`, in the order of ``STAGES``)."""
    return {n: r for n, r in figure_runs(config, fig).items() if r["stage"] == stage}


def kernel_parts(config: Mapping, fig: str) -> list[str]:
    """The numba kernel parts (membrane_contact.warmup) the runs of figure ``fig`` use."""
    adhesive = any(r["case"]["contact"] == "adhesive" for r in figure_runs(config, fig).values())
    return ["free", "adhesive"] if adhesive else ["free"]


def figure_spec(config: Mapping, fig: str) -> dict:
    """The figure entry with every panel (and curve) resolved: effective physics and run name.

    This is what the plotting functions receive as ``spec``.
    """
    entry = copy.deepcopy(dict(config["figures"][fig]))
    entry["name"] = fig
    for pan, panel in entry["panels"].items():
        if panel.get("curves"):
            for curve in panel["curves"]:
                curve.update(_effective(config, panel, curve))
                curve["run"] = run_name(fig, pan, curve["name"])
        else:
            panel.update(_effective(config, panel))
            panel["run"] = run_name(fig, pan)
    return entry


# ----------------------------------------------------------------------------------------------
# objects of the numerics code


def settings_of(solver: Mapping):
    """:class:`membrane_contact.types.Settings` from ``config['solver']``; keys it does not
    accept are ignored here (they stay in the rule's params)."""
    names = {f.name for f in dataclasses.fields(Settings)}
    return Settings(**{k: v for k, v in solver.items() if k in names})
