<?xml version="1.0"?>
<!-- Elevator doublet on the flying wing, flown by stock JSBSim (no bench code); how to run it:
     scripts/README.md.

     Trim in level flight at 300 ft/s, 5000 ft (aircraft/flying_wing/init_300fps_5000ft.xml), then a
     +-0.03 doublet on JSBSim's stock fcs/elevator-cmd-norm (0.9 deg of elevon: 1 = the 30-deg travel,
     + = trailing edge down = nose down) through the aircraft's own second-order, rate-limited elevon
     actuator. Writes flying_wing_doublet.csv (40 Hz) in the working directory.
     tests/test_flying_wing_script.py flies it and checks it against the bench plant. -->
<runscript name="flying wing elevator doublet">
  <use aircraft="flying_wing" initialize="init_300fps_5000ft"/>
  <run start="0.0" end="20.0" dt="0.0025">

    <event name="set up">
      <description>The bench's assumptions: point-mass gravity on the model's spherical planet,
        constant mass.</description>
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="simulation/gravity-model" value="0"/>
      <set name="propulsion/fuel_freeze" value="1"/>
    </event>

    <event name="trim">
      <description>Longitudinal trim: alpha, throttle and fcs/pitch-trim-cmd-norm.</description>
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="simulation/do_simple_trim" value="0"/>
    </event>

    <event name="doublet: nose down">
      <condition> simulation/sim-time-sec ge 5.0 </condition>
      <set name="fcs/elevator-cmd-norm" value="0.03"/>
    </event>

    <event name="doublet: nose up">
      <condition> simulation/sim-time-sec ge 6.0 </condition>
      <set name="fcs/elevator-cmd-norm" value="-0.03"/>
    </event>

    <event name="doublet: centre">
      <condition> simulation/sim-time-sec ge 7.0 </condition>
      <set name="fcs/elevator-cmd-norm" value="0.0"/>
    </event>
  </run>

  <output name="flying_wing_doublet.csv" type="CSV" rate="40">
    <property> fcs/elevator-cmd-norm </property>
    <property> fcs/elevon-pos-deg </property>
    <property> aero/alpha-deg </property>
    <property> velocities/q-rad_sec </property>
    <property> velocities/vt-fps </property>
    <property> position/h-sl-ft </property>
  </output>
</runscript>
