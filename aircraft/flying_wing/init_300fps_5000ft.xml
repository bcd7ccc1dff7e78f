<?xml version="1.0"?>
<!-- Initial condition of scripts/flying_wing_doublet.xml: the bench's level-flight trim condition
     (JSBSimPlant._trim in bench/sim/plants/jsbsim.py, the wing mapped by bench/sim/plants/flying_wing.py) at 300 ft/s, 5000 ft. Terrain far below the flight:
     "5000 ft" is flight, not an aircraft on its gear. tests/test_flying_wing_script.py checks that
     the script's trim lands on the bench plant's trim point. -->
<initialize name="init_300fps_5000ft">
  <latitude unit="DEG"> 0.0 </latitude>
  <longitude unit="DEG"> 0.0 </longitude>
  <psi unit="DEG"> 90.0 </psi>
  <phi unit="DEG"> 0.0 </phi>
  <beta unit="DEG"> 0.0 </beta>
  <gamma unit="DEG"> 0.0 </gamma>
  <altitudeMSL unit="FT"> 5000.0 </altitudeMSL>
  <elevation unit="FT"> -5000.0 </elevation>
  <vt unit="FT/SEC"> 300.0 </vt>
  <running> -1 </running>
</initialize>
