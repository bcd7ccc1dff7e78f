"""An existing linear controller, optionally augmented by an adaptive law (Fig. 2).

:class:`AugmentedLinearController` flies the nominal controller of Eq. (10)
alongside its response model (Eqs. 15-16).  With an adaptive law attached
(:mod:`controllers.adaptive`) it applies Eq. (19), ``u = u0 - (u_ad - u_r)``;
without one (the baseline) it applies ``u0`` and still propagates the response model,
so that baseline and augmented runs are judged against the same desired response.
Each step, in the paper's order (:func:`controller_step`)::

    u0 = Cc c + Dc [C2 x, y_c - C1 x]                   (10)
    z  = [xi, phi, x],  e = z_m - z                      (17)
    u_ad, u_r = the law's step (e, z, y_c, y_c_dot, u0)  (e.g. Eqs. 29-34)
    u  = u0 - (u_ad - u_r)                               (19)
    u_p = G_x x + G_u u                                  (the plant-input map, if any)
    y_m = C z_m                                          (16)
    c  <- Ad_c c + Bd_c v;  z_m <- Ad_m z_m + Bd_m y_c   (6)-(9), (15)

An optional static *plant-input map* ``u_p = G_x x + G_u u`` turns the
augmented control into what the plant receives; the flight example's inverting
q loop (``delta = g_a alpha + g_q q + g_c q_c``, Fig. 13) is one.

The workspace
-------------
Everything a step reads or moves lives in flat float64 buffers whose fields are named
after the quantities of the paper (``C1``, ``Ad_m``, ``z_m`` ...; the enum
:class:`W`, shapes in :func:`workspace_layout`), the law's in a buffer of its own
(:class:`controllers.adaptive.interface.AdaptiveLaw`), and the logged signals in a
third (:class:`S`) whose field order *is* the log's column order
(:mod:`controllers.workspace`).  Plain float arrays are the cheapest arguments numba
dispatches, and one signature serves every set of dimensions, so the step is compiled
once, not once per controller shape.  Python reads the live state through
:meth:`AugmentedLinearController.field`.

The plain-numpy transcription of the same equations, used by the tests as the
reference, is :mod:`controllers.reference`; set ``NUMBA_DISABLE_JIT=1`` to step
through :func:`controller_step` itself in a debugger.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import auto

import numba
import numpy as np

from controllers.adaptive.dispatch import NO_LAW, adaptive_step
from controllers.adaptive.interface import AdaptiveLaw
from controllers.closed_loop import ClosedLoopModel, response_model_zoh
from controllers.interface import Controller, vector_names
from controllers.kernels import copy_into, matvec, matvec_add
from controllers.linear import NominalController
from controllers.workspace import FieldEnum, Layout, matrix, vector


@dataclass(frozen=True)
class PlantInputMap:
    """Static map from the controller's ``u`` to the plant input: ``u_p = G_x x + G_u u``.

    Parameters
    ----------
    G_x : (m_p, n) gain on the measurement ``x``
    G_u : (m_p, m) gain on the augmented control ``u``
    name : log name of ``u_p`` (with its unit), e.g. ``elevon_cmd_dev_rad``
    """

    G_x: np.ndarray
    G_u: np.ndarray
    name: str


# ------------------------------------------------------------------ the workspace
class W(FieldEnum):
    """Fields of the controller workspace, named as in the paper (shapes: :func:`workspace_layout`)."""

    # Eq. (10): u0 = Cc c + Dc [C2 x, y_c - C1 x]; c = [xi, phi] propagated by (Ad_c, Bd_c)
    C1 = auto()
    C2 = auto()
    Cc = auto()
    Dc = auto()
    Ad_c = auto()
    Bd_c = auto()
    c = auto()
    v = auto()
    u0 = auto()
    work_c = auto()
    # Eqs. (15)-(16): z_m <- Ad_m z_m + Bd_m y_c, y_m = C_m z_m
    Ad_m = auto()
    Bd_m = auto()
    C_m = auto()
    z_m = auto()
    work_m = auto()
    # Eq. (17): z = [xi, phi, x], e = z_m - z
    z = auto()
    e = auto()
    # the adaptive law's outputs (Eq. 19: u_c = u_ad - u_r), its case and the step
    u_ad = auto()
    u_r = auto()
    law = auto()
    dt = auto()
    # Eq. (19) and the plant-input map u_p = G_x x + G_u u
    u = auto()
    G_x = auto()
    G_u = auto()
    u_p = auto()


class S(FieldEnum):
    """The logged signals, in log-column order (:data:`controllers.interface.STANDARD_SIGNALS`
    first, then the law's own; shapes: :func:`signals_layout`)."""

    y_model = auto()
    u_nominal = auto()
    u_adaptive = auto()
    u_robust = auto()
    u = auto()
    law = auto()
    e = auto()
    z_model = auto()
    plant_input = auto()


def workspace_layout(n: int, k: int, l: int, n_c: int, m: int, m_p: int) -> Layout:
    """Shapes of the workspace fields.

    Dimensions: ``n`` plant states, ``k`` commands/controlled outputs, ``l`` inner-loop
    measurements, ``n_c = p + q`` compensator states, ``m`` controls, ``m_p`` plant inputs
    of the plant-input map (0 without one).
    """
    n_z = n_c + n
    return Layout(W, {
        W.C1: (k, n), W.C2: (l, n), W.Cc: (m, n_c), W.Dc: (m, l + k),
        W.Ad_c: (n_c, n_c), W.Bd_c: (n_c, l + k),
        W.c: (n_c,), W.v: (l + k,), W.u0: (m,), W.work_c: (n_c,),
        W.Ad_m: (n_z, n_z), W.Bd_m: (n_z, k), W.C_m: (k, n_z), W.z_m: (n_z,), W.work_m: (n_z,),
        W.z: (n_z,), W.e: (n_z,), W.u_ad: (m,), W.u_r: (m,), W.law: (), W.dt: (),
        W.u: (m,), W.G_x: (m_p, n), W.G_u: (m_p, m), W.u_p: (m_p,),
    })


def signals_layout(k: int, m: int, n_z: int, n_law: int, m_p: int) -> Layout:
    """Shapes of the logged signals; ``n_law`` the law's own signals, ``m_p`` the
    plant-input map's size."""
    return Layout(S, {
        S.y_model: (k,), S.u_nominal: (m,), S.u_adaptive: (m,), S.u_robust: (m,), S.u: (m,),
        S.law: (n_law,), S.e: (n_z,), S.z_model: (n_z,), S.plant_input: (m_p,),
    })


# ---------------------------------------------------------------- the compiled step
@numba.njit(cache=True, inline="always")
def assemble_z(c, x, z):
    """``z = [xi, phi, x]`` of Eq. (11) from the compensator states ``c = [xi, phi]``."""
    n_c = c.size
    copy_into(c, z, 0)
    copy_into(x, z, n_c)


@numba.njit(cache=True, inline="always")
def nominal_output(x, y_c, C1, C2, Cc, Dc, c, v, u0):
    """Eq. (10): ``u0 = u_xi + u_phi = Cc c + Dc v`` with ``v = [C2 x, y_c - C1 x]``.

    ``c = [xi, phi]`` and ``(Cc, Dc) = ([C_xi, C_phi], blockdiag(D_xi, D_phi))``; ``v``
    is left holding the compensator inputs for :func:`propagate`.
    """
    n_l = C2.shape[0]
    v.fill(0.0)
    matvec_add(C2, x, v[:n_l])
    copy_into(y_c, v, n_l)
    for i in range(C1.shape[0]):
        for j in range(C1.shape[1]):
            v[n_l + i] -= C1[i, j] * x[j]
    u0.fill(0.0)
    matvec_add(Cc, c, u0)
    matvec_add(Dc, v, u0)


@numba.njit(cache=True, inline="always")
def propagate(Ad, Bd, s, v, work):
    """``s <- Ad s + Bd v`` (zero-order-hold step), using ``work`` (len(s)) as scratch."""
    work.fill(0.0)
    matvec_add(Ad, s, work)
    matvec_add(Bd, v, work)
    copy_into(work, s, 0)


@numba.njit(cache=True, inline="always")
def tracking_error(z_m, z, e):
    """Eq. (17): ``e = z_m - z``."""
    for i in range(z.size):
        e[i] = z_m[i] - z[i]


@numba.njit(cache=True, inline="always")
def augmented_control(u0, u_ad, u_r, u):
    """Eq. (19): ``u = u0 - u_c`` with ``u_c = u_ad - u_r``."""
    for j in range(u.size):
        u[j] = u0[j] - (u_ad[j] - u_r[j])


@numba.njit(cache=True, inline="always")
def plant_input_map(G_x, G_u, x, u, u_p):
    """``u_p = G_x x + G_u u`` (the inverting inner loop of Fig. 13 is one)."""
    matvec(G_x, x, u_p)
    matvec_add(G_u, u, u_p)


@numba.njit(cache=True)
def controller_step(ws, lay, lws, llay, sig, slay, x, y_c, y_c_dot):
    """One step of the (augmented) linear controller, in place on the workspaces.

    Reads the measurement ``x`` (n,) and the command ``y_c``, ``y_c_dot`` (k,); leaves
    the control in field ``u`` (and ``u_p`` with a plant-input map) and the logged
    signals in ``sig``; advances compensators, response model and the law's state to k+1.
    ``lay``, ``llay`` and ``slay`` are the :class:`~controllers.workspace.Layout` tables of
    ``ws`` (fields :class:`W`), the law's buffer ``lws`` and ``sig`` (fields :class:`S`).
    """
    c, v, u0 = vector(ws, lay, W.c), vector(ws, lay, W.v), vector(ws, lay, W.u0)
    z_m, z, e = vector(ws, lay, W.z_m), vector(ws, lay, W.z), vector(ws, lay, W.e)
    u_ad, u_r = vector(ws, lay, W.u_ad), vector(ws, lay, W.u_r)
    u, u_p = vector(ws, lay, W.u), vector(ws, lay, W.u_p)

    nominal_output(x, y_c, matrix(ws, lay, W.C1), matrix(ws, lay, W.C2),       # Eq. (10)
                   matrix(ws, lay, W.Cc), matrix(ws, lay, W.Dc), c, v, u0)
    assemble_z(c, x, z)                                                         # z = [xi, phi, x]
    tracking_error(z_m, z, e)                                                   # Eq. (17)
    adaptive_step(int(ws[lay[W.law, 0]]), lws, llay, e, z, y_c, y_c_dot, u0,    # the law
                  ws[lay[W.dt, 0]], u_ad, u_r, vector(sig, slay, S.law))
    augmented_control(u0, u_ad, u_r, u)                                         # Eq. (19)
    if u_p.size:
        plant_input_map(matrix(ws, lay, W.G_x), matrix(ws, lay, W.G_u), x, u, u_p)
    matvec(matrix(ws, lay, W.C_m), z_m, vector(sig, slay, S.y_model))           # Eq. (16)
    copy_into(u0, vector(sig, slay, S.u_nominal), 0)
    copy_into(u_ad, vector(sig, slay, S.u_adaptive), 0)
    copy_into(u_r, vector(sig, slay, S.u_robust), 0)
    copy_into(u, vector(sig, slay, S.u), 0)
    copy_into(e, vector(sig, slay, S.e), 0)
    copy_into(z_m, vector(sig, slay, S.z_model), 0)
    copy_into(u_p, vector(sig, slay, S.plant_input), 0)
    propagate(matrix(ws, lay, W.Ad_c), matrix(ws, lay, W.Bd_c), c, v,           # compensators
              vector(ws, lay, W.work_c))                                        #   to k+1
    propagate(matrix(ws, lay, W.Ad_m), matrix(ws, lay, W.Bd_m), z_m, y_c,       # Eq. (15) to k+1
              vector(ws, lay, W.work_m))


@numba.njit(cache=True, inline="always")
def plant_input(ws, lay):
    """What the plant receives: ``u_p`` with a plant-input map, else ``u`` (a view)."""
    u_p = vector(ws, lay, W.u_p)
    return u_p if u_p.size else vector(ws, lay, W.u)


@numba.njit(cache=True)
def controller_step_logged(ws, lay, lws, llay, sig, slay, x, y_c, y_c_dot, k, log, c_sig):
    """:func:`controller_step` for row ``k`` of a run, its signals copied into
    ``log[k, c_sig:]``; returns whether the plant input is finite."""
    controller_step(ws, lay, lws, llay, sig, slay, x, y_c[k], y_c_dot[k])
    for j in range(sig.size):
        log[k, c_sig + j] = sig[j]
    return all_finite(plant_input(ws, lay))


@numba.njit(cache=True, inline="always")
def all_finite(a):
    """Whether every entry of ``a`` is finite."""
    for v in a:
        if not np.isfinite(v):
            return False
    return True


@dataclass(frozen=True)
class CompiledState:
    """The arrays a compiled loop hands to :func:`controller_step`: the workspace, the law's
    buffer and the signals, each with its layout table."""

    ws: np.ndarray
    lay: np.ndarray
    lws: np.ndarray
    llay: np.ndarray
    sig: np.ndarray
    slay: np.ndarray


# ----------------------------------------------------------------------- the class
#: The law buffer and layout table of the baseline (no adaptive element).
_NO_LAW_BUFFER, _NO_LAW_TABLE = np.zeros(0), np.zeros((0, 3), dtype=np.int64)


class AugmentedLinearController(Controller):
    """Nominal linear controller + response model, with an optional adaptive law
    (the baseline if ``law`` is None).

    Parameters
    ----------
    nominal : NominalController   (Eq. 10)
    model : ClosedLoopModel       (Eqs. 13-14) of that controller with the design plant
    dt_s : float                  controller step, s
    law : AdaptiveLaw or None     (:mod:`controllers.adaptive`), designed for ``model``
    plant_input : PlantInputMap or None
        Static map from ``u`` to the plant input (None: the plant receives ``u``).
    control_label : str
        Name and unit of ``u`` (plots).
    z_labels : sequence of str, optional
        Names and units of the entries of ``z`` (plots).
    """

    def __init__(self, nominal: NominalController, model: ClosedLoopModel, dt_s: float,
                 law: AdaptiveLaw | None = None, plant_input: PlantInputMap | None = None,
                 control_label: str = "u", z_labels=None):
        self.nominal = nominal
        self.model = model
        self.dt_s = float(dt_s)
        self.law = law
        self.plant_input = plant_input
        self.control_label = control_label
        self.z_labels = list(z_labels) if z_labels is not None else None
        n, k, m = model.n_x, model.n_commands, nominal.n_controls
        n_z = model.n_z
        if nominal.C1.shape != (k, n) or model.B_delta.shape[1] != m:
            raise ValueError("nominal controller and closed-loop model have different dimensions")
        if law is not None:
            d = law.design
            if d.model.A_hat.shape != model.A_hat.shape or not np.array_equal(d.model.A_hat, model.A_hat):
                raise ValueError(f"the adaptive law '{law.name}' was designed for another closed loop")
            if d.dt_s != self.dt_s:
                raise ValueError(f"the adaptive law '{law.name}' was designed for dt_s = {d.dt_s} s, "
                                 f"the controller steps at dt_s = {self.dt_s} s")
        self.n_states, self.n_commands, self.n_controls = n, k, m
        m_p = 0
        if plant_input is not None:
            m_p = np.shape(plant_input.G_u)[0]
            if np.shape(plant_input.G_x) != (m_p, n) or np.shape(plant_input.G_u) != (m_p, m):
                raise ValueError(f"plant-input map needs G_x ({m_p}, {n}) and G_u ({m_p}, {m})")
        self.n_plant_inputs = m_p or m
        n_law = len(law.signal_names) if law is not None else 0
        self.layout = workspace_layout(n, k, nominal.C2.shape[0], nominal.n_states, m, m_p)
        self.signal_layout = signals_layout(k, m, n_z, n_law, m_p)
        lws, llay = (law.buffer, law.layout.table) if law is not None else (_NO_LAW_BUFFER,
                                                                            _NO_LAW_TABLE)
        self._state = CompiledState(self.layout.new_buffer(), self.layout.table, lws, llay,
                                    self.signal_layout.new_buffer(), self.signal_layout.table)
        self.signals = self._state.sig
        Ad_c, Bd_c = nominal.discretize(self.dt_s)
        Ad_m, Bd_m = response_model_zoh(model, self.dt_s)
        values = {W.C1: nominal.C1, W.C2: nominal.C2, W.Cc: nominal.Cc, W.Dc: nominal.Dc,
                  W.Ad_c: Ad_c, W.Bd_c: Bd_c, W.Ad_m: Ad_m, W.Bd_m: Bd_m, W.C_m: model.C,
                  W.dt: self.dt_s, W.law: float(law.law_id if law is not None else NO_LAW)}
        if plant_input is not None:
            values.update({W.G_x: plant_input.G_x, W.G_u: plant_input.G_u})
        for f, value in values.items():
            self._put(f, value)
        self._u_out = self._view(W.u_p) if m_p else self._view(W.u)

    def _view(self, f: W) -> np.ndarray:
        return self.layout.view(self._state.ws, f)

    def _put(self, f: W, value) -> None:
        self._view(f)[...] = value

    # ------------------------------------------------------------ live state (views)
    def compiled_state(self) -> CompiledState:
        """The workspace, law and signal buffers with their layouts, for a compiled loop
        that calls :func:`controller_step` itself (``bench.sim.compiled_loop``)."""
        return self._state

    def field(self, name: str) -> np.ndarray:
        """A read-only view of one field of the workspace (``"z_m"``, ``"u_r"`` ...) or of
        the law's buffer (``"W1"``, ``"Theta"`` ...)."""
        if name not in W.__members__ and self.law is not None and self.law.has_field(name):
            return self.law.field(name)
        view = self._view(W[name]).view()
        view.flags.writeable = False
        return view

    @property
    def extra_signal_names(self) -> tuple[str, ...]:
        shapes = self.signal_layout.shapes
        names: tuple[str, ...] = tuple(self.law.signal_names) if self.law is not None else ()
        for f in (S.e, S.z_model):
            names += vector_names(f.name, shapes[f][0]) if shapes[f][0] else ()
        if self.plant_input is not None:
            names += vector_names(self.plant_input.name, shapes[S.plant_input][0])
        return names

    def reset(self, x: np.ndarray, y_c: np.ndarray) -> None:
        c, z = self._view(W.c), self._view(W.z)
        c[:] = 0.0
        z[:c.size] = 0.0
        z[c.size:] = x
        self._put(W.z_m, z)                    # same initial condition: e(0) = 0
        for f in (W.u_ad, W.u_r):
            self._put(f, 0.0)
        if self.law is not None:
            self.law.reset()
        self.signals[:] = 0.0

    def update(self, x: np.ndarray, y_c: np.ndarray, y_c_dot: np.ndarray) -> np.ndarray:
        st = self._state
        controller_step(st.ws, st.lay, st.lws, st.llay, st.sig, st.slay, x, y_c, y_c_dot)
        return self._u_out

    def update_logged(self, x, y_c, y_c_dot, k, log, columns):
        st = self._state
        ok = controller_step_logged(st.ws, st.lay, st.lws, st.llay, st.sig, st.slay, x, y_c,
                                    y_c_dot, k, log, columns.start)
        return self._u_out, ok

    def info(self) -> dict:
        out = {
            "A_hat": self.model.A_hat.tolist(),
            "B_hat": self.model.B_hat.tolist(),
            "B_delta": self.model.B_delta.tolist(),
            "A_hat_eigenvalues": [str(v) for v in np.linalg.eigvals(self.model.A_hat)],
            "augmented": self.law is not None,
            "adaptive_law": self.law.name if self.law is not None else None,
        }
        if self.law is not None:
            out.update(self.law.info())
            out["design_checks"] = self.law.checks()
        return out
