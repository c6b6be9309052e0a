"""nadir: how large a disturbance can this power system take while its frequency still meets the
grid code?

The Python interface of the nadir engine (docs/python.md). The same engine, the same numbers and
the same JSON records as the ``nadir`` command line::

    import nadir
    case = nadir.Case.load("ieee9", settings={"inertia_scale": 0.5})
    r = nadir.bisect(case, spec="uk", scenarios=1000)
    print(r.mu_star, r.critical_scenario, r.binding["subformula"], r.risk["eps_nonconvex"])

Functions: :func:`simulate`, :func:`bisect`, :func:`risk`, :func:`stl.robustness`,
:func:`stl.presets`. Classes: :class:`Case`, :class:`Model` and the results :class:`Simulation`,
:class:`BisectResult`, :class:`Risk`, :class:`stl.Robustness`. Bad input raises
:class:`InputError` (a ``ValueError``) with the command line's message; remarks about the input
are :class:`NadirWarning` warnings.
"""

from ._nadir import (  # noqa: F401  (the public names of the package)
    BisectResult,
    Case,
    InputError,
    Model,
    NadirWarning,
    Risk,
    Simulation,
    __version__,
    risk,
    version_string,
)
from ._api import bisect, simulate  # noqa: F401
from . import stl  # noqa: F401

__all__ = [
    "BisectResult",
    "Case",
    "InputError",
    "Model",
    "NadirWarning",
    "Risk",
    "Simulation",
    "__version__",
    "bisect",
    "risk",
    "simulate",
    "stl",
    "version_string",
]
