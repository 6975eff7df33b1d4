"""A model's C, NAME.c and NAME.h: for every function, in manifest order, one body, a pure
kernel; ``int NAME_FN_eval(const zk_real *in..., zk_real *out...)`` that checks its inputs and
outputs; the batch loop the CPython binding calls; and CasADi's calling convention
(``NAME_FN(arg, res, iw, w, mem)``, for ``casadi.external``), a shim over NAME_FN_eval.
No allocation, no globals, reentrant; ``zk_real`` is float or double at compile time.

The templates (model.c.jinja, model.h.jinja) get plain data from :func:`context`: port names,
sizes and the symbols (with units, where the manifest has them) they carry, the operation
counts the manifest records, and the C statements of :mod:`.c_emit`."""
from __future__ import annotations

from .c_emit import function_body

COUNTS = ("operations", "arithmetic", "trig", "trig_calls")  # of compact.operation_counts, in the manifest


def _units(entry):
    """{symbol name: unit} of the coordinates and parameters in a manifest entry."""
    return {c["name"]: c["unit"] for c in entry["coordinates"] + entry["parameters"] if c.get("unit")}


def context(spec, entry, forms=None):
    """Template data of one model: its specs, with their manifest entries (``used``); ``forms``
    {function name: compact form} when computed already (else each is compacted here). ``angles``:
    the indices of the coordinates in rad, whose sin and cos NAME_state_trig tabulates (sc[i] and
    sc[n + i]); a function's ``state`` is its input port holding the coordinates (None if none),
    whose angles NAME_FN_eval_at reads from that table."""
    units = _units(entry)
    names = [c[0] for c in spec.coordinates]
    n = len(names)
    angles = [i for i, c in enumerate(spec.coordinates) if c[1] == "rad"]
    functions = []
    for fn, manifest_fn in zip(spec.functions, entry["functions"]):
        state = next((p for p in fn.inputs if [s.name for s in p.symbols] == names), None)
        at = {state.symbols[i]: (i, n + i) for i in angles} if state else None
        inputs = [{"name": p.name, "size": p.size, "used": m["used"],
                   "symbols": [{"name": s.name, "unit": units.get(s.name)} for s in p.symbols]}
                  for p, m in zip(fn.inputs, manifest_fn["inputs"])]
        outputs = [{"name": p.name, "size": p.size} for p in fn.outputs]
        functions.append({"name": fn.name, "doc": fn.doc, "equations": fn.equations,
                          "inputs": inputs, "outputs": outputs, "state": state.name if state else None,
                          "counts": {k: manifest_fn[k] for k in COUNTS},
                          **function_body(fn, (forms or {}).get(fn.name), at)})
    return {"model": spec.name, "functions": functions, "n": n, "angles": angles}


TEMPLATES = {"c": "model.c.jinja", "h": "model.h.jinja"}


def render(spec, entry, env, forms, template_dir):
    """{NAME.c: text, NAME.h: text}, each opening with the banner of its template and of the
    functions' operation counts."""
    data = context(spec, entry, forms)
    ops = [(f["symbol"], f["operations"]) for f in entry["functions"]]
    return {f"{spec.name}.{ext}": env.get_template(name).render(template=f"{template_dir}/{name}", ops=ops, **data)
            for ext, name in TEMPLATES.items()}
