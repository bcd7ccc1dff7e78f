"""Adaptive laws behind one seam (:mod:`controllers.adaptive.interface`).

=====================  ==========================================  ===========================
law                    module                                      source
=====================  ==========================================  ===========================
``sharma_calise_nn``   :mod:`controllers.adaptive.sharma_calise`   the paper, Eqs. (29)-(34)
``mrac``               :mod:`controllers.adaptive.mrac`            Lavretsky & Wise (2013)
``l1``                 :mod:`controllers.adaptive.l1`              Hovakimyan & Cao (2010)
=====================  ==========================================  ===========================

A new law is one module here (its layout, its compiled ``step``, an
:class:`~controllers.adaptive.interface.AdaptiveLaw` subclass) plus one branch in
:mod:`controllers.adaptive.dispatch` and one section in the scenario schema.
"""
