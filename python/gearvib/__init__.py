"""gearvib: vibration of multi-mesh counter-shaft gear transmissions, from Python.

The lumped model of Lim & Li and, when gearvib was built with it, the 3-D FE model and the
comparison of the two, with the same options as the gearvib program::

    import gearvib
    scene = gearvib.read_scene("scenes/n3_trihelical.toml")
    modes = gearvib.modes(scene)
    modes.frequencies_hz[5]            # numpy view, no copy
    run = gearvib.compare(gearvib.read_scene("scenes/n1_spur_pair.toml"))
    assert run.passed, run.summary

Bad input raises gearvib.InputError (a ValueError) whose text is the line the program prints
after "gearvib: error: "; a failed solve raises gearvib.SolveError (a RuntimeError); an
inaccurate one warns (RuntimeWarning). Importing gearvib loads the lumped model only: deal.II and
Gmsh load on the first call of fem() or compare().
"""
import json as _json
import os as _os

# One BLAS thread unless the user says otherwise, as the gearvib program runs the FE model
# (CHOLMOD's small supernodal kernels ran faster so on 2 cores; docs/benchmarks.md). OpenBLAS
# reads it when it loads, so it counts only if numpy was not imported before gearvib.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import difflib as _difflib  # noqa: E402
import functools as _functools  # noqa: E402
import inspect as _inspect  # noqa: E402

try:
    import numpy as _numpy  # noqa: F401,E402  (the results are numpy arrays: without it nothing works)
    from ._lumped import (InputError, Modes, Response, Scene, SolveError, Sweep,  # noqa: E402
                          modes, parse_scene, read_scene, response, scene_template, sweep)
except ImportError as _error:  # another interpreter than the one it was built for, or its numpy missing
    import sys as _sys
    from . import _build
    raise ImportError("gearvib's compiled module does not load in %s (Python %s): %s. It was built for %s "
                      "(Python %s) and its numpy: run that interpreter (e.g. %s -c 'import gearvib'), or rebuild "
                      "with -DPython3_EXECUTABLE=%s" % (
                          _sys.executable, _sys.version.split()[0], _error, _build.python_executable,
                          _build.python_version, _build.python_executable, _sys.executable)) from _error


def _parameter_names(function):
    """The parameter names of a Python function, or of a compiled one from the signature line
    pybind11 writes first in its docstring."""
    try:
        return [p for p in _inspect.signature(function).parameters]
    except (TypeError, ValueError):
        pass
    line = (function.__doc__ or "").split("\n", 1)[0]
    inside = line[line.find("(") + 1:line.rfind(")")]
    names, depth, part = [], 0, ""
    for ch in inside + ",":
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            name = part.split(":")[0].split("=")[0].strip()
            if name and not name.startswith("*"):
                names.append(name)
            part = ""
        else:
            part += ch
    return names


def _keywords_checked(function):
    """`function` with a misspelt keyword refused as an InputError that names the nearest one
    (instead of Python's TypeError, or pybind11's list of every overload)."""
    names = _parameter_names(function)

    @_functools.wraps(function)
    def call(*args, **kwargs):
        for key in kwargs:
            if key not in names:
                near = _difflib.get_close_matches(key, names, n=1)
                raise InputError("%s(): unknown keyword '%s'%s; its keywords: %s" % (
                    function.__name__, key, " (did you mean '%s'?)" % near[0] if near else "", ", ".join(names)))
        return function(*args, **kwargs)
    return call


modes, response, sweep, read_scene, parse_scene, scene_template = (
    _keywords_checked(f) for f in (modes, response, sweep, read_scene, parse_scene, scene_template))

__version__ = "0.1.0"
__all__ = ["InputError", "SolveError", "Scene", "Modes", "Response", "Sweep", "Fem", "Comparison",
           "read_scene", "parse_scene", "scene_template", "modes", "response", "sweep", "fem", "compare", "Update", "update", "has_fem"]


def _dict(self):
    """The result as the program's JSON, parsed."""
    return _json.loads(self.to_json())


Modes.to_dict = _dict


def _fem_module():
    try:
        from . import _fem
    except ImportError as e:  # built without deal.II
        raise ImportError("gearvib was built without its FE model (deal.II, Gmsh): run "
                          "scripts/install-deps.sh and rebuild") from e
    return _fem


def has_fem():
    """Whether this gearvib has the FE model (fem(), compare())."""
    try:
        _fem_module()
        return True
    except ImportError:
        return False


class Fem:
    """The FE model's modes, as `gearvib fem` computes them.

    frequencies_hz, eigenvalues, fitted_shapes (each body's fitted rigid motion per mode, rows
    as labels), body_rigidity, labels, group_names, body_mass, n_rigid, n_dofs, mesh, status,
    message are the solution's; data is the JSON of `gearvib fem --json` as a dict.
    """

    def __init__(self, run):
        self._run = run
        self.data = _json.loads(run.to_json())

    def __getattr__(self, name):
        return getattr(self._run, name)

    def to_json(self):
        return self._run.to_json()

    def write_vtu(self, path):
        """The mode shapes as VTU (ParaView), as `gearvib fem --vtu`."""
        self._run.write_vtu(str(path))

    def __repr__(self):
        return "<gearvib.Fem %d modes, %d coordinates, %s>" % (len(self.frequencies_hz), self.n_dofs, self.status)


class Comparison:
    """The lumped model against the FE model, as `gearvib compare` correlates them.

    passed and summary give the verdict; pairs (one dict per lumped mode in the band: lumped_mode,
    fe_mode, lumped_hz, fe_hz, delta, mac, weighted_mac, pass, reason, causes, delta_stiffness,
    delta_remainder, attribution, delta_interaction, mass_distribution), unpaired_fe, not_checked,
    outside_band, assumptions, stiffness, calibrated, cause_ranking, next_steps and warnings are
    the keys of `gearvib compare --json`; data holds all of it.
    """

    def __init__(self, run):
        self._run = run
        self.data = _json.loads(run.to_json())

    passed = property(lambda self: self._run.passed)
    summary = property(lambda self: self._run.summary)
    verdict = property(lambda self: "PASS" if self._run.passed else "FAIL")
    lumped_frequencies_hz = property(lambda self: self._run.lumped_frequencies_hz)
    fe_frequencies_hz = property(lambda self: self._run.fe_frequencies_hz)

    def __getattr__(self, name):
        data = self.__dict__.get("data", {})
        if name in data:
            return data[name]
        raise AttributeError(name)

    def pair(self, lumped_mode):
        """The pair of lumped mode `lumped_mode` (1-based, rigid-body modes counted, as the report numbers it)."""
        for p in self.data["pairs"]:
            if p["lumped_mode"] == lumped_mode:
                return p
        raise KeyError("lumped mode %d is not in the band's pairs" % lumped_mode)

    def to_json(self):
        return self._run.to_json()

    def table(self):
        return self._run.table()

    def write_report(self, folder):
        """report.html, report.md, JSON, CSV and SVG into `folder`, as `gearvib compare --report`."""
        self._run.write_report(str(folder))

    def __repr__(self):
        return "<gearvib.Comparison %s: %s>" % (self.verdict, self.summary)


@_keywords_checked
def fem(scene, *, mesh=None, modes=None, order=None, element_size=None, coupling=None, shaft_ends=None,
        geometry=None, corner_refinement=None, shift=None, eigensolver="block", block_size=8, progress=None):
    """The FE model's modes (`gearvib fem`): the keywords are its flags. progress(line) receives
    one line per stage; the run releases the GIL, and Ctrl-C or an exception in progress stops it."""
    return Fem(_fem_module().fem(scene, mesh=None if mesh is None else str(mesh), modes=modes, order=order,
                                 element_size=element_size, coupling=coupling, shaft_ends=shaft_ends,
                                 geometry=geometry, corner_refinement=corner_refinement, shift=shift,
                                 eigensolver=eigensolver, block_size=block_size,
                                 progress=progress))


class Update:
    """The lumped model's stiffnesses fitted to the FE modes of the same scene (`gearvib update`).

    passed and summary give the updated model's verdict against the same FE modes; parameters
    (one dict per stiffness: key, before, after, ratio, factor, sensitivity, fate), singular_values,
    iterations, modes, verdict (before and after), cost, status and message are the keys of
    update.json; data holds all of it. write(folder) writes updated.toml, update.json and the
    report, as `gearvib update --out`, and returns updated.toml's path.
    """

    def __init__(self, run):
        self._run = run
        self.data = _json.loads(run.to_json())

    passed = property(lambda self: self._run.passed)
    summary = property(lambda self: self._run.summary)

    def __getattr__(self, name):
        data = self.__dict__.get("data", {})
        if name in data:
            return data[name]
        raise AttributeError(name)

    def parameter(self, key):
        """The entry of stiffness `key` (a key path such as "mesh[1].gear.bearing.y")."""
        for p in self.data["parameters"]:
            if p["key"] == key:
                return p
        raise KeyError("%s is not a fitted stiffness" % key)

    def to_json(self):
        return self._run.to_json()

    def table(self):
        return self._run.table()

    def write(self, folder):
        return self._run.write(str(folder))

    def __repr__(self):
        return "<gearvib.Update %s: %s>" % ("PASS" if self.passed else "FAIL", self.summary)


@_keywords_checked
def compare(scene, *, mac_floor=0.9, tolerance=0.03, band=None, mesh=None, modes=None, order=None,
            element_size=None, coupling=None, shaft_ends=None, geometry=None, corner_refinement=None, progress=None):
    """The lumped model against the FE model (`gearvib compare`): the keywords are its flags
    (band is --band in Hz: TO, or (FROM, TO); modes the cap --modes). A FAIL verdict is a result, not an exception."""
    return Comparison(_fem_module().compare(scene, mac_floor=mac_floor, tolerance=tolerance, band=band,
                                            mesh=None if mesh is None else str(mesh), modes=modes, order=order,
                                            element_size=element_size, coupling=coupling,
                                            shaft_ends=shaft_ends, geometry=geometry,
                                            corner_refinement=corner_refinement, progress=progress))


@_keywords_checked
def update(scene, *, parameters=(), weights=None, regularisation=0.01, deadband=0.01, pair_floor=0.8, min_factor=0.01, max_factor=100.0,
           mac_floor=0.9, tolerance=0.03, band=None, mesh=None, modes=None, order=None, element_size=None, coupling=None,
           shaft_ends=None, geometry=None, corner_refinement=None, from_json=None, progress=None):
    """Fits the lumped model's stiffnesses to the FE modes (`gearvib update`): the keywords are its
    flags (parameters is --parameters, weights {FE mode: weight} is --weight, from_json is --from). Returns an Update;
    a FAIL verdict is a result, not an exception."""
    return Update(_fem_module().update(scene, parameters=list(parameters), weights=dict(weights or {}),
                                       regularisation=regularisation, deadband=deadband, pair_floor=pair_floor, min_factor=min_factor,
                                       max_factor=max_factor, mac_floor=mac_floor, tolerance=tolerance, band=band,
                                       mesh=None if mesh is None else str(mesh), modes=modes, order=order,
                                       element_size=element_size, coupling=coupling, shaft_ends=shaft_ends,
                                       geometry=geometry, corner_refinement=corner_refinement,
                                       from_json="" if from_json is None else str(from_json), progress=progress))
