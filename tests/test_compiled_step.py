"""The compiled controller step equals the plain-numpy reference (controllers/reference.py)
to rounding, on random inputs, for several dimensions.

The reference builds the Assumption 4 input vector itself, so dropping or reordering an
entry of xbar (y_c_dot, the delayed u_ad, ||Z||) in the compiled step fails here."""

import numpy as np
import pytest

from controllers.augmented import (AugmentedLinearController, NNInputScaling, PlantInputMap,
                                   nn_input_size)
from controllers.closed_loop import assemble_closed_loop
from controllers.linear import NominalController, StateSpaceCompensator
from controllers.nn_augmentation import NeuralNetAugmentation, NNGains
from controllers.reference import ReferenceController

# (n, k, l, m, p, q, N_h): plant states, commands, inner measurements, controls,
# inner/outer compensator states, hidden neurons.  The first is the paper's examples' shape.
DIMENSIONS = [(2, 1, 2, 1, 0, 1, 10), (3, 2, 3, 2, 1, 2, 5), (4, 2, 1, 3, 2, 1, 3), (1, 1, 1, 1, 0, 0, 1)]
GAINS = NNGains(gamma1=3.0, gamma2=7.0, lambda1=0.05, lambda2=0.02, k_z=0.4, k_v=1.3, z_bar=2.0,
                activation_potential=0.8)
VARIANTS = {"exact sign": {}, "smoothed sign": {"zeta_epsilon": 0.05},
            "learning off": {"learning": False}, "robust off": {"robust": False}}
STEPS = 40


def _case(dims, seed, variant, with_map):
    n, k, l, m, p, q, n_h = dims
    rng = np.random.default_rng(seed)
    r = lambda *shape: rng.normal(scale=0.4, size=shape)  # noqa: E731
    A, B, C1, C2 = r(n, n), r(n, m), r(k, n), r(l, n)
    inner = (r(p, p), r(p, l), r(m, p), r(m, l))
    outer = (r(q, q), r(q, k), r(m, q), r(m, k))
    n_z = p + q + n
    n_in = nn_input_size(n_z, k, m)
    W1, W2, PB = r(n_in, n_h), r(n_h + 1, m), r(n_z, m)
    gains = NNGains(**{**GAINS.__dict__, **VARIANTS[variant]})
    s = dict(bias=0.9, z=tuple(rng.uniform(0.5, 2.0, n_z)), y_c=1.7, y_c_dot=0.6, u_ad=1.4, z_norm=0.3)
    # Assumption 4 order, written here independently of the controller code.
    scale = np.concatenate([[s["bias"]], s["z"], [s["y_c"]] * k, [s["y_c_dot"]] * k, [s["u_ad"]] * m,
                            [s["z_norm"]]])
    G_x, G_u = (r(2, n), r(2, m)) if with_map else (None, None)

    inner_c, outer_c = StateSpaceCompensator(*inner), StateSpaceCompensator(*outer)
    model = assemble_closed_loop(A, B, C1, C2, inner_c, outer_c)
    compiled = AugmentedLinearController(
        NominalController(C1, C2, inner_c, outer_c), model, 0.01,
        NeuralNetAugmentation(W1, W2, PB, gains, hidden_bias=1.1), NNInputScaling(**s),
        plant_input=PlantInputMap(G_x, G_u, "u_p") if with_map else None)
    reference = ReferenceController(A, B, C1, C2, inner, outer, 0.01,
                                    {"W1": W1, "W2": W2, "PB": PB, "gains": gains, "scale": scale,
                                     "hidden_bias": 1.1}, G_x, G_u)
    inputs = [(r(n), r(k), r(k)) for _ in range(STEPS)]
    return compiled, reference, inputs


def _expected_signals(sig, u_plant, n_w2, with_map):
    parts = [sig["y_m"], sig["u0"], sig["u_ad"], sig["nu_r"], sig["u"], [sig["Z_norm"]], sig["e"],
             sig["z_m"], sig["zeta"], sig["W2"].ravel()[:n_w2]]
    return np.concatenate(parts + ([u_plant] if with_map else []))


@pytest.mark.parametrize("dims", DIMENSIONS, ids=lambda d: "n%d k%d l%d m%d p%d q%d h%d" % d)
@pytest.mark.parametrize("variant", list(VARIANTS))
def test_compiled_step_equals_the_reference(dims, variant):
    with_map = dims[0] > 2
    compiled, reference, inputs = _case(dims, seed=sum(dims), variant=variant, with_map=with_map)
    x0 = inputs[0][0]
    compiled.reset(x0, inputs[0][1])
    reference.reset(x0)
    n_w2 = sum(1 for s in compiled.signal_names if s.startswith("nn_w2_"))
    W2_start = compiled.field("W2").copy()
    for x, y_c, y_c_dot in inputs:
        u = compiled.update(x, y_c, y_c_dot)
        u_ref, sig = reference.step(x, y_c, y_c_dot)
        np.testing.assert_allclose(u, u_ref, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(compiled.signals, _expected_signals(sig, u_ref, n_w2, with_map),
                                   rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(compiled.field("W1"), reference.W1, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(compiled.field("W2"), reference.W2, rtol=1e-10, atol=1e-12)
    moved = np.abs(compiled.field("W2") - W2_start).max()
    assert (moved == 0.0) if variant == "learning off" else (moved > 1e-6)
