"""Scenario section ``controller: {type: state_space, matrices: ...}``: its schema and the
reading and checking of the matrices.

``matrices`` is either a mapping of the eleven names of
:mod:`controllers.state_space` to nested lists (one list per row), or the path of
a file holding variables with exactly those names:

- ``.mat``  MATLAB (read by :func:`scipy.io.loadmat`; v7.3/HDF5 files are not read),
- ``.npz``  NumPy (``numpy.savez``; no pickles),
- ``.json`` an object of name -> nested lists.

A relative path is relative to the scenario file that writes it (a file named in
``extends`` included: :func:`matrix_file_beside`); the loader passes the file named
on the command line as the pydantic validation context ``scenario_file``.
Files may hold other variables too (a MATLAB workspace); those are ignored,
except a name that differs from one of the eleven only in letter case, which is
refused as a likely typo.  A mapping in the scenario must hold only the eleven.

Everything is checked at validation time, so a bad matrix stops the run before
anything is flown: the file (readable, known format), each matrix (numeric,
finite, 2-D, the shape that fits the dimensions inferred from the others), and
that the design closed loop ``A_hat`` of Eq. (11) is Hurwitz (Assumption 2).
Each problem is one error naming the scenario file, the matrix file if any and
the matrix.  Whether the controller fits the plant it is flown on (states,
controls, outputs, and ``C1`` being the plant's own output matrix) is checked
when the plant is built (:func:`check_plant_dimensions`).
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, PrivateAttr, ValidationError, ValidationInfo, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from bench.config.base import StrictModel
from bench.errors import MatrixFileError, ScenarioError
from controllers.state_space import MATRIX_NAMES, MatrixError, StateSpaceDesign, design_from_matrices

#: Matrix file formats read, by suffix.
MATRIX_FORMATS = (".mat", ".npz", ".json")
#: C1 and the plant's output matrix C agree when equal to this (relative and absolute).
OUTPUT_MATRIX_RTOL = 1e-9


def _read_mat(path: Path) -> dict:
    import scipy.io
    try:
        data = scipy.io.loadmat(str(path), squeeze_me=False)
    except NotImplementedError:           # MATLAB v7.3 files are HDF5
        raise MatrixFileError(f"{path}: a MATLAB v7.3 (HDF5) file; save it with "
                              "save(..., '-v7') or scipy.io.savemat") from None
    except Exception as exc:              # scipy's parser fails in many ways on a damaged file
        raise MatrixFileError(f"{path}: not a readable MATLAB .mat file "
                              f"({type(exc).__name__}: {exc})") from None
    return {k: v for k, v in data.items() if not k.startswith("__")}


def _read_npz(path: Path) -> dict:
    # numpy takes any file that is neither a zip nor an .npy for a pickle, and says to load it
    # with allow_pickle: the bench loads plain arrays only, so those are named for what they are
    if path.is_file() and not zipfile.is_zipfile(path) and path.read_bytes()[:6] != b"\x93NUMPY":
        raise MatrixFileError(f"{path}: not a NumPy .npz archive (an .npz is a zip of named .npy "
                              f"arrays, as numpy.savez writes)")
    try:
        with np.load(path, allow_pickle=False) as data:
            if not hasattr(data, "files"):
                raise MatrixFileError(f"{path}: a single .npy array, expected an .npz archive of "
                                      "named arrays (numpy.savez)")
            return {k: data[k] for k in data.files}
    except ValueError as exc:
        if "pickle" in str(exc):
            raise MatrixFileError(f"{path}: holds object arrays (pickled data), which the bench does "
                                  f"not load: save numeric arrays with numpy.savez") from None
        raise MatrixFileError(f"{path}: not a readable NumPy .npz file ({exc})") from None
    except (OSError, zipfile.BadZipFile, EOFError) as exc:
        raise MatrixFileError(f"{path}: not a readable NumPy .npz file ({exc})") from None


def _read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MatrixFileError(f"{path}: not a readable JSON file ({exc})") from None
    if not isinstance(data, dict):
        raise MatrixFileError(f"{path}: expected a JSON object of matrix name -> nested lists, "
                              f"got {type(data).__name__}")
    return data


_READERS = {".mat": _read_mat, ".npz": _read_npz, ".json": _read_json}


def read_matrix_file(path: Path) -> dict[str, Any]:
    """The eleven matrices' raw values from a ``.mat``, ``.npz`` or ``.json`` file.

    Other variables are dropped; a name differing from a known one only in case is refused.

    Raises
    ------
    MatrixFileError
        For a missing, unreadable or unknown-format file (the message names it).
    MatrixError
        For a variable named like a matrix but in the wrong case.
    """
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        raise MatrixFileError(f"{path}: unknown matrix file format {path.suffix!r} "
                              f"(expected one of {', '.join(MATRIX_FORMATS)})")
    if not path.is_file():
        raise MatrixFileError(f"{path}: no such file")
    data = reader(path)
    lower = {n.lower(): n for n in MATRIX_NAMES}
    for key in data:
        if key not in MATRIX_NAMES and key.lower() in lower:
            raise MatrixError(key, f"unknown variable; the name is {lower[key.lower()]!r} "
                                   "(names are case-sensitive)")
    return {k: v for k, v in data.items() if k in MATRIX_NAMES}


def write_matrix_file(design: StateSpaceDesign, path: str | Path) -> Path:
    """Write a design's eleven matrices as a ``.mat``, ``.npz`` or ``.json`` file a scenario can fly.

    The way in for a controller designed in Python (e.g. with
    :func:`controllers.state_space.design_from_python_control`).  Absent static-gain
    matrices are left out.
    """
    path = Path(path)
    mats = design.as_dict()
    suffix = path.suffix.lower()
    if suffix == ".mat":
        import scipy.io
        scipy.io.savemat(path, {k: np.asarray(v, dtype=float) for k, v in mats.items()})
    elif suffix == ".npz":
        np.savez(path, **{k: np.asarray(v, dtype=float) for k, v in mats.items()})
    elif suffix == ".json":
        path.write_text(json.dumps(mats, indent=1))
    else:
        raise MatrixFileError(f"{path}: unknown matrix file format {path.suffix!r} "
                              f"(expected one of {', '.join(MATRIX_FORMATS)})")
    return path


def matrix_file_beside(path: str, scenario_file: str | Path) -> str:
    """``controller.matrices`` (a file path) as the scenario file ``scenario_file`` means it:
    a relative path as the absolute path beside that file."""
    p = Path(path).expanduser()
    return path if p.is_absolute() else str((Path(scenario_file).resolve().parent / p).resolve())


def _matrix_error(loc: tuple, message: str, value: Any) -> ValidationError:
    """One located error, in the form the scenario loader formats (``key '...': message``)."""
    err = PydanticCustomError("matrix", "{message}", {"message": message})
    return ValidationError.from_exception_data(
        "StateSpaceControllerConfig", [InitErrorDetails(type=err, loc=loc, input=value)])


class LinearizedDesignPlant(StrictModel):
    """The design plant (Eqs. 2, 4-5) as the linearisation of the scenario's own aircraft at a
    trim point: states, inputs and outputs are the plant mapping's (for a JSBSim mapping, named
    by property; for the flying wing, [alpha, q] and the elevon), ``C2 = I``."""

    speed_fps: float = Field(gt=0, description="trim true airspeed of the design point, ft/s")
    altitude_ft: float = Field(description="trim altitude of the design point, ft")


#: The design-plant matrices a linearised design plant supplies.
DESIGN_PLANT_NAMES = ("A", "B", "C1", "C2")


class StateSpaceControllerConfig(StrictModel):
    """A user's own linear controller, Eqs. (6)-(10), with its design plant, Eqs. (2), (4)-(5).

    The NN (if enabled) is built from the Eq. (11) closed loop of these matrices.
    """

    type: Literal["state_space"]
    matrices: str | dict[str, Any] = Field(
        description="mapping of the eleven matrix names to nested lists, or the path (relative to "
                    "the scenario file) of a .mat, .npz or .json file holding them")
    design_plant: LinearizedDesignPlant | None = Field(
        None, description="take the design plant A, B, C1, C2 from linearising the scenario's "
                          "aircraft instead of from the matrices")

    _design: StateSpaceDesign | None = PrivateAttr(None)
    _raw: dict | None = PrivateAttr(None)
    _matrix_file: Path | None = PrivateAttr(None)
    _scenario_file: str | None = PrivateAttr(None)

    @model_validator(mode="after")
    def _load_and_check(self, info: ValidationInfo):
        context = info.context if isinstance(info.context, dict) else {}
        scenario_file = context.get("scenario_file")
        self._scenario_file = None if scenario_file is None else str(scenario_file)
        in_file = isinstance(self.matrices, str)
        if in_file:
            path = self._resolve(Path(self.matrices).expanduser(), scenario_file)
            try:
                raw = read_matrix_file(path)
            except MatrixFileError as exc:
                raise _matrix_error(("matrices",), f"matrix file {exc}", self.matrices) from None
            except MatrixError as exc:
                raise _matrix_error(("matrices",), f"matrix file {path}: {exc}", self.matrices) from None
            self._matrix_file = path
        else:
            raw = self.matrices
        if self.design_plant is not None:
            given = [n for n in DESIGN_PLANT_NAMES if n in raw]
            if given:
                raise _matrix_error(("matrices",), f"{', '.join(given)} given although design_plant "
                                    "asks for the linearisation: give the design plant one way",
                                    self.matrices)
            self._raw = dict(raw)
            return self           # completed and checked by with_design_plant() at build time
        try:
            design = design_from_matrices(raw)
            bad = design.unstable_eigenvalues()
            if bad.size:
                eig = [f"{v.real:.6g}{v.imag:+.6g}j" for v in bad]
                raise MatrixError(None, "the design closed loop A_hat of Eq. (11) (plant A, B, C1, C2 "
                                        "closed by the inner and outer loops) is not Hurwitz; "
                                        "eigenvalues with real part >= 0", eig)
        except MatrixError as exc:
            found = f": {', '.join(exc.value)}" if exc.name is None else ""   # the eigenvalues
            if in_file:      # located at the path as written, the file and matrix in the message
                raise _matrix_error(("matrices",), f"matrix file {path}: {exc}{found}",
                                    self.matrices) from None
            loc = ("matrices",) + ((exc.name,) if exc.name else ())
            raise _matrix_error(loc, exc.message + found, exc.value) from None
        self._design = design
        return self

    @staticmethod
    def _resolve(path: Path, scenario_file) -> Path:
        if path.is_absolute():
            return path
        if scenario_file is None:
            raise _matrix_error(("matrices",), "a relative matrix-file path needs the scenario file "
                                "it is relative to, and this scenario was validated without one "
                                "(give an absolute path)", str(path))
        return Path(matrix_file_beside(str(path), scenario_file))

    # ---------------------------------------------------------------- for the builder
    @property
    def design(self) -> StateSpaceDesign:
        """The checked matrices (set by validation)."""
        return self._design

    def with_design_plant(self, A, B, C1, C2) -> StateSpaceDesign:
        """The matrices completed by a design plant (from the aircraft's linearisation), checked.

        Raises
        ------
        bench.errors.ScenarioError
            Naming the scenario and the matrix that does not fit, or the unstable eigenvalues.
        """
        try:
            design = design_from_matrices({**self._raw, "A": A, "B": B, "C1": C1, "C2": C2})
            bad = design.unstable_eigenvalues()
        except MatrixError as exc:
            raise ScenarioError(f"{self.where()}: with the linearised design plant: {exc}") from None
        if bad.size:
            eig = ", ".join(f"{v.real:.6g}{v.imag:+.6g}j" for v in bad)
            raise ScenarioError(f"{self.where()}: the design closed loop A_hat of Eq. (11) with the "
                                f"linearised design plant is not Hurwitz; eigenvalues with real part "
                                f">= 0: {eig}")
        self._design = design
        return design

    @property
    def matrix_file(self) -> Path | None:
        """The resolved matrix file, or ``None`` for matrices written in the scenario."""
        return self._matrix_file

    def where(self) -> str:
        """``<scenario file>: controller.matrices (<matrix file>)`` for messages."""
        scen = self._scenario_file or "scenario"
        file = f" ({self._matrix_file})" if self._matrix_file else ""
        return f"{scen}: controller.matrices{file}"


def check_plant_dimensions(cfg: StateSpaceControllerConfig, plant, plant_type: str) -> None:
    """Refuse a controller whose design plant does not fit the plant flown.

    Besides the sizes, the outputs: the controller tracks its design outputs ``C1 x``,
    while the log's ``y``, and every tracking metric computed from it, is the plant's
    ``C x`` (:attr:`bench.sim.plant.Plant.output_matrix`).  A ``C1`` of the right size that is
    not the plant's ``C`` (to :data:`OUTPUT_MATRIX_RTOL`) would have the metrics compare
    outputs the controller does not command, so it is refused, naming both.  (A unit
    mismatch, degrees against radians, is the usual cause.)

    Raises
    ------
    bench.errors.ScenarioError
        Naming the scenario, the matrix file and the dimension (or the outputs) that differ.
    """
    n, m, k = plant.n_states, plant.n_controls, plant.n_outputs
    d = cfg.design.dims
    problems = [f"{what}: the matrices have {sym} = {d[sym]} but plant '{plant_type}' has {have}"
                for what, sym, have in (("states (rows of A; the measurement x)", "n", n),
                                        ("controls (columns of B)", "m", m),
                                        ("controlled outputs (rows of C1)", "k", k))
                if d[sym] != have]
    if problems:
        raise ScenarioError(f"{cfg.where()}: controller does not fit the plant: " + "; ".join(problems))
    C, C1 = plant.output_matrix, cfg.design.C1
    if C is not None and not np.allclose(C1, C, rtol=OUTPUT_MATRIX_RTOL, atol=OUTPUT_MATRIX_RTOL):
        raise ScenarioError(f"{cfg.where()}: the controller's outputs are not the plant's: C1 = "
                            f"{_rows(C1)} but plant '{plant_type}' has y = C x with C = {_rows(C)}; "
                            "the controller would track C1 x while the log's y and its metrics are "
                            "C x: give the plant's C as C1 (or map the plant's outputs to C1)")


def _rows(a: np.ndarray) -> str:
    return "[" + ", ".join("[" + ", ".join(f"{v:.6g}" for v in row) + "]" for row in np.atleast_2d(a)) + "]"
