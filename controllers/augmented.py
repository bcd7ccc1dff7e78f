"""An existing linear controller, optionally augmented by the NN (Fig. 2).

:class:`AugmentedLinearController` flies the nominal controller of Eq. (10)
alongside its response model (Eqs. 15-16).  With an adaptive element attached
it applies Eq. (19), ``u = u0 - (u_ad - nu_r)``; without one (the baseline) it
applies ``u0`` and still propagates the response model, so that baseline and
augmented runs are judged against the same desired response.

NN input (Assumption 4, READING.md)::

    xbar = [b_v, z * s_z, y_c * s_c, y_c_dot * s_cd, u_ad[k-1] * s_u, ||Z||_F * s_Z]

with ``z = [xi, phi, x]`` the state of Eq. (11) and the scale factors ``s_*`` of
:class:`NNInputScaling` (the paper does not state its input units; 1 keeps the
controller's units).  ``u_ad`` enters delayed one step, which breaks the
algebraic loop (Remark under the theorem).

An optional static *plant-input map* ``u_p = G_x x + G_u u`` turns the
augmented control into what the plant receives; the flight example's inverting
q loop (``delta = g_a alpha + g_q q + g_c q_c``, Fig. 13) is one.

The workspace
-------------
Everything a step reads or moves lives in one flat float64 buffer whose fields
are named after the quantities of the paper (``C1``, ``Ad_m``, ``W1``, ``z_m``,
``gamma1`` ...; the enum :class:`W`, shapes in :func:`workspace_layout`), and the
logged signals in a second one (:class:`S`) whose field order *is* the log's
column order (:mod:`controllers.workspace`).  The compiled
:func:`controller_step` reads fields by name (``matrix(ws, lay, W.C1)``): there
are no slot indices to keep in step, and no attribute of another object is
rebound.  Plain float arrays are the cheapest arguments numba dispatches (a
structured record cost 1-5 us a call, growing with the record types a process
has seen), and one signature serves every set of dimensions, so the step is
compiled once, not once per controller shape.  Python reads the live state
through :meth:`AugmentedLinearController.field`.

The plain-numpy transcription of the same equations, used by the tests as the
reference, is :mod:`controllers.reference`; set ``NUMBA_DISABLE_JIT=1`` to step
through :func:`controller_step` itself in a debugger.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import auto

import numba
import numpy as np

from controllers.closed_loop import ClosedLoopModel, lyapunov_p, response_model_zoh
from controllers.interface import Controller, vector_names
from controllers.linear import NominalController
from controllers.nn_augmentation import (NeuralNetAugmentation, NNGains, error_projection,
                                         frobenius_norm, hidden_layer, initial_weights,
                                         network_output, robustifying_term, weight_update)
from controllers.workspace import FieldEnum, Layout, matrix, vector

#: How many output-layer weights are logged (Fig. 12, "select NN weights").
N_LOGGED_W2 = 4


@dataclass(frozen=True)
class NNInputScaling:
    """Multipliers applied to each group of NN inputs (dimensionless or 1/unit)."""

    bias: float = 1.0
    z: tuple[float, ...] | float = 1.0
    y_c: float = 1.0
    y_c_dot: float = 1.0
    u_ad: float = 1.0
    z_norm: float = 1.0

    def vector(self, n_z: int, k: int, m: int) -> np.ndarray:
        """The multiplier of each entry of ``xbar`` (Assumption 4 order), shape (N_in,)."""
        z = np.asarray(self.z, dtype=float)
        if z.ndim and z.shape != (n_z,):
            raise ValueError(f"NN input scale z needs {n_z} entries (one per state of z), got {z.size}")
        return np.concatenate([[self.bias], np.broadcast_to(z, (n_z,)), np.full(k, self.y_c),
                               np.full(k, self.y_c_dot), np.full(m, self.u_ad), [self.z_norm]])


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


def nn_input_size(n_z: int, n_commands: int, n_controls: int) -> int:
    """``N_in`` of Assumption 4: bias, z (n_z), y_c (k), y_c_dot (k), u_ad (m), ||Z||."""
    return 1 + n_z + 2 * n_commands + n_controls + 1


def build_adaptive_element(model: ClosedLoopModel, Q, gains: NNGains, n_hidden: int,
                           seed: int, w1_scale: float) -> NeuralNetAugmentation:
    """The NN for a closed loop: ``P`` from the Lyapunov equation with ``Q``, seeded weights."""
    P = lyapunov_p(model.A_hat, Q)
    m = model.B_delta.shape[1]
    W1, W2 = initial_weights(nn_input_size(model.n_z, model.n_commands, m), n_hidden, m, seed,
                             w1_scale)
    return NeuralNetAugmentation(W1, W2, P @ model.B_delta, gains)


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
    # Assumption 4 and Eqs. (29)-(34); has_nn, learning and robust are 1.0 or 0.0
    xbar = auto()
    xbar_scale = auto()
    W1 = auto()
    W2 = auto()
    PB = auto()
    w = auto()
    sigma = auto()
    u_ad = auto()
    nu_r = auto()
    zeta = auto()
    gamma1 = auto()
    gamma2 = auto()
    lambda1 = auto()
    lambda2 = auto()
    k_z = auto()
    k_v = auto()
    z_bar = auto()
    a = auto()
    zeta_epsilon = auto()
    dt = auto()
    has_nn = auto()
    learning = auto()
    robust = auto()
    # Eq. (19) and the plant-input map u_p = G_x x + G_u u
    u = auto()
    G_x = auto()
    G_u = auto()
    u_p = auto()


class S(FieldEnum):
    """The logged signals, in log-column order (:data:`controllers.interface.STANDARD_SIGNALS`
    first; shapes: :func:`signals_layout`)."""

    y_model = auto()
    u_nominal = auto()
    u_adaptive = auto()
    u_robust = auto()
    u = auto()
    nn_weight_norm = auto()
    e = auto()
    z_model = auto()
    zeta = auto()
    nn_w2 = auto()
    plant_input = auto()


def workspace_layout(n: int, k: int, l: int, n_c: int, m: int, n_in: int, n_h: int,
                     m_p: int) -> Layout:
    """Shapes of the workspace fields.

    Dimensions: ``n`` plant states, ``k`` commands/controlled outputs, ``l`` inner-loop
    measurements, ``n_c = p + q`` compensator states, ``m`` controls, ``n_in`` NN inputs,
    ``n_h`` hidden neurons (0 and 0 without an NN), ``m_p`` plant inputs of the
    plant-input map (0 without one).
    """
    n_z = n_c + n
    nn = n_h > 0
    scalars = (W.gamma1, W.gamma2, W.lambda1, W.lambda2, W.k_z, W.k_v, W.z_bar, W.a,
               W.zeta_epsilon, W.dt, W.has_nn, W.learning, W.robust)
    return Layout(W, {
        W.C1: (k, n), W.C2: (l, n), W.Cc: (m, n_c), W.Dc: (m, l + k),
        W.Ad_c: (n_c, n_c), W.Bd_c: (n_c, l + k),
        W.c: (n_c,), W.v: (l + k,), W.u0: (m,), W.work_c: (n_c,),
        W.Ad_m: (n_z, n_z), W.Bd_m: (n_z, k), W.C_m: (k, n_z), W.z_m: (n_z,), W.work_m: (n_z,),
        W.z: (n_z,), W.e: (n_z,),
        W.xbar: (n_in,), W.xbar_scale: (n_in,), W.W1: (n_in, n_h),
        W.W2: (n_h + 1, m) if nn else (0, 0), W.PB: (n_z, m) if nn else (0, 0),
        W.w: (n_h,), W.sigma: (n_h + 1 if nn else 0,),
        W.u_ad: (m,), W.nu_r: (m,), W.zeta: (m,),
        **{f: () for f in scalars},
        W.u: (m,), W.G_x: (m_p, n), W.G_u: (m_p, m), W.u_p: (m_p,),
    })


def signals_layout(k: int, m: int, n_z: int, m_nn: int, n_w2: int, m_p: int) -> Layout:
    """Shapes of the logged signals; ``m_nn`` is ``m`` with an NN and 0 without, ``m_p`` the
    plant-input map's size."""
    return Layout(S, {
        S.y_model: (k,), S.u_nominal: (m,), S.u_adaptive: (m,), S.u_robust: (m,), S.u: (m,),
        S.nn_weight_norm: (), S.e: (n_z,), S.z_model: (n_z,), S.zeta: (m_nn,), S.nn_w2: (n_w2,),
        S.plant_input: (m_p,),
    })


# ---------------------------------------------------------------- the compiled step
@numba.njit(cache=True, inline="always")
def copy_into(src, dst, start):
    """``dst[start:start + src.size] = src`` by a loop (numba's slice assignment checks for
    overlap and broadcasting first: several times the cost at these sizes)."""
    for i in range(src.size):
        dst[start + i] = src[i]


@numba.njit(cache=True, inline="always")
def assemble_z(c, x, z):
    """``z = [xi, phi, x]`` of Eq. (11) from the compensator states ``c = [xi, phi]``."""
    n_c = c.size
    copy_into(c, z, 0)
    copy_into(x, z, n_c)


@numba.njit(cache=True, inline="always")
def nn_input(z, y_c, y_c_dot, u_ad_prev, z_norm, scale, xbar):
    """Assumption 4: ``xbar = [1, z, y_c, y_c_dot, u_ad[k-1], ||Z||] * scale`` (in place)."""
    i = 0
    xbar[i] = 1.0
    i += 1
    for v in z:
        xbar[i] = v
        i += 1
    for v in y_c:
        xbar[i] = v
        i += 1
    for v in y_c_dot:
        xbar[i] = v
        i += 1
    for v in u_ad_prev:
        xbar[i] = v
        i += 1
    xbar[i] = z_norm
    for j in range(xbar.size):
        xbar[j] *= scale[j]


@numba.njit(cache=True, inline="always")
def matvec_add(A, v, out):
    """``out += A v`` by explicit loops (any shape, zero sizes included)."""
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * v[j]
        out[i] += acc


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
def matvec(A, v, out):
    """``out = A v`` by explicit loops."""
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * v[j]
        out[i] = acc


@numba.njit(cache=True, inline="always")
def copy_leading(A, out):
    """``out = A.ravel()[:out.size]`` (row-major) without an integer division per entry."""
    i = 0
    for r in range(A.shape[0]):
        for c in range(A.shape[1]):
            if i == out.size:
                return
            out[i] = A[r, c]
            i += 1


@numba.njit(cache=True)
def controller_step(ws, lay, sig, slay, x, y_c, y_c_dot):
    """One step of the (augmented) linear controller, in place on the workspace ``ws``.

    Reads the measurement ``x`` (n,) and the command ``y_c``, ``y_c_dot`` (k,); leaves
    the control in field ``u`` (and ``u_p`` with a plant-input map) and the logged
    signals in ``sig``; advances compensators, response model and weights to k+1.
    ``lay`` and ``slay`` are the :class:`~controllers.workspace.Layout` tables of
    ``ws`` (fields :class:`W`) and ``sig`` (fields :class:`S`).
    """
    C1, C2 = matrix(ws, lay, W.C1), matrix(ws, lay, W.C2)
    Cc, Dc = matrix(ws, lay, W.Cc), matrix(ws, lay, W.Dc)
    c, v, u0 = vector(ws, lay, W.c), vector(ws, lay, W.v), vector(ws, lay, W.u0)
    z_m, z, e = vector(ws, lay, W.z_m), vector(ws, lay, W.z), vector(ws, lay, W.e)
    W1, W2 = matrix(ws, lay, W.W1), matrix(ws, lay, W.W2)
    xbar, w, sigma = vector(ws, lay, W.xbar), vector(ws, lay, W.w), vector(ws, lay, W.sigma)
    u_ad, nu_r, zeta = vector(ws, lay, W.u_ad), vector(ws, lay, W.nu_r), vector(ws, lay, W.zeta)
    u, u_p = vector(ws, lay, W.u), vector(ws, lay, W.u_p)
    a = ws[lay[W.a, 0]]
    has_nn = ws[lay[W.has_nn, 0]] != 0.0

    nominal_output(x, y_c, C1, C2, Cc, Dc, c, v, u0)                            # Eq. (10)
    assemble_z(c, x, z)                                                         # z = [xi, phi, x]
    for i in range(z.size):
        e[i] = z_m[i] - z[i]                                                    # Eq. (17)
    copy_into(u0, u, 0)
    z_norm = 0.0
    zeta_norm = 0.0
    if has_nn:
        z_norm = frobenius_norm(W1, W2)                                         # Eq. (32)
        nn_input(z, y_c, y_c_dot, u_ad, z_norm, vector(ws, lay, W.xbar_scale),  # Assumption 4
                 xbar)
        hidden_layer(W1, xbar, a, w, sigma)                                     # Eq. (30)
        network_output(W2, sigma, u_ad)                                         # Eq. (29)
        zeta_norm = error_projection(e, matrix(ws, lay, W.PB), zeta)            # Eq. (33)
        if ws[lay[W.robust, 0]] != 0.0:
            robustifying_term(e, zeta, zeta_norm, z_norm, ws[lay[W.k_z, 0]],    # Eq. (31)
                              ws[lay[W.k_v, 0]], ws[lay[W.z_bar, 0]],
                              ws[lay[W.zeta_epsilon, 0]], nu_r)
        for j in range(u.size):
            u[j] -= u_ad[j] - nu_r[j]                                           # Eq. (19)
    if u_p.size:
        matvec(matrix(ws, lay, W.G_x), x, u_p)                                  # u_p = G_x x
        G_u = matrix(ws, lay, W.G_u)
        for i in range(u_p.size):
            for j in range(u.size):
                u_p[i] += G_u[i, j] * u[j]                                      #     + G_u u
    matvec(matrix(ws, lay, W.C_m), z_m, vector(sig, slay, S.y_model))           # Eq. (16)
    copy_into(u0, vector(sig, slay, S.u_nominal), 0)
    copy_into(u_ad, vector(sig, slay, S.u_adaptive), 0)
    copy_into(nu_r, vector(sig, slay, S.u_robust), 0)
    copy_into(u, vector(sig, slay, S.u), 0)
    sig[slay[S.nn_weight_norm, 0]] = z_norm
    copy_into(e, vector(sig, slay, S.e), 0)
    copy_into(z_m, vector(sig, slay, S.z_model), 0)
    log_zeta = vector(sig, slay, S.zeta)
    copy_into(zeta[:log_zeta.size], log_zeta, 0)
    log_nn_w2 = vector(sig, slay, S.nn_w2)                                      # the first of W2,
    if log_nn_w2.size:                                                          #   row-major
        copy_leading(W2, log_nn_w2)
    copy_into(u_p, vector(sig, slay, S.plant_input), 0)
    if has_nn and ws[lay[W.learning, 0]] != 0.0:
        weight_update(W1, W2, xbar, w, sigma, zeta, zeta_norm,                  # Eq. (34)
                      ws[lay[W.gamma1, 0]], ws[lay[W.gamma2, 0]], ws[lay[W.lambda1, 0]],
                      ws[lay[W.lambda2, 0]], a, ws[lay[W.dt, 0]])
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
def controller_step_logged(ws, lay, sig, slay, x, y_c, y_c_dot, k, log, c_sig):
    """:func:`controller_step` for row ``k`` of a run, its signals copied into
    ``log[k, c_sig:]``; returns whether the plant input is finite."""
    controller_step(ws, lay, sig, slay, x, y_c[k], y_c_dot[k])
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
    """The arrays a compiled loop hands to :func:`controller_step`: the workspace and the
    signals, each with its layout table."""

    ws: np.ndarray
    lay: np.ndarray
    sig: np.ndarray
    slay: np.ndarray


# ----------------------------------------------------------------------- the class
class AugmentedLinearController(Controller):
    """Nominal linear controller + response model, with an optional NN (baseline if ``nn`` is None).

    Parameters
    ----------
    nominal : NominalController   (Eq. 10)
    model : ClosedLoopModel       (Eqs. 13-14) of that controller with the design plant
    dt_s : float                  controller step, s
    nn : NeuralNetAugmentation or None
    scaling : NNInputScaling
    plant_input : PlantInputMap or None
        Static map from ``u`` to the plant input (None: the plant receives ``u``).
    control_label : str
        Name and unit of ``u`` (plots).
    z_labels : sequence of str, optional
        Names and units of the entries of ``z`` (plots).
    """

    def __init__(self, nominal: NominalController, model: ClosedLoopModel, dt_s: float,
                 nn: NeuralNetAugmentation | None = None, scaling: NNInputScaling = NNInputScaling(),
                 plant_input: PlantInputMap | None = None, control_label: str = "u",
                 z_labels=None):
        self.nominal = nominal
        self.model = model
        self.dt_s = float(dt_s)
        self.nn = nn
        self.plant_input = plant_input
        self.control_label = control_label
        self.z_labels = list(z_labels) if z_labels is not None else None
        n, k, m = model.n_x, model.n_commands, nominal.n_controls
        n_z = model.n_z
        if nominal.C1.shape != (k, n) or model.B_delta.shape[1] != m:
            raise ValueError("nominal controller and closed-loop model have different dimensions")
        self.n_states, self.n_commands, self.n_controls = n, k, m
        n_in = nn.n_inputs if nn is not None else 0
        n_h = nn.n_hidden if nn is not None else 0
        if nn is not None and n_in != nn_input_size(n_z, k, m):
            raise ValueError(f"NN has {n_in} inputs; Assumption 4 needs {nn_input_size(n_z, k, m)}")
        if nn is not None and nn.n_outputs != m:
            raise ValueError(f"NN has {nn.n_outputs} outputs; the controller has {m} controls")
        m_p = 0
        if plant_input is not None:
            m_p = np.shape(plant_input.G_u)[0]
            if np.shape(plant_input.G_x) != (m_p, n) or np.shape(plant_input.G_u) != (m_p, m):
                raise ValueError(f"plant-input map needs G_x ({m_p}, {n}) and G_u ({m_p}, {m})")
        self.n_plant_inputs = m_p or m
        n_w2 = min(N_LOGGED_W2, (n_h + 1) * m) if nn is not None else 0
        self.layout = workspace_layout(n, k, nominal.C2.shape[0], nominal.n_states, m, n_in, n_h, m_p)
        self.signal_layout = signals_layout(k, m, n_z, m if nn is not None else 0, n_w2, m_p)
        self._state = CompiledState(self.layout.new_buffer(), self.layout.table,
                                    self.signal_layout.new_buffer(), self.signal_layout.table)
        self.signals = self._state.sig
        Ad_c, Bd_c = nominal.discretize(self.dt_s)
        Ad_m, Bd_m = response_model_zoh(model, self.dt_s)
        values = {W.C1: nominal.C1, W.C2: nominal.C2, W.Cc: nominal.Cc, W.Dc: nominal.Dc,
                  W.Ad_c: Ad_c, W.Bd_c: Bd_c, W.Ad_m: Ad_m, W.Bd_m: Bd_m, W.C_m: model.C,
                  W.dt: self.dt_s}
        if nn is not None:
            g = nn.gains
            values.update({W.PB: nn.PB, W.xbar_scale: scaling.vector(n_z, k, m),
                           W.a: g.activation_potential, W.has_nn: 1.0})
            values.update({f: float(getattr(g, f.name)) for f in (
                W.gamma1, W.gamma2, W.lambda1, W.lambda2, W.k_z, W.k_v, W.z_bar, W.zeta_epsilon,
                W.learning, W.robust)})
        if plant_input is not None:
            values.update({W.G_x: plant_input.G_x, W.G_u: plant_input.G_u})
        for f, value in values.items():
            self._put(f, value)
        if nn is not None:
            self._view(W.sigma)[0] = nn.hidden_bias       # b_w, the hidden layer's bias (Eq. 30)
        self._u_out = self._view(W.u_p) if m_p else self._view(W.u)

    def _view(self, f: W) -> np.ndarray:
        return self.layout.view(self._state.ws, f)

    def _put(self, f: W, value) -> None:
        self._view(f)[...] = value

    # ------------------------------------------------------------ live state (views)
    def compiled_state(self) -> CompiledState:
        """The workspace and signal buffers with their layouts, for a compiled loop that
        calls :func:`controller_step` itself (``bench.compiled_loop``)."""
        return self._state

    def field(self, name: str) -> np.ndarray:
        """A read-only view of one workspace field (``"W1"``, ``"z_m"``, ``"nu_r"`` ...)."""
        view = self._view(W[name]).view()
        view.flags.writeable = False
        return view

    @property
    def extra_signal_names(self) -> tuple[str, ...]:
        shapes = self.signal_layout.shapes
        names: tuple[str, ...] = ()
        for f in (S.e, S.z_model, S.zeta):
            names += vector_names(f.name, shapes[f][0]) if shapes[f][0] else ()
        names += tuple(f"nn_w2_{i}" for i in range(shapes[S.nn_w2][0]))
        if self.plant_input is not None:
            names += vector_names(self.plant_input.name, shapes[S.plant_input][0])
        return names

    def reset(self, x: np.ndarray, y_c: np.ndarray) -> None:
        c, z = self._view(W.c), self._view(W.z)
        c[:] = 0.0
        z[:c.size] = 0.0
        z[c.size:] = x
        self._put(W.z_m, z)                    # same initial condition: e(0) = 0
        for f in (W.u_ad, W.nu_r, W.zeta):
            self._put(f, 0.0)
        if self.nn is not None:
            self._put(W.W1, self.nn.W1)
            self._put(W.W2, self.nn.W2)
        self.signals[:] = 0.0

    def update(self, x: np.ndarray, y_c: np.ndarray, y_c_dot: np.ndarray) -> np.ndarray:
        st = self._state
        controller_step(st.ws, st.lay, st.sig, st.slay, x, y_c, y_c_dot)
        return self._u_out

    def update_logged(self, x, y_c, y_c_dot, k, log, columns):
        st = self._state
        ok = controller_step_logged(st.ws, st.lay, st.sig, st.slay, x, y_c, y_c_dot, k, log,
                                    columns.start)
        return self._u_out, ok

    def info(self) -> dict:
        out = {
            "A_hat": self.model.A_hat.tolist(),
            "B_hat": self.model.B_hat.tolist(),
            "A_hat_eigenvalues": [str(v) for v in np.linalg.eigvals(self.model.A_hat)],
            "augmented": self.nn is not None,
        }
        if self.nn is not None:
            out["nn_inputs"] = int(self.nn.n_inputs)
            out["nn_hidden"] = int(self.nn.n_hidden)
            # ||P B||_2: the gain from the tracking error to zeta = (P B)^T e (Eq. 33)
            out["pb_norm_2"] = float(np.linalg.norm(self.nn.PB, 2))
        return out
