"""Render generated/: the C of every model, the Jinja2 wrappers, and the manifest.

``render()`` returns {relative path: text} and writes nothing; ``zmpkit regenerate``
(:mod:`.regenerate`) decides what to do with it. Templates receive plain data (names,
sizes, counts), never modules, and hold no logic beyond loops.
"""
from __future__ import annotations

import hashlib
import json
import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import casadi as ca
import jinja2
import sympy as sp

from .. import geometries, models
from ..geometry import missing_parts
from . import layouts
from .functions import all_specs
from . import typed
from .compact import compact_function, operation_counts, translate_outputs, used_inputs
from .to_casadi import Translator

TEMPLATES = Path(__file__).parent / "templates"
TEMPLATE_DIR = "derive/codegen/templates"


def casadi_function(spec, form=None):
    """A CasADi Function with named inputs and outputs from a :class:`Spec` (from its compact
    ``form`` when given, see compact.py)."""
    symbols = {}
    sx_inputs = []
    for port in spec.inputs:
        sx = ca.SX.sym(port.name, port.size)
        sx_inputs.append(sx)
        for i, s in enumerate(port.symbols):
            symbols[s] = sx[i]
    translate = Translator(symbols)
    sx_outputs = translate_outputs(translate, spec.outputs, form)  # from the compact form (compact.py)
    return ca.Function(spec.name, sx_inputs, sx_outputs, [p.name for p in spec.inputs],
                       [p.name for p in spec.outputs])


def template_environment():
    """The jinja2 environment of the templates: a name the context does not hold is an error (not
    an empty string), block tags leave no blank lines, and a template's trailing newline is kept."""
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), undefined=jinja2.StrictUndefined,
                              trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)


def _port_data(ports):
    return [{"name": p.name, "size": p.size} for p in ports]


def render_model(spec):
    """The C sources of one model ({NAME.c: text, NAME.h: text}) and its manifest entry."""
    # each function compacted once: its CasADi function (what the manifest counts and the inputs its
    # outputs use) and its typed C are written from the same form
    forms = {f.name: compact_function([e for port in f.outputs for e in port.symbols]) for f in spec.functions}
    functions = [casadi_function(f, forms[f.name]) for f in spec.functions]
    entry = {
        "section": spec.section,
        "header": f"{spec.name}.h",
        "coordinates": [{"name": n, "unit": u, "limits": list(lim) if lim else None, "note": note, "force": f}
                        for n, u, lim, note, f in spec.coordinates],
        "parameters": [{"name": n, "unit": u, "value": v, "note": note, "bound": bound}
                       for n, u, v, note, bound in spec.parameters],
        "functions": [
            {"name": f.name[len(spec.name) + 1:], "symbol": f.name, "doc": f.doc, "equations": f.equations,
             "inputs": [dict(port, used=used) for port, used in zip(_port_data(f.inputs), used_inputs(casadi_fn))],
             "outputs": _port_data(f.outputs), **operation_counts(casadi_fn), "derivation": f.digest}
            for f, casadi_fn in zip(spec.functions, functions)
        ],
        "gait": spec.gait,
        "mjcf": spec.mjcf,
        "rollout": layouts.model_layout(spec.rollout, len(spec.coordinates), len(spec.parameters)),
    }
    return typed.render(spec, entry, template_environment(), forms, TEMPLATE_DIR), entry


def _rollout_context(name, entry):
    """What the rollout templates need of one model: its layout, its coordinates' ranges, its
    functions' output sizes, its default parameters and options, and the record as a CSV header."""
    layout = entry["rollout"]
    values = default_options(layout["kind"], entry)
    packed = [v for o in layout["options"] for v in values.get(o["name"], [0.0] * o["size"])]
    header = [c["name"] if c["size"] == 1 else f"{c['name']}[{i}]" for c in layout["record"] for i in range(c["size"])]
    return {"name": name, "kind": layout["kind"], "n": len(entry["coordinates"]), "n_p": len(entry["parameters"]),
            "options": layout["options"], "n_opt": layout["n_opt"], "record": layout["record"],
            "width": layout["width"], "limits": [_c_limits(c["limits"]) for c in entry["coordinates"]],
            "outputs": {f["name"]: [o["size"] for o in f["outputs"]] for f in entry["functions"]},
            "p_default": [repr(float(x["value"])) for x in entry["parameters"]],
            "references": _references(layout["kind"], layout), "n_state": layout["n_state"],
            "opt_default": [_c_real(v) for v in packed], "csv_header": ",".join(header),
            "has_defaults": not any(math.isnan(v) for vs in values.values() for v in vs),
            "ops": [(f["symbol"], f["operations"]) for f in entry["functions"]],
            "controller": _controller_context(layout),
            # the kinds that end a walk singular have the trunk chain's regularity to bind
            "regularity": any(o["name"] == "singular_min" for o in layout["options"]),
            # a model with a swing chain (its functions say) has NAME_place, Newton over its two chains
            "chains": any(f["name"] == "swing_chain" for f in entry["functions"]),
            # a model exported to MuJoCo (its joint map) has NAME_joint_state, Newton over the joint map
            "joint_map": any(f["name"] == "joint_map" for f in entry["functions"])}


def _controller_context(layout):
    """A model's controller step for the templates: its ports, begin arguments and memory (offset, size,
    doc)."""
    declared = layouts.KINDS[layout["kind"]]["controller"]
    step = layout["controller"]
    return {**{key: [{**c, "doc": next(d.doc for d in declared[key] if d.name == c["name"])} for c in step[key]]
               for key in ("inputs", "outputs", "begin", "memory")},
            "n_memory": step["n_memory"]}


_NO_DEFAULT = float("nan")


def default_options(kind, entry):
    """{option: [values]} of every option of a rollout kind that the user may give (the computed ones
    and parameter overrides aside) whose default is a value: the option's own or the model's gait's; a
    choice as its index; NaN for an option of the gait where the model declares none (it must be
    given). Those that default to another option's value times a factor are not here: NAME_resolve
    (rollout_helpers.c.jinja) computes them, in C, for NAME_defaults and for the runtime (through the
    binding), the one place that rule lives."""
    user = [o for o in layouts.KINDS[kind]["options"]
            if not o.computed and o.kind != "params" and not isinstance(o.default, tuple)]
    from_gait = layouts.gait_options(kind)
    values = {}
    for o in user:
        value = entry["gait"].get(o.name, _NO_DEFAULT) if o.name in from_gait else o.default
        value = o.choices.index(value) if o.choices and value is not _NO_DEFAULT else value
        size = layouts.resolve_size(o.size, len(entry["coordinates"]), len(entry["parameters"]))
        values[o.name] = [float(v) for v in (value if isinstance(value, (list, tuple)) else [value] * size)]
    return values


def _references(kind, layout):
    """The packed options that default to another's value times a factor, as NAME_resolve computes
    them: (option, the option it refers to, the factor as a C literal)."""
    packed = {o["name"] for o in layout["options"]}
    return [(o.name, o.default[0], repr(float(o.default[1]))) for o in layouts.KINDS[kind]["options"]
            if isinstance(o.default, tuple) and o.name in packed]


def render_shared(models):
    """The manifest and the Jinja2-rendered wrappers, from the manifest entries of all models."""
    manifest = {"_generated_by": "zmpkit regenerate (derive/codegen/generate.py); DO NOT EDIT",
                "versions": {"sympy": sp.__version__, "casadi": ca.__version__},
                **layouts.manifest_tables(),
                "models": {name: models[name] for name in sorted(models)}}
    manifest_text = _json(manifest)
    functions = [f for name in sorted(models) for f in models[name]["functions"]]
    context = {
        "functions": [{"name": f["symbol"], "inputs": f["inputs"], "outputs": f["outputs"]} for f in functions],
        "ops": [(f["symbol"], f["operations"]) for f in functions],
        "digest": manifest_digest(manifest_text),
        "headers": [models[name]["header"] for name in sorted(models)],
        "max_ports": max(max(len(f["inputs"]), len(f["outputs"])) for f in functions),
        "rollouts": [_rollout_context(name, models[name]) for name in sorted(models) if models[name]["rollout"]],
        # the most ports (inputs, outputs or begin arguments) of any controller step, at least 1 (C arrays)
        "step_ports": max([1] + [len(m["rollout"]["controller"][key]) for m in models.values() if m["rollout"]
                                 for key in ("inputs", "outputs", "begin")]),
        "events": manifest["events"],
        "kind_constants": [(kind, [(k, repr(v)) for k, v in sorted(layout["constants"].items())])
                           for kind, layout in sorted(layouts.KINDS.items())],
    }
    env = template_environment()
    files = {"manifest.json": manifest_text}
    for out, template in WRAPPERS:
        files[out] = env.get_template(template).render(template=f"{TEMPLATE_DIR}/{template}", **context)
    for m in context["rollouts"]:  # one model's rollout, compiled with its NAME.c alone
        for out, template in ROLLOUT:
            files[out.format(m["name"])] = env.get_template(template).render(
                template=f"{TEMPLATE_DIR}/{template}", m=m, events=context["events"],
                kind_constants=context["kind_constants"], max_samples=manifest["max_samples"])
    return files


WRAPPERS = (("zmpkit_batch.h", "batch.h.jinja"), ("zmpkit_rollout.h", "rollouts.h.jinja"),
            ("zmpkit_module.c", "module.c.jinja"))
ROLLOUT = (("{}_rollout.h", "rollout.h.jinja"), ("{}_rollout.c", "rollout.c.jinja"))


def _c_real(value):
    """A default as a C literal: NaN (an option with no default) is C99's NAN."""
    return "NAN" if math.isnan(value) else repr(value)


def _c_limits(limits):
    """A coordinate's range as C literals; unbounded is +-HUGE_VAL."""
    lo, hi = limits if limits else (None, None)
    return ("-HUGE_VAL" if lo is None else repr(float(lo)), "HUGE_VAL" if hi is None else repr(float(hi)))


def manifest_digest(text):
    """sha256 of a generated text, 16 hex digits."""
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _json(manifest):
    return json.dumps(manifest, indent=1, sort_keys=True) + "\n"


def seal_manifest(files):
    """``files`` with manifest.json, rendered last, recording the digest of every other file.

    setup.py refuses to compile a generated/ that disagrees with these digests and compiles the
    manifest's own digest into the binaries, so the runtime, comparing that with the manifest it
    reads, sees any change to generated/ (a template's output included) that was not rebuilt."""
    manifest = json.loads(files["manifest.json"])
    manifest["sources"] = {name: manifest_digest(text) for name, text in sorted(files.items()) if name != "manifest.json"}
    return {**files, "manifest.json": _json(manifest)}


def render(names=None, previous=None, progress=print):
    """{path relative to generated/: text}. ``names`` limits which models are rederived;
    the others' manifest entries come from ``previous`` (the current manifest)."""
    files = {}
    entries = dict((previous or {}).get("models", {}))
    for name, (sources, entries[name], count, seconds) in render_models(list(names or models())):
        files.update(sources)
        if progress:
            progress(f"  {name:12s} {count} functions derived and generated  {seconds:5.2f} s")
            declaration = geometries()[name]
            kind = declaration.derive().rollout  # the system's kind of rollout: a constructor, no derivation
            for part, cost in missing_parts(declaration, layouts.gait_options(kind) if kind else ()):
                progress(f"    {name}: no {part}: {cost}")
    files.update(render_shared(entries))
    return seal_manifest(files)


def render_timed(name):
    """(sources, manifest entry, number of functions, seconds) of one model, derived here."""
    start = time.perf_counter()
    spec = next(all_specs([name]))
    sources, entry = render_model(spec)
    return sources, entry, len(spec.functions), time.perf_counter() - start


def render_models(names):
    """(name, :func:`render_timed` of it) for each of ``names``, in order. With more than one core the
    models are rendered in forked worker processes (the same code, modules and PYTHONHASHSEED; every
    result is in a canonical form, so it does not depend on what else a process derived), those with
    the most coordinates first. A model whose worker fails is rendered again in this process, so
    that its error is raised here, with its traceback."""
    jobs = min(len(names), os.cpu_count() or 1)
    if jobs < 2 or "fork" not in multiprocessing.get_all_start_methods():
        for name in names:
            yield name, render_timed(name)
        return
    declared = geometries()  # a declaration's error is raised here, before any worker starts
    order = sorted(names, key=lambda n: -len(getattr(declared.get(n), "coordinates", ())))
    pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("fork"))
    try:
        futures = {name: pool.submit(render_timed, name) for name in order}
        for name in names:
            try:
                result = futures[name].result()
            except Exception:  # noqa: BLE001 - rendered again here, where its error keeps its traceback
                result = render_timed(name)
            yield name, result
    finally:
        pool.shutdown(cancel_futures=True)
