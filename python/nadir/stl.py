"""Signal Temporal Logic on recorded signals: ``nadir stl`` from numpy (docs/stl.md, docs/python.md).

    import numpy as np, nadir
    f = np.array([50, 49.7, 49.4, 49.6, 49.9])
    r = nadir.stl.robustness("always[0s,2s](f >= 49.2) and eventually[1s,2s](f >= 49.8)",
                             signals={"f": f}, dt=0.5)
    r.rho0, r.satisfied                      # 0.1, True
    nadir.stl.robustness("uk", signals={"f": f_trace, "rocof": rocof_trace, "zmax": z_trace},
                         dt=0.005).subformulas  # {'rocof': …, 'nadir': …, …}
"""

import os

import numpy as np

from . import _nadir

Robustness = _nadir.Robustness


def presets():
    """The built-in grid-code presets: [{name, description, nominal_frequency_hz, horizon_s,
    source}, …], as ``nadir stl --list --json`` lists them (the first is the default)."""
    return _nadir._presets()["presets"]


def robustness(spec_or_formula=None, signals=None, *, dt=None, formula=None, spec=None,
               params=None, end="strict", round_bounds=False, every_sample=False, name=None):
    """The robustness ρ of signals against a formula or a spec: ``nadir stl``.

    ``spec_or_formula``: a preset name ('uk', …) or an existing spec file is a spec, anything
    else a formula (or say which with ``formula=`` / ``spec=``). ``signals``: a mapping
    {name: 1-D array} of equally long signals (a pandas DataFrame works); a ``t`` entry is the
    time column (s), not a signal, and gives Δt when ``dt`` is not given (else 1 s per sample).
    ``params``: parameter overrides {name: value} (durations in s); ``end``: 'strict' (a signal
    shorter than the horizon is an error) or 'truncate' (windows clipped at the end);
    ``round_bounds``: round window bounds that are not whole samples; ``every_sample``: also ρ
    at every sample (``rho``). ``name`` names the signals in messages (default "<signals>").

    Returns a :class:`nadir.stl.Robustness`: ``rho0``, ``satisfied``, ``subformulas``
    {name: ρ at sample 0}, ``rho``, ``dt``, ``horizon``, ``json()`` (= ``nadir stl --json``),
    ``text()``. The signals are copied once into the evaluator's row-major table. Raises
    :class:`nadir.InputError` with the command line's messages (a caret under the offending
    token for a formula that does not parse).
    """
    if spec_or_formula is not None:
        if formula is not None or spec is not None:
            raise _nadir.InputError("give the formula or spec once: positionally, or as formula= or spec=")
        text = os.fspath(spec_or_formula)
        if _nadir._is_preset(text) or os.path.isfile(text):
            spec = text
        else:
            formula = text
    if (formula is None) == (spec is None):
        raise _nadir.InputError("give exactly one of a formula or a spec")
    if signals is None:
        raise _nadir.InputError("signals: a mapping {name: 1-D array} is required")
    names, columns, t = [], [], None
    for key, value in signals.items():
        column = np.ascontiguousarray(value, dtype=np.float64)
        if column.ndim != 1:
            raise _nadir.InputError(
                f"signal '{key}' has shape {column.shape}: every signal is one value per sample (1-D)")
        if key == "t":
            t = column
        else:
            names.append(str(key))
            columns.append(column)
    if not names:
        raise _nadir.InputError("signals: no signal given (only a t column)")
    return _nadir._robustness(formula or "", spec or "", names, columns, t,
                              0.0 if dt is None else float(dt), str(end), params,
                              bool(round_bounds), bool(every_sample),
                              "<signals>" if name is None else str(name))


__all__ = ["Robustness", "presets", "robustness"]
