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
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from controllers.closed_loop import ClosedLoopModel, ResponseModel, lyapunov_p
from controllers.interface import Controller, vector_names
from controllers.linear import NominalController, nominal_output, propagate
from controllers.nn_augmentation import (NeuralNetAugmentation, NNGains, frobenius_norm,
                                         initial_weights, nn_step)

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


@numba.njit(cache=True)
def assemble_z(c, x, z):
    """``z = [xi, phi, x]`` of Eq. (11) from the compensator states ``c = [xi, phi]``."""
    k = c.size
    z[:k] = c
    z[k:] = x


@numba.njit(cache=True)
def nn_input(z, y_c, y_c_dot, u_ad_prev, z_norm, scale, xbar):
    """Assumption 4: ``xbar = [1, z, y_c, y_c_dot, u_ad[k-1], ||Z||] * scale`` (in place)."""
    n_z, m = z.size, u_ad_prev.size
    xbar[0] = 1.0
    xbar[1:1 + n_z] = z
    xbar[1 + n_z] = y_c
    xbar[2 + n_z] = y_c_dot
    xbar[3 + n_z:3 + n_z + m] = u_ad_prev
    xbar[3 + n_z + m] = z_norm
    xbar *= scale


@numba.njit(cache=True)
def controller_step(x, y_c, y_c_dot,
                    C1, C2, Cc, Dc, c, v, u0, Ad_c, Bd_c, work_c,
                    Ad_m, Bd_m, C_m, z_m, yc_m, work_m, z, e, u,
                    has_nn, W1, W2, PB, g, dt, w, sigma, u_ad, nu_r, zeta, xbar, scale, n_w2,
                    signals):
    """One step of the (augmented) linear controller, in place; signals in the
    order of :attr:`AugmentedLinearController.signal_names`."""
    nominal_output(x, y_c, C1, C2, Cc, Dc, c, v, u0)                   # Eq. (10)
    assemble_z(c, x, z)                                                # z = [xi, phi, x]
    m, n_z = u.size, z.size
    for i in range(n_z):
        e[i] = z_m[i] - z[i]                                           # Eq. (17)
    u[:] = u0
    z_norm = 0.0
    if has_nn:
        z_norm = frobenius_norm(W1, W2)                                # Eq. (32)
        nn_input(z, y_c, y_c_dot, u_ad, z_norm, scale, xbar)           # Assumption 4, u_ad[k-1]
        nn_step(W1, W2, PB, e, xbar, g, dt, w, sigma, u_ad, nu_r, zeta)   # Eqs. (29)-(34)
        for k in range(m):
            u[k] -= u_ad[k] - nu_r[k]                                  # Eq. (19)
    y_m = 0.0
    for j in range(n_z):
        y_m += C_m[j] * z_m[j]                                         # Eq. (16)
    signals[0] = y_m
    signals[1:1 + m] = u0
    signals[1 + 3 * m:1 + 4 * m] = u
    signals[1 + 4 * m] = z_norm
    j = 4 * m + 2
    signals[j:j + n_z] = e
    signals[j + n_z:j + 2 * n_z] = z_m
    if has_nn:
        signals[1 + m:1 + 2 * m] = u_ad
        signals[1 + 2 * m:1 + 3 * m] = nu_r
        j += 2 * n_z
        signals[j:j + m] = zeta
        signals[j + m:j + m + n_w2] = W2.ravel()[:n_w2]
    propagate(Ad_c, Bd_c, c, v, work_c)                                # compensators to k+1
    yc_m[:] = y_c
    propagate(Ad_m, Bd_m, z_m, yc_m, work_m)                           # Eq. (15) to k+1


@numba.njit(cache=True)
def _matrix(f, ib, k):
    o, r, c = ib[3 * k], ib[3 * k + 1], ib[3 * k + 2]
    return f[o:o + r * c].reshape((r, c))


@numba.njit(cache=True)
def _vector(f, ib, k):
    o = ib[3 * k]
    return f[o:o + ib[3 * k + 1]]


@numba.njit(cache=True)
def packed_controller_step(x, y_c, y_c_dot, f, ib, has_nn, dt, n_w2):
    """:func:`controller_step` on the workspace packed by
    :meth:`AugmentedLinearController._pack_workspace` (slots in its order)."""
    M = 11              # number of matrix slots; vector slot j is slot M + j
    controller_step(x, y_c, y_c_dot,
                    _matrix(f, ib, 0), _matrix(f, ib, 1), _matrix(f, ib, 2), _matrix(f, ib, 3),
                    _vector(f, ib, M + 0), _vector(f, ib, M + 1), _vector(f, ib, M + 2),
                    _matrix(f, ib, 4), _matrix(f, ib, 5), _vector(f, ib, M + 3),
                    _matrix(f, ib, 6), _matrix(f, ib, 7), _vector(f, ib, M + 4),
                    _vector(f, ib, M + 5), _vector(f, ib, M + 6), _vector(f, ib, M + 7),
                    _vector(f, ib, M + 8), _vector(f, ib, M + 9), _vector(f, ib, M + 10),
                    has_nn, _matrix(f, ib, 8), _matrix(f, ib, 9), _matrix(f, ib, 10),
                    _vector(f, ib, M + 11), dt, _vector(f, ib, M + 12), _vector(f, ib, M + 13),
                    _vector(f, ib, M + 14), _vector(f, ib, M + 15), _vector(f, ib, M + 16),
                    _vector(f, ib, M + 17), _vector(f, ib, M + 18), n_w2, _vector(f, ib, M + 19))


class _AbsentNN:
    """Placeholder arrays for the slots of a baseline (no NN): the step never reads them."""

    def __init__(self):
        self.W1 = self.W2 = self.PB = np.zeros((1, 1))
        self._g = self.w = self.sigma = self.u_ad = self.nu_r = self.zeta = np.zeros(1)


def nn_input_size(n_z: int, n_controls: int) -> int:
    """``N_in`` of Assumption 4: bias, z, y_c, y_c_dot, u_ad (m), ||Z||."""
    return 1 + n_z + 2 + n_controls + 1


def build_adaptive_element(model: ClosedLoopModel, Q, gains: NNGains, n_hidden: int,
                           dt_s: float, seed: int, w1_scale: float) -> NeuralNetAugmentation:
    """The NN for a closed loop: ``P`` from the Lyapunov equation with ``Q``, seeded weights."""
    P = lyapunov_p(model.A_hat, Q)
    m = model.B_delta.shape[1]
    W1, W2 = initial_weights(nn_input_size(model.n_z, m), n_hidden, m, seed, w1_scale)
    return NeuralNetAugmentation(W1, W2, P @ model.B_delta, gains, dt_s)


class AugmentedLinearController(Controller):
    """Nominal linear controller + response model, with an optional NN (baseline if ``nn`` is None).

    Parameters
    ----------
    nominal : NominalController   (Eq. 10), not yet discretised
    model : ClosedLoopModel       (Eqs. 13-14) of that controller with the design plant
    dt_s : float                  controller step, s
    nn : NeuralNetAugmentation or None
    scaling : NNInputScaling
    """

    #: Names of the entries of z (for plots and logs); set by whoever builds the controller.
    z_labels: list[str] | None = None
    #: Name and unit of the control u.
    control_label: str = "u"

    def __init__(self, nominal: NominalController, model: ClosedLoopModel, dt_s: float,
                 nn: NeuralNetAugmentation | None = None, scaling: NNInputScaling = NNInputScaling()):
        self.nominal = nominal
        self.model = model
        self.dt_s = dt_s
        self.n_controls = nominal.n_controls
        nominal.discretize(dt_s)
        self.response = ResponseModel(model, dt_s)
        self.nn = nn
        n_z, m = model.n_z, self.n_controls
        self.z = np.zeros(n_z)
        self.e = np.zeros(n_z)
        self.u = np.zeros(m)
        self.signals = np.zeros(len(self.signal_names))
        if nn is not None:
            if nn.n_inputs != nn_input_size(n_z, m):
                raise ValueError(f"NN has {nn.n_inputs} inputs; Assumption 4 needs {nn_input_size(n_z, m)}")
            self.xbar = np.zeros(nn.n_inputs)
            self._scale = self._input_scale_vector(scaling, n_z, m)
        else:
            self.xbar, self._scale = np.zeros(1), np.zeros(1)
        self._pack_workspace()

    # Arrays of the compiled step, in slot order: (owner, attribute) pairs.  They are moved
    # into one buffer so that a step passes 2 arrays to numba instead of 33 (~4 us saved);
    # the owners keep working on the same memory through views.
    _MATRIX_SLOTS = (("nominal", "C1"), ("nominal", "C2"), ("nominal", "Cc"), ("nominal", "Dc"),
                     ("nominal", "Ad"), ("nominal", "Bd"), ("response", "Ad"), ("response", "Bd"),
                     ("nn", "W1"), ("nn", "W2"), ("nn", "PB"))
    _VECTOR_SLOTS = (("nominal", "c"), ("nominal", "v"), ("nominal", "u0"), ("self", "_work_c"),
                     ("self", "_C_m"), ("response", "z_m"), ("self", "_yc_m"), ("self", "_work_m"),
                     ("self", "z"), ("self", "e"), ("self", "u"), ("nn", "_g"), ("nn", "w"),
                     ("nn", "sigma"),
                     ("nn", "u_ad"), ("nn", "nu_r"), ("nn", "zeta"), ("self", "xbar"),
                     ("self", "_scale"), ("self", "signals"))

    def _pack_workspace(self) -> None:
        nom, resp = self.nominal, self.response
        self._work_c = np.zeros(nom.n_states)
        self._C_m = resp.C[0].copy()
        self._yc_m = np.zeros(resp.Bd.shape[1])
        self._work_m = np.zeros(resp.z_m.size)
        owners = {"self": self, "nominal": nom, "response": resp,
                  "nn": self.nn if self.nn is not None else _AbsentNN()}
        slots = self._MATRIX_SLOTS + self._VECTOR_SLOTS
        arrays = [np.asarray(getattr(owners[o], name), dtype=float) for o, name in slots]
        self._f = np.zeros(sum(a.size for a in arrays))
        self._ib = np.zeros(3 * len(arrays), dtype=np.int64)
        offset = 0
        for k, ((owner, name), a) in enumerate(zip(slots, arrays)):
            shape = a.shape if a.ndim == 2 else (a.size, 1)
            self._ib[3 * k:3 * k + 3] = (offset, shape[0], shape[1])
            view = self._f[offset:offset + a.size].reshape(a.shape)
            view[...] = a
            setattr(owners[owner], name, view)
            offset += a.size
        nn = self.nn
        self._flags = (nn is not None, nn.dt_s if nn is not None else 0.0,
                       min(N_LOGGED_W2, nn.W2.size) if nn is not None else 0)

    @staticmethod
    def _input_scale_vector(s: NNInputScaling, n_z: int, m: int) -> np.ndarray:
        z = np.broadcast_to(np.asarray(s.z, dtype=float), (n_z,))
        return np.concatenate([[s.bias], z, [s.y_c, s.y_c_dot], np.full(m, s.u_ad), [s.z_norm]])

    @property
    def extra_signal_names(self) -> tuple[str, ...]:
        n_z = self.model.n_z
        names = vector_names("e", n_z) + vector_names("z_model", n_z)
        if self.nn is not None:
            names += vector_names("zeta", self.n_controls)
            names += tuple(f"nn_w2_{i}" for i in range(min(N_LOGGED_W2, self.nn.W2.size)))
        return names

    def reset(self, x: np.ndarray, y_c: float) -> None:
        self.nominal.reset()
        assemble_z(self.nominal.c, x, self.z)
        self.response.reset(self.z)            # same initial condition: e(0) = 0
        if self.nn is not None:
            self.nn.reset()

    def update(self, x: np.ndarray, y_c: float, y_c_dot: float) -> np.ndarray:
        packed_controller_step(x, y_c, y_c_dot, self._f, self._ib, *self._flags)
        return self.u

    def info(self) -> dict:
        out = {
            "A_hat": self.model.A_hat.tolist(),
            "B_hat": self.model.B_hat.tolist(),
            "A_hat_eigenvalues": [str(v) for v in np.linalg.eigvals(self.model.A_hat)],
            "augmented": self.nn is not None,
        }
        if self.nn is not None:
            out["nn_inputs"] = int(self.nn.n_inputs)
            out["nn_hidden"] = int(self.nn.W1.shape[1])
        return out
