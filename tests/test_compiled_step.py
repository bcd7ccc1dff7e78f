"""The compiled controller step equals the plain-numpy reference (controllers/reference.py)
to rounding, on random inputs, for several dimensions and every adaptive law and option.

The reference builds the NN's Assumption 4 input vector and the MRAC regressors itself, so
dropping or reordering an entry (y_c_dot, the delayed u_ad, ||Z||, the bias) in the compiled
step fails here."""

import numpy as np
import pytest

from controllers.adaptive.interface import AdaptiveDesign
from controllers.adaptive.l1 import L1, Adaptation, L1Gains, LowPass
from controllers.adaptive.mrac import MRAC, MRACGains, Projection, Regressor
from controllers.adaptive.sharma_calise import NNGains, NNInputScaling, SharmaCaliseNN, nn_input_size
from controllers.augmented import AugmentedLinearController, PlantInputMap
from controllers.closed_loop import assemble_closed_loop
from controllers.linear import NominalController, StateSpaceCompensator
from controllers.reference import ReferenceController, ReferenceL1, ReferenceMRAC, ReferenceNN

# (n, k, l, m, p, q, N_h): plant states, commands, inner measurements, controls,
# inner/outer compensator states, hidden neurons.  The first is the paper's examples' shape.
DIMENSIONS = [(2, 1, 2, 1, 0, 1, 10), (3, 2, 3, 2, 1, 2, 5), (4, 2, 1, 3, 2, 1, 3), (1, 1, 1, 1, 0, 0, 1)]
GAINS = NNGains(gamma1=3.0, gamma2=7.0, lambda1=0.05, lambda2=0.02, k_z=0.4, k_v=1.3, z_bar=2.0,
                activation_potential=0.8)
NN_VARIANTS = {"exact sign": {}, "smoothed sign": {"zeta_epsilon": 0.05},
               "learning off": {"learning": False}, "robust off": {"robust": False}}
# gamma large enough that Theta reaches the projection bound within the run
MRAC_VARIANTS = {"plain": {}, "projection": {"projection": Projection(0.05, 0.2)},
                 "sigma": {"sigma": 0.7}, "e-modification": {"e_modification": 2.0},
                 "dead zone": {"dead_zone": 0.6},
                 "all": {"projection": Projection(0.08, 0.5), "sigma": 0.3, "e_modification": 0.5,
                         "dead_zone": 0.2}}
REGRESSORS = ("states", "states_and_command", "rbf", "nn_features", "monomials")
L1_VARIANTS = {"piecewise constant, order 1": L1Gains(LowPass(20.0)),
               "piecewise constant, order 3": L1Gains(LowPass(35.0, order=3)),
               "gradient": L1Gains(LowPass(15.0, order=2), Adaptation("gradient", gamma=30.0)),
               "gradient, projection": L1Gains(LowPass(15.0), Adaptation("gradient", gamma=300.0,
                                                                         bound=0.05, tolerance=0.3))}
STEPS = 40


def _loop(dims, rng):
    n, k, l, m, p, q, n_h = dims
    r = lambda *shape: rng.normal(scale=0.4, size=shape)  # noqa: E731
    A, B, C1, C2 = r(n, n), r(n, m), r(k, n), r(l, n)
    inner = (r(p, p), r(p, l), r(m, p), r(m, l))
    outer = (r(q, q), r(q, k), r(m, q), r(m, k))
    inner_c, outer_c = StateSpaceCompensator(*inner), StateSpaceCompensator(*outer)
    model = assemble_closed_loop(A, B, C1, C2, inner_c, outer_c)
    n_z = p + q + n
    L = r(n_z, n_z)
    P = L @ L.T + np.eye(n_z)         # any symmetric positive-definite P: the step only uses P B
    design = AdaptiveDesign(model, np.eye(n_z), P, 0.01)
    return (A, B, C1, C2, inner, outer), inner_c, outer_c, model, design


def _pair(dims, seed, law_kind, variant, regressor, with_map):
    n, k, l, m, p, q, n_h = dims
    rng = np.random.default_rng(seed)
    r = lambda *shape: rng.normal(scale=0.4, size=shape)  # noqa: E731
    mats, inner_c, outer_c, model, design = _loop(dims, rng)
    n_z = model.n_z
    if law_kind == "nn":
        W1, W2 = r(nn_input_size(n_z, k, m), n_h), r(n_h + 1, m)
        gains = NNGains(**{**GAINS.__dict__, **NN_VARIANTS[variant]})
        s = dict(bias=0.9, z=tuple(rng.uniform(0.5, 2.0, n_z)), y_c=1.7, y_c_dot=0.6, u_ad=1.4,
                 z_norm=0.3)
        # Assumption 4 order, written here independently of the controller code.
        scale = np.concatenate([[s["bias"]], s["z"], [s["y_c"]] * k, [s["y_c_dot"]] * k,
                                [s["u_ad"]] * m, [s["z_norm"]]])
        law = SharmaCaliseNN(design, gains, W1, W2, NNInputScaling(**s), hidden_bias=1.1)
        ref_law = ReferenceNN(W1, W2, design.P @ model.B_delta, gains, scale, 1.1, 0.01)
    elif law_kind == "l1":
        gains = L1_VARIANTS[variant]
        law = L1(design, gains)
        ref_law = ReferenceL1(mats_hat(mats), mats_hat(mats, "B_hat"), model.B_delta, design.P,
                              gains, 0.01)
    else:
        gains = MRACGains(gamma=40.0, **MRAC_VARIANTS[variant])
        if regressor == "states":
            reg, phi = Regressor("states"), lambda z, y_c: np.concatenate([z, [1.0]])
            n_phi = n_z + 1
        elif regressor == "states_and_command":
            reg, phi = Regressor("states_and_command"), lambda z, y_c: np.concatenate([z, y_c, [1.0]])
            n_phi = n_z + k + 1
        elif regressor == "rbf":
            centres, width = r(3, n_z), 0.7
            reg = Regressor("rbf", centres=centres, width=width)
            phi = lambda z, y_c: np.concatenate([np.exp(-np.sum((z - centres) ** 2, axis=1)  # noqa: E731
                                                   / (2 * width ** 2)), [1.0]])
            n_phi = 4
        elif regressor == "monomials":
            E, A = rng.integers(0, 3, size=(4, n_z)), rng.integers(0, 2, size=(4, n_z))
            reg = Regressor("monomials", exponents=np.hstack([E, A]))
            phi = lambda z, y_c: np.concatenate([[np.prod(z ** e * np.abs(z) ** a)  # noqa: E731
                                                  for e, a in zip(E, A)], [1.0]])
            n_phi = 5
        else:
            W1 = r(n_z + 1, n_h)
            reg = Regressor("nn_features", W1=W1, activation_potential=0.9, hidden_bias=1.2)
            phi = lambda z, y_c: np.concatenate([[1.2], 1 / (1 + np.exp(-0.9 * W1.T @ np.concatenate(  # noqa: E731
                [[1.0], z])))])
            n_phi = n_h + 1
        Theta0 = r(n_phi, m) * 0.01
        law = MRAC(design, gains, reg, Theta0)
        ref_law = ReferenceMRAC(design.P @ model.B_delta, gains, phi, Theta0, 0.01)
    G_x, G_u = (r(2, n), r(2, m)) if with_map else (None, None)
    compiled = AugmentedLinearController(
        NominalController(mats[2], mats[3], inner_c, outer_c), model, 0.01, law,
        plant_input=PlantInputMap(G_x, G_u, "u_p") if with_map else None)
    reference = ReferenceController(*mats, 0.01, ref_law, G_x, G_u)
    inputs = [(r(n), r(k), r(k)) for _ in range(STEPS)]
    return compiled, reference, inputs


def mats_hat(mats, which="A_hat"):
    """A_hat or B_hat of Eq. (11) as the reference assembles it (not the code under test)."""
    return getattr(ReferenceController(*mats, 0.01), which)


def _expected_signals(sig, u_plant, with_map):
    parts = [sig["y_m"], sig["u0"], sig["u_ad"], sig["u_r"], sig["u"], sig["law"], sig["e"],
             sig["z_m"]]
    return np.concatenate(parts + ([u_plant] if with_map else []))


def _fly_both(compiled, reference, inputs):
    x0 = inputs[0][0]
    compiled.reset(x0, inputs[0][1])
    reference.reset(x0)
    for x, y_c, y_c_dot in inputs:
        u = compiled.update(x, y_c, y_c_dot)
        u_ref, sig = reference.step(x, y_c, y_c_dot)
        np.testing.assert_allclose(u, u_ref, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(compiled.signals,
                                   _expected_signals(sig, u_ref, reference.G_x is not None),
                                   rtol=1e-10, atol=1e-12)


DIM_IDS = lambda d: "n%d k%d l%d m%d p%d q%d h%d" % d  # noqa: E731


@pytest.mark.parametrize("dims", DIMENSIONS, ids=DIM_IDS)
@pytest.mark.parametrize("variant", list(NN_VARIANTS))
def test_nn_step_equals_the_reference(dims, variant):
    compiled, reference, inputs = _pair(dims, sum(dims), "nn", variant, None, dims[0] > 2)
    W2_start = compiled.field("W2").copy()
    _fly_both(compiled, reference, inputs)
    np.testing.assert_allclose(compiled.field("W1"), reference.law.W1, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(compiled.field("W2"), reference.law.W2, rtol=1e-10, atol=1e-12)
    moved = np.abs(compiled.field("W2") - W2_start).max()
    assert (moved == 0.0) if variant == "learning off" else (moved > 1e-6)
    seen = np.array(reference.law.v_seen)             # the hidden layer's range, as the law reports it
    np.testing.assert_allclose(compiled.field("v_min"), seen.min(axis=0), rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(compiled.field("v_max"), seen.max(axis=0), rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize("dims", DIMENSIONS, ids=DIM_IDS)
@pytest.mark.parametrize("regressor", REGRESSORS)
@pytest.mark.parametrize("variant", list(MRAC_VARIANTS))
def test_mrac_step_equals_the_reference(dims, regressor, variant):
    compiled, reference, inputs = _pair(dims, sum(dims) + 7, "mrac", variant, regressor, dims[0] > 2)
    Theta_start = compiled.field("Theta").copy()
    _fly_both(compiled, reference, inputs)
    np.testing.assert_allclose(compiled.field("Theta"), reference.law.Theta, rtol=1e-10, atol=1e-12)
    assert np.abs(compiled.field("Theta") - Theta_start).max() > 1e-6    # it adapted


@pytest.mark.parametrize("dims", DIMENSIONS, ids=DIM_IDS)
@pytest.mark.parametrize("variant", list(L1_VARIANTS))
def test_l1_step_equals_the_reference(dims, variant):
    compiled, reference, inputs = _pair(dims, sum(dims) + 11, "l1", variant, None, dims[0] > 2)
    _fly_both(compiled, reference, inputs)
    np.testing.assert_allclose(compiled.field("sigma_hat"), reference.law.sigma, rtol=1e-9,
                               atol=1e-12)
    assert np.abs(compiled.field("x_f")).max() > 1e-6     # the filter moved: it adapted


def test_the_baseline_step_equals_the_reference():
    dims = DIMENSIONS[1]
    rng = np.random.default_rng(3)
    mats, inner_c, outer_c, model, _ = _loop(dims, rng)
    compiled = AugmentedLinearController(NominalController(mats[2], mats[3], inner_c, outer_c),
                                         model, 0.01)
    reference = ReferenceController(*mats, 0.01)
    inputs = [(rng.normal(size=dims[0]), rng.normal(size=dims[1]), rng.normal(size=dims[1]))
              for _ in range(STEPS)]
    _fly_both(compiled, reference, inputs)
    assert compiled.signal_names[:2] == ("y_model_0", "y_model_1")
    assert not any(name.startswith(("nn_", "mrac_")) for name in compiled.signal_names)
