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
Everything a step reads or moves lives in one numpy *structured record* whose
fields are named after the quantities of the paper (``C1``, ``Ad_m``, ``W1``,
``z_m``, ``gamma1`` ...; :func:`workspace_dtype`), and the logged signals in a
second record (:func:`signals_dtype`) whose field order *is* the log's column
order.  The compiled :func:`controller_step` reads fields by name: there are no
slot indices to keep in step, and no attribute of another object is rebound.
A record is one argument to numba (about 0.4 us a call, against about 4 us for
the 30-odd separate arrays), and, unlike a jitclass, functions taking it are
cached on disk.  The Python-side properties (``W1``, ``z_m`` ...) are views of
the same record.

The plain-numpy transcription of the same equations, used by the tests as the
reference, is :mod:`controllers.reference`; set ``NUMBA_DISABLE_JIT=1`` to step
through :func:`controller_step` itself in a debugger.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from controllers.closed_loop import ClosedLoopModel, lyapunov_p, response_model_zoh
from controllers.interface import Controller, vector_names
from controllers.linear import NominalController
from controllers.nn_augmentation import (NeuralNetAugmentation, NNGains, error_projection,
                                         frobenius_norm, hidden_layer, initial_weights,
                                         network_output, robustifying_term, weight_update)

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


# ------------------------------------------------------------------------ the records
def workspace_dtype(n: int, k: int, l: int, n_c: int, m: int, n_in: int, n_h: int,
                    m_p: int) -> np.dtype:
    """Fields of the controller workspace, named as in the paper.

    Dimensions: ``n`` plant states, ``k`` commands/controlled outputs, ``l`` inner-loop
    measurements, ``n_c = p + q`` compensator states, ``m`` controls, ``n_in`` NN inputs,
    ``n_h`` hidden neurons (0 and 0 without an NN), ``m_p`` plant inputs of the
    plant-input map (0 without one).
    """
    n_z = n_c + n
    f8 = np.float64
    return np.dtype([
        # Eq. (10): u0 = Cc c + Dc [C2 x, y_c - C1 x]; c = [xi, phi] propagated by (Ad_c, Bd_c)
        ("C1", f8, (k, n)), ("C2", f8, (l, n)), ("Cc", f8, (m, n_c)), ("Dc", f8, (m, l + k)),
        ("Ad_c", f8, (n_c, n_c)), ("Bd_c", f8, (n_c, l + k)),
        ("c", f8, (n_c,)), ("v", f8, (l + k,)), ("u0", f8, (m,)), ("work_c", f8, (n_c,)),
        # Eqs. (15)-(16): z_m <- Ad_m z_m + Bd_m y_c, y_m = C_m z_m
        ("Ad_m", f8, (n_z, n_z)), ("Bd_m", f8, (n_z, k)), ("C_m", f8, (k, n_z)),
        ("z_m", f8, (n_z,)), ("work_m", f8, (n_z,)),
        # Eq. (17): z = [xi, phi, x], e = z_m - z
        ("z", f8, (n_z,)), ("e", f8, (n_z,)),
        # Assumption 4 and Eqs. (29)-(34)
        ("xbar", f8, (n_in,)), ("xbar_scale", f8, (n_in,)),
        ("W1", f8, (n_in, n_h)), ("W2", f8, (n_h + 1 if n_h else 0, m if n_h else 0)),
        ("PB", f8, (n_z if n_h else 0, m if n_h else 0)),
        ("w", f8, (n_h,)), ("sigma", f8, (n_h + 1 if n_h else 0,)),
        ("u_ad", f8, (m,)), ("nu_r", f8, (m,)), ("zeta", f8, (m,)),
        ("gamma1", f8), ("gamma2", f8), ("lambda1", f8), ("lambda2", f8), ("k_z", f8),
        ("k_v", f8), ("z_bar", f8), ("a", f8), ("zeta_epsilon", f8), ("dt", f8),
        ("has_nn", np.bool_), ("learning", np.bool_), ("robust", np.bool_),
        # Eq. (19) and the plant-input map
        ("u", f8, (m,)), ("G_x", f8, (m_p, n)), ("G_u", f8, (m_p, m)), ("u_p", f8, (m_p,)),
    ])


def signals_dtype(k: int, m: int, n_z: int, m_nn: int, n_w2: int, m_p: int) -> np.dtype:
    """The logged signals, in log-column order (:data:`controllers.interface.STANDARD_SIGNALS`
    first); ``m_nn`` is ``m`` with an NN and 0 without, ``m_p`` the plant-input map's size."""
    f8 = np.float64
    return np.dtype([
        ("y_model", f8, (k,)), ("u_nominal", f8, (m,)), ("u_adaptive", f8, (m,)),
        ("u_robust", f8, (m,)), ("u", f8, (m,)), ("nn_weight_norm", f8),
        ("e", f8, (n_z,)), ("z_model", f8, (n_z,)), ("zeta", f8, (m_nn,)),
        ("nn_w2", f8, (n_w2,)), ("plant_input", f8, (m_p,)),
    ])


# ---------------------------------------------------------------- the compiled step
@numba.njit(cache=True)
def assemble_z(c, x, z):
    """``z = [xi, phi, x]`` of Eq. (11) from the compensator states ``c = [xi, phi]``."""
    n_c = c.size
    z[:n_c] = c
    z[n_c:] = x


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def matvec_add(A, v, out):
    """``out += A v`` by explicit loops (any shape, zero sizes included)."""
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * v[j]
        out[i] += acc


@numba.njit(cache=True)
def nominal_output(x, y_c, C1, C2, Cc, Dc, c, v, u0):
    """Eq. (10): ``u0 = u_xi + u_phi = Cc c + Dc v`` with ``v = [C2 x, y_c - C1 x]``.

    ``c = [xi, phi]`` and ``(Cc, Dc) = ([C_xi, C_phi], blockdiag(D_xi, D_phi))``; ``v``
    is left holding the compensator inputs for :func:`propagate`.
    """
    n_l = C2.shape[0]
    v[:] = 0.0
    matvec_add(C2, x, v[:n_l])
    v[n_l:] = y_c
    for i in range(C1.shape[0]):
        for j in range(C1.shape[1]):
            v[n_l + i] -= C1[i, j] * x[j]
    u0[:] = 0.0
    matvec_add(Cc, c, u0)
    matvec_add(Dc, v, u0)


@numba.njit(cache=True)
def propagate(Ad, Bd, s, v, work):
    """``s <- Ad s + Bd v`` (zero-order-hold step), using ``work`` (len(s)) as scratch."""
    work[:] = 0.0
    matvec_add(Ad, s, work)
    matvec_add(Bd, v, work)
    s[:] = work


@numba.njit(cache=True)
def matvec(A, v, out):
    """``out = A v`` by explicit loops."""
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * v[j]
        out[i] = acc


@numba.njit(cache=True)
def controller_step(ws_rec, sig_rec, x, y_c, y_c_dot):
    """One step of the (augmented) linear controller, in place on the two records.

    Reads the measurement ``x`` (n,) and the command ``y_c``, ``y_c_dot`` (k,); leaves
    the control in ``ws.u`` (and ``ws.u_p`` with a plant-input map) and the logged
    signals in ``sig``; advances compensators, response model and weights to k+1.

    It hands plain array views of the record's fields to :func:`augmented_step`: a
    record field's type carries its shape, so anything working on the fields
    themselves would be compiled anew for every set of dimensions (seconds each).
    """
    ws = ws_rec[0]
    sig = sig_rec[0]
    sig.nn_weight_norm = augmented_step(
        x, y_c, y_c_dot,
        ws.C1[:, :], ws.C2[:, :], ws.Cc[:, :], ws.Dc[:, :], ws.Ad_c[:, :], ws.Bd_c[:, :],
        ws.c[:], ws.v[:], ws.u0[:], ws.work_c[:],
        ws.Ad_m[:, :], ws.Bd_m[:, :], ws.C_m[:, :], ws.z_m[:], ws.work_m[:], ws.z[:], ws.e[:],
        ws.has_nn, ws.learning, ws.robust, ws.xbar[:], ws.xbar_scale[:], ws.W1[:, :], ws.W2[:, :],
        ws.PB[:, :], ws.w[:], ws.sigma[:], ws.u_ad[:], ws.nu_r[:], ws.zeta[:],
        ws.gamma1, ws.gamma2, ws.lambda1, ws.lambda2, ws.k_z, ws.k_v, ws.z_bar, ws.a,
        ws.zeta_epsilon, ws.dt, ws.u[:], ws.G_x[:, :], ws.G_u[:, :], ws.u_p[:],
        sig.y_model[:], sig.u_nominal[:], sig.u_adaptive[:], sig.u_robust[:], sig.u[:],
        sig.e[:], sig.z_model[:], sig.zeta[:], sig.nn_w2[:], sig.plant_input[:])


@numba.njit(cache=True)
def augmented_step(x, y_c, y_c_dot,
                   C1, C2, Cc, Dc, Ad_c, Bd_c, c, v, u0, work_c,
                   Ad_m, Bd_m, C_m, z_m, work_m, z, e,
                   has_nn, learning, robust, xbar, xbar_scale, W1, W2, PB, w, sigma, u_ad, nu_r,
                   zeta, gamma1, gamma2, lambda1, lambda2, k_z, k_v, z_bar, a, zeta_epsilon, dt,
                   u, G_x, G_u, u_p,
                   log_y_model, log_u_nominal, log_u_adaptive, log_u_robust, log_u, log_e,
                   log_z_model, log_zeta, log_nn_w2, log_plant_input):
    """The equations of one step on the workspace's arrays (named as its fields); writes the
    ``log_*`` signals and returns ``||Z||_F`` of the step."""
    nominal_output(x, y_c, C1, C2, Cc, Dc, c, v, u0)                            # Eq. (10)
    assemble_z(c, x, z)                                                         # z = [xi, phi, x]
    for i in range(z.size):
        e[i] = z_m[i] - z[i]                                                    # Eq. (17)
    u[:] = u0
    z_norm = 0.0
    zeta_norm = 0.0
    if has_nn:
        z_norm = frobenius_norm(W1, W2)                                         # Eq. (32)
        nn_input(z, y_c, y_c_dot, u_ad, z_norm, xbar_scale, xbar)               # Assumption 4
        hidden_layer(W1, xbar, a, w, sigma)                                     # Eq. (30)
        network_output(W2, sigma, u_ad)                                         # Eq. (29)
        zeta_norm = error_projection(e, PB, zeta)                               # Eq. (33)
        if robust:
            robustifying_term(e, zeta, zeta_norm, z_norm, k_z, k_v, z_bar,      # Eq. (31)
                              zeta_epsilon, nu_r)
        for j in range(u.size):
            u[j] -= u_ad[j] - nu_r[j]                                           # Eq. (19)
    if u_p.size:
        matvec(G_x, x, u_p)                                                     # u_p = G_x x
        for i in range(u_p.size):
            for j in range(u.size):
                u_p[i] += G_u[i, j] * u[j]                                      #     + G_u u
    matvec(C_m, z_m, log_y_model)                                               # Eq. (16)
    log_u_nominal[:] = u0
    log_u_adaptive[:] = u_ad
    log_u_robust[:] = nu_r
    log_u[:] = u
    log_e[:] = e
    log_z_model[:] = z_m
    log_zeta[:] = zeta[:log_zeta.size]
    m_nn = W2.shape[1]
    for i in range(log_nn_w2.size):
        log_nn_w2[i] = W2[i // m_nn, i % m_nn]                                  # W2, row-major
    log_plant_input[:] = u_p
    if has_nn and learning:
        weight_update(W1, W2, xbar, w, sigma, zeta, zeta_norm,                  # Eq. (34)
                      gamma1, gamma2, lambda1, lambda2, a, dt)
    propagate(Ad_c, Bd_c, c, v, work_c)                                         # compensators to k+1
    propagate(Ad_m, Bd_m, z_m, y_c, work_m)                                     # Eq. (15) to k+1
    return z_norm


@numba.njit(cache=True)
def controller_step_logged(ws_rec, sig_rec, sig_flat, x, y_c, y_c_dot, k, log, c_sig):
    """:func:`controller_step` for row ``k`` of a run, its signals copied into
    ``log[k, c_sig:]``; returns whether the plant input is finite."""
    controller_step(ws_rec, sig_rec, x, y_c[k], y_c_dot[k])
    for j in range(sig_flat.size):
        log[k, c_sig + j] = sig_flat[j]
    ws = ws_rec[0]
    return all_finite(ws.u_p[:]) if ws.u_p.size else all_finite(ws.u[:])


@numba.njit(cache=True)
def all_finite(a):
    """Whether every entry of ``a`` is finite."""
    for v in a:
        if not np.isfinite(v):
            return False
    return True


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
        self._ws = np.zeros(1, dtype=workspace_dtype(n, k, nominal.C2.shape[0], nominal.n_states,
                                                     m, n_in, n_h, m_p))
        n_w2 = min(N_LOGGED_W2, (n_h + 1) * m) if nn is not None else 0
        self._sig = np.zeros(1, dtype=signals_dtype(k, m, n_z, m if nn is not None else 0, n_w2, m_p))
        self.signals = self._sig.view(np.float64)
        ws = self._ws[0]
        ws["C1"], ws["C2"], ws["Cc"], ws["Dc"] = nominal.C1, nominal.C2, nominal.Cc, nominal.Dc
        ws["Ad_c"], ws["Bd_c"] = nominal.discretize(self.dt_s)
        ws["Ad_m"], ws["Bd_m"] = response_model_zoh(model, self.dt_s)
        ws["C_m"] = model.C
        ws["dt"] = self.dt_s
        if nn is not None:
            g = nn.gains
            ws["PB"] = nn.PB
            ws["sigma"][0] = nn.hidden_bias
            ws["xbar_scale"] = scaling.vector(n_z, k, m)
            for name in ("gamma1", "gamma2", "lambda1", "lambda2", "k_z", "k_v", "z_bar",
                         "zeta_epsilon", "learning", "robust"):
                ws[name] = getattr(g, name)
            ws["a"] = g.activation_potential
            ws["has_nn"] = True
        if plant_input is not None:
            ws["G_x"], ws["G_u"] = plant_input.G_x, plant_input.G_u
        self._u_out = ws["u_p"] if m_p else ws["u"]

    # ------------------------------------------------------------ live state (views)
    def records(self) -> tuple[np.ndarray, np.ndarray]:
        """The workspace and signal records, for a compiled loop that calls
        :func:`controller_step` itself (``bench.compiled_loop``)."""
        return self._ws, self._sig

    def field(self, name: str) -> np.ndarray:
        """A read-only view of one workspace field (``"W1"``, ``"z_m"``, ``"nu_r"`` ...)."""
        view = np.asarray(self._ws[name][0]).view()
        view.flags.writeable = False
        return view

    @property
    def extra_signal_names(self) -> tuple[str, ...]:
        names: tuple[str, ...] = ()
        for field in ("e", "z_model", "zeta"):
            names += vector_names(field, self._sig.dtype[field].shape[0]) \
                if self._sig.dtype[field].shape[0] else ()
        n_w2 = self._sig.dtype["nn_w2"].shape[0]
        names += tuple(f"nn_w2_{i}" for i in range(n_w2))
        if self.plant_input is not None:
            names += vector_names(self.plant_input.name, self._sig.dtype["plant_input"].shape[0])
        return names

    def reset(self, x: np.ndarray, y_c: np.ndarray) -> None:
        ws = self._ws[0]
        ws["c"] = 0.0
        ws["z"][:ws["c"].size] = 0.0
        ws["z"][ws["c"].size:] = x
        ws["z_m"] = ws["z"]                    # same initial condition: e(0) = 0
        ws["u_ad"] = 0.0
        ws["nu_r"] = 0.0
        ws["zeta"] = 0.0
        if self.nn is not None:
            ws["W1"], ws["W2"] = self.nn.W1, self.nn.W2
        self.signals[:] = 0.0

    def update(self, x: np.ndarray, y_c: np.ndarray, y_c_dot: np.ndarray) -> np.ndarray:
        controller_step(self._ws, self._sig, x, y_c, y_c_dot)
        return self._u_out

    def update_logged(self, x, y_c, y_c_dot, k, log, columns):
        ok = controller_step_logged(self._ws, self._sig, self.signals, x, y_c, y_c_dot, k, log,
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
        return out
