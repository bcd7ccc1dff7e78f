"""The compiled side of the seam: one switch on the law flying.

:func:`adaptive_step` calls the compiled step of the law whose
:attr:`~controllers.adaptive.interface.AdaptiveLaw.law_id` it is given.  Every law's step
has the one signature::

    step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig)

(``lws``/``llay`` the law's buffer and layout table; ``u_ad``, ``u_r`` (m,) and ``lsig``
written in place).  A switch rather than a compiled function handed in as an argument:
numba does not cache a function that takes another one (it compiles it again in every
process) and dispatches such a call an order of magnitude slower.  Adding a law is its
module plus one branch here.
"""

from __future__ import annotations

import numba

from controllers.adaptive import integral_bias, l1, mrac, sharma_calise
from controllers.adaptive.interface import NO_LAW   # noqa: F401  (the baseline's id, re-exported)


@numba.njit(cache=True, inline="always")
def adaptive_step(law_id, lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig):
    """``u_ad`` and ``u_r`` of Eq. (19) from the law ``law_id`` (both 0 for :data:`NO_LAW`).

    Raises
    ------
    ValueError
        For a ``law_id`` with no branch here: a law whose step is missing would otherwise fly
        as the baseline (``u_ad = 0``) and be reported as flown.
    """
    if law_id == sharma_calise.LAW_ID:
        sharma_calise.step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig)
    elif law_id == mrac.LAW_ID:
        mrac.step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig)
    elif law_id == l1.LAW_ID:
        l1.step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig)
    elif law_id == integral_bias.LAW_ID:
        integral_bias.step(lws, llay, e, z, y_c, y_c_dot, u0, dt, u_ad, u_r, lsig)
    elif law_id != NO_LAW:
        raise ValueError("controllers.adaptive.dispatch.adaptive_step has no branch for this law's "
                         "law_id: add the law's compiled step there (docs/architecture.md)")
