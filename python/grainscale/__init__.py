"""grainscale from Python: similarity scaling of granular systems to lab size.

A thin layer over the C++ library (the extension module ``grainscale._grainscale``): every
document (``collide``, ``scale``, ``match``, ``plan``, ``Materials.show`` ...) is rendered by the
library's own JSON renderers, the ones the command-line tool prints with ``--json``, and parsed
here with :func:`json.loads`, so the keys are those of docs/report.md, docs/collision.md,
docs/scene.md, docs/materials.md and docs/calibration.md.

    >>> import grainscale
    >>> grainscale.plan()["recommended"]                      # the paper's worked example
    >>> grainscale.restitution(numpy.logspace(-3, 2, 1000))  # master curve, vectorised

Errors: :class:`InputError` (a :class:`ValueError`) for bad input, with the library's message
naming the field; :class:`ComputationError` (a :class:`RuntimeError`) and its subclasses
:class:`DatabaseError` and :class:`SolverError` for failures while computing. All derive from
:class:`Error`. The GIL is released while the library solves, searches and fits.

Reference and examples: docs/python.md.
"""

import json as _json

from . import _grainscale as _core
from ._grainscale import (  # noqa: F401  (re-exported)
    ComputationError,
    DatabaseError,
    Error,
    InputError,
    SolverError,
    __version__,
    master_curve_beta_max,
)

__all__ = [
    "Error", "InputError", "ComputationError", "DatabaseError", "SolverError",
    "Materials", "Scene", "Plan",
    "collide", "restitution", "master_curve", "master_curve_beta_max",
    "scale", "match", "plan", "plan_html", "fit_damping", "default_scene_json",
]

_DEFAULT_SAMPLES = _core._default_samples
_DEFAULT_SEED = _core._default_seed
_DEFAULT_TOLERANCE = _core._default_tolerance


# ---- materials -------------------------------------------------------------------------------

class Materials:
    """The materials database: the shipped table plus an optional user database.

    ``Materials(db=None)`` opens the shipped materials and the user database at ``db``, or, when
    ``db`` is None, where the CLI looks: ``$GRAINSCALE_DB``, else
    ``$XDG_DATA_HOME/grainscale/materials.db``, else ``~/.local/share/grainscale/materials.db``
    (a missing file is not an error). Raises :class:`DatabaseError` when the user file cannot be
    read. Rows and keys: docs/materials.md.
    """

    def __init__(self, db=None):
        self._db = _core._Database(None if db is None else str(db))

    def list(self, category=None, origin=None):
        """Every material (optionally of one ``category`` and one ``origin``, 'shipped' or 'user')
        as a list of dicts, as ``grainscale materials list --json`` prints them."""
        return _json.loads(_core._list_json(self._db, category, origin))["materials"]

    def show(self, name):
        """One material by name or alias (case-insensitive) as a dict with its restitution
        measurements, as ``grainscale materials show NAME --json``. Raises :class:`InputError`
        for an unknown name (the message suggests the closest one)."""
        return _json.loads(_core._show_json(self._db, name))

    def search(self, elastic_constant_m2_s2, tolerance=None, top=10):
        """Materials ranked by |ln(K / K_target)| for K = Y/(rho(1-nu^2)) [m^2/s^2], closest
        first, at most ``top``; with ``tolerance``, only those within a factor (1 + tolerance).
        The document of ``grainscale materials search --json``: a dict with ``matches``."""
        return _json.loads(_core._search_json(self._db, float(elastic_constant_m2_s2),
                                              None if tolerance is None else float(tolerance), int(top)))


# ---- scenes ----------------------------------------------------------------------------------

class Scene:
    """A scene (JSON schema version 1, docs/scene.md), parsed and validated by the library.

    Build one with :meth:`Scene.load` (a file), :meth:`Scene.from_dict` (a dict in the file's
    schema) or :meth:`Scene.default` (the embedded paper example of ``grainscale plan``).
    Material names resolve through ``materials`` (a :class:`Materials`; default: ``Materials()``).
    Errors are the CLI's: :class:`InputError` naming the file and the JSON pointer.
    """

    def __init__(self, handle, materials):
        self._handle = handle
        self._materials = materials

    @classmethod
    def load(cls, path, materials=None):
        """Reads and parses the scene file at ``path``."""
        materials = materials or Materials()
        return cls(_core._load_scene(str(path), materials._db), materials)

    @classmethod
    def from_dict(cls, document, materials=None, origin="(dict)"):
        """Parses a scene given as a dict (the file's JSON document); ``origin`` prefixes errors."""
        materials = materials or Materials()
        return cls(_core._parse_scene(_json.dumps(document), materials._db, origin), materials)

    @classmethod
    def default(cls, materials=None):
        """The embedded default scene of ``grainscale plan``: the paper's steel example."""
        materials = materials or Materials()
        return cls(_core._default_scene(materials._db), materials)

    @property
    def name(self):
        """The scene's /name."""
        return self._handle.name

    @property
    def impact_speeds_m_s(self):
        """(min, max) of /impact_speeds in m/s, or None."""
        return self._handle.impact_speeds_m_s

    def __repr__(self):
        return "grainscale.Scene(%r)" % self.name


def default_scene_json():
    """The embedded default scene (examples/paper_example_plan.json) as JSON text."""
    return _core._default_scene_json()


def _scene_of(scene):
    if scene is None:
        return Scene.default()
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, dict):
        return Scene.from_dict(scene)
    return Scene.load(scene)


def scale(scene, alpha=None, centrifuge_factor=None, time_factor=None, criterion=None):
    """The similarity conditions of ``scene`` (a :class:`Scene`, a path or a dict): scale
    variables, conditions, scaled lengths and times, and what naive scaling would do, as the dict
    ``grainscale scale SCENE --json`` prints. ``alpha``, ``centrifuge_factor`` and ``time_factor``
    override the scene's lab block (the CLI's --alpha, --centrifuge, --time-factor);
    ``criterion`` ('force' or 'overlap'; None: the scene's /criterion, else 'force')."""
    s = _scene_of(scene)
    return _json.loads(_core._scale_json(s._handle, alpha, centrifuge_factor, time_factor, criterion))


def match(scene, top=10, category=None, restitution="automatic", criterion=None,
          samples=_DEFAULT_SAMPLES, seed=_DEFAULT_SEED, tolerance=_DEFAULT_TOLERANCE):
    """Ranks the database materials as lab substitutes for the scene's particles, with the free
    scale variables optimised per candidate (NLopt), as the dict ``grainscale match SCENE --json``
    prints (``top`` candidates listed). ``restitution``: 'automatic', 'master_curve' or 'solver';
    ``samples``, ``seed``, ``tolerance``: the Monte Carlo ranking uncertainty (docs/ranking.md)."""
    s = _scene_of(scene)
    return _json.loads(_core._match_json(s._handle, int(top), category, restitution, criterion,
                                         int(samples), int(seed), float(tolerance)))


class Plan(dict):
    """The experiment plan: a dict with the keys of ``grainscale plan --format json``
    (docs/report.md), which can also render itself in the CLI's other formats."""

    def __init__(self, handle):
        super().__init__(_json.loads(handle.render("json")))
        self._handle = handle

    def to_html(self, path=None):
        """The self-contained HTML report (Ashby chart, restitution curves); written to ``path``
        when given (and the text returned either way)."""
        return self._render("html", path)

    def to_markdown(self, path=None):
        """The plan as Markdown; written to ``path`` when given."""
        return self._render("markdown", path)

    def to_text(self, path=None):
        """The plan as the CLI's text; written to ``path`` when given."""
        return self._render("text", path)

    def _render(self, fmt, path):
        text = self._handle.render(fmt)
        if path is not None:
            with open(path, "w", encoding="utf-8") as out:
                out.write(text)
        return text


def plan(scene=None, top=5, frames_per_collision=10, category=None, restitution="automatic",
         criterion=None, samples=_DEFAULT_SAMPLES, seed=_DEFAULT_SEED, tolerance=_DEFAULT_TOLERANCE):
    """The experiment plan for ``scene`` (a :class:`Scene`, a path, a dict, or None for the
    embedded paper example): scale variables, lab lengths and times, the recommended material
    and the runners-up (``top`` in all), lab collisions and camera rate, naive scaling, limits and
    the mismatch budget. Returns a :class:`Plan`, a dict equal to ``grainscale plan [SCENE]
    --format json``; ``plan().to_html(path)`` writes the HTML report.

    Arguments are the CLI's flags: ``frames_per_collision`` (camera rule), ``category``,
    ``restitution`` ('automatic', 'master_curve', 'solver'), ``criterion`` ('force', 'overlap';
    None: the scene's, else 'force'), ``samples``, ``seed`` and ``tolerance`` of the ranking
    uncertainty (docs/ranking.md).

        >>> grainscale.plan()["recommended"]
        'PMMA (acrylic)'
    """
    s = _scene_of(scene)
    return Plan(_core._make_plan(s._handle, int(top), int(frames_per_collision), category, restitution,
                                 criterion, int(samples), int(seed), float(tolerance)))


def plan_html(path, scene=None, **options):
    """Writes the HTML report of :func:`plan` (same arguments) to ``path``; returns the Plan."""
    p = plan(scene, **options)
    p.to_html(path)
    return p


# ---- collisions ------------------------------------------------------------------------------

_BODY_KEYS = ("material", "youngs_modulus_pa", "poisson_ratio", "density_kg_m3", "damping_s",
              "radius_m", "yield_strength_pa")


def _body(values, where):
    body = _core._Body()
    for key, value in values.items():
        if key not in _BODY_KEYS:
            raise InputError("%s%s is not a body property; allowed: %s" % (where, key, ", ".join(_BODY_KEYS)))
        setattr(body, key, value if value is None or key == "material" else float(value))
    return body


def collide(beta=None, *, material=None, radius_m=None, impact_speed_m_s=None, damping_s=None,
            youngs_modulus_pa=None, poisson_ratio=None, density_kg_m3=None, yield_strength_pa=None,
            partner=None, wall=False, criterion="force", method="auto",
            rel_tol=_core._default_rel_tol, max_steps=_core._default_max_steps, db=None):
    """One two-body viscoelastic Hertz collision solved with CVODE, as the dict
    ``grainscale collide --json`` prints: ``restitution``, ``dissipated_fraction``,
    ``duration_s``, ``max_overlap_m``, ``peak_force_n``, ``criterion``, ``ended``,
    ``termination``, ``message``, ``dimensionless``, ``solver`` (steps, evaluations, ...),
    ``contact`` and ``warnings``; with ``criterion='both'`` the per-criterion results are under
    ``results`` (overlap end first).

    Either ``beta`` (the dimensionless Eq. 6 alone), or body 1 — a database ``material`` and/or
    ``youngs_modulus_pa``, ``poisson_ratio``, ``density_kg_m3``, ``damping_s`` (keywords win over
    the row), ``radius_m`` — with ``impact_speed_m_s``. Body 2 is an equal sphere unless
    ``partner`` (a dict with the same keys, e.g. ``{'material': 'glass', 'radius_m': 0.01}``) or
    ``wall=True`` says otherwise. ``yield_strength_pa`` (else the row's) enables the first-yield
    warning. ``method``: 'auto', 'adams', 'bdf', 'adams_then_bdf'; ``rel_tol``, ``max_steps``: the
    solver's (CollisionOptions). ``db``: the user materials database (as :class:`Materials`).
    """
    b1 = _body(dict(material=material, youngs_modulus_pa=youngs_modulus_pa, poisson_ratio=poisson_ratio,
                    density_kg_m3=density_kg_m3, damping_s=damping_s, radius_m=radius_m,
                    yield_strength_pa=yield_strength_pa), "")
    b2 = _body(dict(partner or {}), "partner.")
    if beta is not None:
        given = [k for k, v in dict(material=material, radius_m=radius_m, impact_speed_m_s=impact_speed_m_s,
                                    damping_s=damping_s, youngs_modulus_pa=youngs_modulus_pa,
                                    poisson_ratio=poisson_ratio, density_kg_m3=density_kg_m3,
                                    partner=partner).items() if v is not None]
        if given or wall:
            raise InputError("beta excludes %s: a dimensionless collision has no material or geometry"
                             % ", ".join(given or ["wall"]))
    return _json.loads(_core._collide_json(None if beta is None else float(beta), b1, b2, bool(wall),
                                           None if impact_speed_m_s is None else float(impact_speed_m_s),
                                           criterion, method, float(rel_tol), int(max_steps),
                                           None if db is None else str(db)))


def restitution(beta, criterion="force"):
    """Coefficient of restitution eps(beta) from the master curve (relative error <= 1e-10),
    for a number (returns a float) or any array-like (returns a NumPy array of its shape; the
    loop runs in C++). For the overlap end beyond the table, the asymptotic law C beta^-5.
    Raises :class:`InputError` with the library's message (prefixed ``beta[i]:`` for arrays) for
    beta < 0, NaN, or the force end beyond :data:`master_curve_beta_max`."""
    if isinstance(beta, (int, float)):
        return _core._restitution_scalar(float(beta), criterion)
    return _core._restitution(beta, criterion)


def master_curve(beta, criterion="force"):
    """Every master-curve value at each beta in [0, master_curve_beta_max]: a dict of NumPy
    arrays (the shape of ``beta``) ``restitution``, ``dissipated_fraction`` (1 - eps^2),
    ``duration`` (in tau0) and ``max_overlap`` (in xi0) — MasterCurvePoint of
    include/grainscale/master_curve.hpp, looped in C++ with the GIL released, bit-identical to
    one call per element. Raises :class:`InputError` (``beta[i]: beta = ...``) outside the table."""
    return _core._master_curve(beta, criterion)


# ---- calibration -----------------------------------------------------------------------------

def fit_damping(speeds, restitutions, sigma=None, *, material=None, radius_m=None, youngs_modulus_pa=None,
                poisson_ratio=None, density_kg_m3=None, partner_radius_m=None, wall=False, criterion="force",
                model="auto", min_damping_s=None, max_damping_s=None, db=None):
    """Fits the viscoelastic dissipative constant A [s] to measured restitution ``restitutions``
    at impact speeds ``speeds`` [m/s] (with one-sigma ``sigma``, or unweighted), for spheres of
    ``radius_m`` of a database ``material`` (or the given constants) colliding with an equal
    sphere (``partner_radius_m``) or a wall. Returns the dict of
    ``grainscale fit-damping --json`` without ``saved``: ``damping_s``,
    ``damping_uncertainty_s``, ``log_damping_uncertainty``, ``damping_interval_s``, ``status``,
    ``chi2``, ``dof``, ``reduced_chi2``, ``points`` (fitted restitution and residual per point),
    ``warnings`` ... (rules: docs/calibration.md). ``model``: 'auto', 'master_curve', 'solver'."""
    def floats(values):
        return [float(v) for v in values]
    body = _body(dict(material=material, youngs_modulus_pa=youngs_modulus_pa, poisson_ratio=poisson_ratio,
                      density_kg_m3=density_kg_m3, radius_m=radius_m), "")
    return _json.loads(_core._fit_damping_json(
        floats(speeds), floats(restitutions), None if sigma is None else floats(sigma), body,
        None if partner_radius_m is None else float(partner_radius_m), bool(wall), criterion, model,
        min_damping_s, max_damping_s, None if db is None else str(db)))
