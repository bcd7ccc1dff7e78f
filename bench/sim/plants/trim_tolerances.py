"""What a level-flight trim of a JSBSim aircraft must achieve before the bench flies it.

One set of numbers for every JSBSim plant (the flying wing and any mapped aircraft):
the residual body accelerations JSBSim's trim must reach, how close to an end stop a
trimmed control may sit, and the terrain set under every trim.
"""

from __future__ import annotations

#: Residual body accelerations accepted after trim (JSBSim's own trim tolerances).
TRIM_TOL_UDOT_FT_S2 = 1e-3
TRIM_TOL_WDOT_FT_S2 = 1e-3
TRIM_TOL_QDOT_RAD_S2 = 1e-4
#: A trim with a control this close to its end stop is refused (saturated), as a fraction of travel.
TRIM_SATURATION_MARGIN = 1e-3
#: Terrain elevation set for every trim, ft: far below the lowest altitude flown, so that
#: "h = 0 ft" is flight at sea-level air density, not an aircraft sitting on its gear.
TERRAIN_ELEVATION_FT = -5000.0
#: Height above that terrain, ft, below which every JSBSim run has flown into it (a departure of
#: its own, whatever the scenario's bounds) and below which no trim is flown: the gear of the
#: stock models sits within a few feet of their CG, and a run that got lower would go on as
#: ground reactions on the gear, reported as whatever bound they then break (a q spike).
TERRAIN_CLEARANCE_FT = 100.0
