"""A user's own linear controller written as the paper's matrices, Eqs. (2)-(14).

The eleven matrices (names exactly as in the paper)::

    design plant (Eqs. 2, 4-5)   x_dot = A x + B u,   y_phi = C1 x,   y_xi = C2 x
    inner loop   (Eqs. 6-7)      xi_dot  = A_xi xi + B_xi y_xi,           u_xi  = C_xi xi + D_xi y_xi
    outer loop   (Eqs. 8-9)      phi_dot = A_phi phi + B_phi (y_c - y_phi), u_phi = C_phi phi + D_phi (y_c - y_phi)
    nominal control (Eq. 10)     u0 = u_xi + u_phi

Dimensions: ``n`` plant states (rows of ``A``), ``m`` controls (columns of
``B``), ``k`` controlled outputs (rows of ``C1``), ``l`` inner-loop
measurements (rows of ``C2``), ``p`` inner-loop states (rows of ``A_xi``),
``q`` outer-loop states (rows of ``A_phi``).  A static gain leaves out its
``A``, ``B`` and ``C`` (then ``p = 0`` or ``q = 0``); ``D_xi`` and ``D_phi``
are always given.  The inner loop carries its own sign: state feedback
``u = -K x`` is ``D_xi = -K``.

Units are the user's: the matrices must use the units of the plant's
measurement ``x`` and control ``u`` (for the flying wing: rad, rad/s, rad of
elevon).  This module does pure mathematics (checks, assembly); reading files
and scenario sections is :mod:`bench.config.controller_matrices`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from controllers.closed_loop import ClosedLoopModel, assemble_closed_loop
from controllers.linear import NominalController, StateSpaceCompensator

#: The design plant's matrices, then the inner and the outer compensator's, in checking order.
PLANT_NAMES = ("A", "B", "C1", "C2")
INNER_NAMES = ("A_xi", "B_xi", "C_xi", "D_xi")
OUTER_NAMES = ("A_phi", "B_phi", "C_phi", "D_phi")
MATRIX_NAMES = PLANT_NAMES + INNER_NAMES + OUTER_NAMES
#: Matrices a static-gain compensator may leave out.
OPTIONAL_NAMES = ("A_xi", "B_xi", "C_xi", "A_phi", "B_phi", "C_phi")
#: Each matrix's shape in the dimension symbols of the module docstring.
_SHAPES = {"A": "n x n", "B": "n x m", "C1": "k x n", "C2": "l x n", "A_xi": "p x p",
           "B_xi": "p x l", "C_xi": "m x p", "D_xi": "m x l", "A_phi": "q x q", "B_phi": "q x k",
           "C_phi": "m x q", "D_phi": "m x k"}


class MatrixError(ValueError):
    """One matrix is unusable.

    Attributes
    ----------
    name : str or None
        The matrix at fault (``None`` for a fault of the whole set, e.g. a closed
        loop that is not Hurwitz).
    value : object
        What was found (the offending value, or e.g. the unstable eigenvalues).
    """

    def __init__(self, name: str | None, message: str, value: Any = None):
        super().__init__(f"{name}: {message}" if name else message)
        self.name, self.message, self.value = name, message, value


def as_matrix(name: str, value: Any) -> np.ndarray:
    """A finite real 2-D float matrix from ``value`` (a scalar counts as 1 x 1).

    Raises
    ------
    MatrixError
        For ragged rows, non-numeric entries, a 1-D or >2-D array, NaN or inf.
    """
    try:
        a = np.asarray(value)
    except ValueError:                    # numpy >= 1.24 refuses ragged nested lists
        raise MatrixError(name, "rows of unequal length (expected a matrix: a list of "
                                "equal-length rows)", value) from None
    if a.dtype == object:
        raise MatrixError(name, "rows of unequal length or non-numeric entries (expected a "
                                "matrix of real numbers)", value)
    if a.dtype.kind not in "biuf":
        what = "complex" if a.dtype.kind == "c" else "non-numeric"
        raise MatrixError(name, f"{what} entries (expected real numbers)", value)
    if a.size == 0 and a.ndim <= 2:
        return np.zeros((0, 0))            # "absent" (MATLAB's [] or an empty list)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    if a.ndim != 2:
        raise MatrixError(name, f"expected a 2-D matrix (nested lists, one list per row), "
                                f"got a {a.ndim}-D array of shape {a.shape}", value)
    a = a.astype(float)
    if not np.all(np.isfinite(a)):
        bad = ", ".join(f"({i}, {j})" for i, j in np.argwhere(~np.isfinite(a))[:3].tolist())
        raise MatrixError(name, f"entries must be finite, got NaN or inf at (row, column) {bad}",
                          value)
    return a


@dataclass(frozen=True)
class StateSpaceDesign:
    """The checked eleven matrices: design plant plus the two compensators.

    Attributes
    ----------
    A : (n, n), B : (n, m), C1 : (k, n), C2 : (l, n)
        The design plant.
    inner : StateSpaceCompensator   ``G_xi``: ``l`` inputs, ``m`` outputs, ``p`` states
    outer : StateSpaceCompensator   ``G_phi``: ``k`` inputs, ``m`` outputs, ``q`` states
    """

    A: np.ndarray
    B: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    inner: StateSpaceCompensator
    outer: StateSpaceCompensator

    @property
    def dims(self) -> dict[str, int]:
        """``{"n", "m", "k", "l", "p", "q"}``."""
        return {"n": self.A.shape[0], "m": self.B.shape[1], "k": self.C1.shape[0],
                "l": self.C2.shape[0], "p": self.inner.n_states, "q": self.outer.n_states}

    def nominal(self) -> NominalController:
        """The controller of Eq. (10), ready to discretise and fly."""
        return NominalController(self.C1, self.C2, self.inner, self.outer)

    def closed_loop(self) -> ClosedLoopModel:
        """The design closed loop of Eqs. (11)-(14)."""
        return assemble_closed_loop(self.A, self.B, self.C1, self.C2, self.inner, self.outer)

    def unstable_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``A_hat`` (Eq. 11) with real part >= 0 (empty when Hurwitz)."""
        return self.closed_loop().unstable_eigenvalues()

    def as_dict(self) -> dict[str, list]:
        """The eleven matrices as nested lists (absent static-gain matrices left out)."""
        out = {"A": self.A, "B": self.B, "C1": self.C1, "C2": self.C2}
        for names, comp in ((INNER_NAMES, self.inner), (OUTER_NAMES, self.outer)):
            for name, mat in zip(names, (comp.A, comp.B, comp.C, comp.D)):
                if mat.size or name.startswith("D"):
                    out[name] = mat
        return {k: np.asarray(v).tolist() for k, v in out.items()}


def _expect(name: str, a: np.ndarray, shape: tuple[int, int]) -> None:
    if a.shape != shape:
        raise MatrixError(name, f"expected shape {shape} ({_SHAPES[name]}), got {a.shape}", a.tolist())


def _compensator(names: tuple[str, str, str, str], given: dict[str, np.ndarray], n_in: int,
                 m: int) -> StateSpaceCompensator:
    nA, nB, nC, nD = names
    present = [nm for nm in (nA, nB, nC) if nm in given and given[nm].size]
    if nA not in present:                        # a static gain: no A, B, C
        if present:
            raise MatrixError(present[0], f"given without {nA} (a static gain leaves out all of "
                                          f"{nA}, {nB}, {nC}; a dynamic one gives all three)",
                              given[present[0]].tolist())
        p = 0
        Ac, Bc, Cc = np.zeros((0, 0)), np.zeros((0, n_in)), np.zeros((m, 0))
    else:
        Ac = given[nA]
        p = Ac.shape[0]
        _expect(nA, Ac, (p, p))
        for nm in (nB, nC):
            if nm not in present:
                raise MatrixError(nm, f"missing: {nA} is given, so {nB} and {nC} are needed too")
        Bc, Cc = given[nB], given[nC]
        _expect(nB, Bc, (p, n_in))
        _expect(nC, Cc, (m, p))
    if nD not in given:
        raise MatrixError(nD, f"missing (expected a {_SHAPES[nD]} matrix: a compensator always has "
                              "its D; write zeros for none)")
    _expect(nD, given[nD], (m, n_in))
    return StateSpaceCompensator(Ac, Bc, Cc, given[nD])


def design_from_matrices(matrices: Mapping[str, Any]) -> StateSpaceDesign:
    """Check the eleven matrices against each other and build the design.

    Parameters
    ----------
    matrices : mapping of name -> array-like
        Exactly the names of :data:`MATRIX_NAMES`; those of :data:`OPTIONAL_NAMES`
        may be left out (or be empty) for a static gain.

    Raises
    ------
    MatrixError
        The first problem found (unknown or missing name, non-numeric or
        non-finite entries, a shape that does not fit the dimensions inferred
        from the others), naming the matrix and the expected shape.  Whether the
        design closed loop is Hurwitz is not checked here
        (:meth:`StateSpaceDesign.unstable_eigenvalues`).
    """
    unknown = sorted(set(matrices) - set(MATRIX_NAMES))
    if unknown:
        raise MatrixError(unknown[0], f"unknown matrix name (expected names: {', '.join(MATRIX_NAMES)})",
                          matrices[unknown[0]])
    for name in MATRIX_NAMES:
        if name not in matrices and name not in OPTIONAL_NAMES:
            raise MatrixError(name, f"missing (expected a {_SHAPES[name]} matrix; found: "
                                    f"{', '.join(sorted(matrices)) or 'none'})")
    given = {name: as_matrix(name, matrices[name]) for name in MATRIX_NAMES if name in matrices}
    A = given["A"]
    n = A.shape[0]
    _expect("A", A, (n, n))
    B = given["B"]
    m = B.shape[1]
    _expect("B", B, (n, m))
    C1, C2 = given["C1"], given["C2"]
    _expect("C1", C1, (C1.shape[0], n))
    _expect("C2", C2, (C2.shape[0], n))
    if m == 0 or C1.shape[0] == 0:
        raise MatrixError("B" if m == 0 else "C1", "needs at least one control and one controlled output")
    inner = _compensator(INNER_NAMES, given, C2.shape[0], m)
    outer = _compensator(OUTER_NAMES, given, C1.shape[0], m)
    return StateSpaceDesign(A, B, C1, C2, inner, outer)


# ---------------------------------------------------------------------- python-control
def _from_lti(name: str, sys) -> dict[str, np.ndarray]:
    """The (A, B, C, D) of a continuous-time ``control.StateSpace`` (or a static gain matrix)."""
    import control
    if isinstance(sys, control.TransferFunction):
        sys = control.ss(sys)
    if not isinstance(sys, control.StateSpace):
        return {"D": as_matrix(f"{name} (static gain)", sys)}
    if sys.dt not in (0, None):
        raise MatrixError(name, f"is a discrete-time system (dt = {sys.dt}); Eqs. (6)-(9) are "
                                "continuous-time (the bench discretises them itself)")
    return {"A": np.asarray(sys.A, float), "B": np.asarray(sys.B, float),
            "C": np.asarray(sys.C, float), "D": np.asarray(sys.D, float)}


def design_from_python_control(plant, inner, outer, C1, C2=None) -> StateSpaceDesign:
    """The same design from python-control objects.

    Parameters
    ----------
    plant : control.StateSpace or (A, B)
        The design plant; for a ``StateSpace`` its ``A, B`` are used, its ``C`` is
        the inner-loop measurement ``C2`` unless ``C2`` is given, and its ``D`` must
        be zero (the architecture has no feedthrough from ``u`` to ``x``).
    inner : control.StateSpace, control.TransferFunction, array (static gain D_xi) or None
        ``G_xi`` from ``y_xi = C2 x`` to ``u_xi`` (its own sign: ``-K`` for ``u = -K x``);
        ``None`` is the absent inner loop (zeros).
    outer : control.StateSpace, control.TransferFunction or array (static gain D_phi)
        ``G_phi`` from the error ``y_c - C1 x`` to ``u_phi``.
    C1 : (k, n) array
        Controlled output.
    C2 : (l, n) array, optional

    Raises
    ------
    MatrixError
        As :func:`design_from_matrices`, naming the matrix built from the object.
    """
    import control
    if isinstance(plant, control.StateSpace):
        if plant.dt not in (0, None):
            raise MatrixError("A", f"the design plant is discrete-time (dt = {plant.dt}); "
                                   "Eq. (2) is continuous-time")
        if np.any(np.asarray(plant.D) != 0.0):
            raise MatrixError("B", "the design plant's D must be zero (no feedthrough from u)",
                              np.asarray(plant.D).tolist())
        A, B = np.asarray(plant.A, float), np.asarray(plant.B, float)
        if C2 is None:
            C2 = np.asarray(plant.C, float)
    else:
        A, B = plant
    if C2 is None:
        raise MatrixError("C2", "missing: give C2 (or the design plant as a control.StateSpace "
                                "whose C is the measurement)")
    mats: dict[str, Any] = {"A": A, "B": B, "C1": C1, "C2": C2}
    if inner is None:
        m, l = np.atleast_2d(B).shape[1], np.atleast_2d(C2).shape[0]
        inner = np.zeros((m, l))
    for suffix, sys in (("xi", inner), ("phi", outer)):
        for letter, mat in _from_lti(f"G_{suffix}", sys).items():
            if letter == "D" or mat.size:
                mats[f"{letter}_{suffix}"] = mat
    return design_from_matrices(mats)


def feedback_lti(design: StateSpaceDesign):
    """The controller as one ``control.StateSpace`` from the plant state ``x`` to ``u0``,
    command held at zero (for margins and closed-loop poles; the sign is the controller's own,
    so the loop ``x = P u0`` is closed with positive feedback)."""
    import control
    nom = design.nominal()
    M = np.vstack([design.C2, -design.C1])            # v = [y_xi, y_c - y_phi] with y_c = 0
    if nom.n_states == 0:
        return control.ss([], [], [], nom.Dc @ M)
    return control.ss(nom.A_c, nom.B_c @ M, nom.Cc, nom.Dc @ M)
