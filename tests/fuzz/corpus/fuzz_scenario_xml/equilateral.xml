<?xml version="1.0" encoding="UTF-8"?>
<!--
  Second scenario (project's choice throughout): a regular tetrahedron of 0.6 m edges, sensor
  errors of the size of METHOD §8 but with other values, another Earth field direction, and a
  curved survey past one dipole. It exercises a non-right-angle geometry (A is not L*I) and a
  path whose heading changes. Format: FORMAT.md in this folder.
-->
<scenario name="equilateral" array_id="2">

  <!-- Regular tetrahedron, all six edges 0.6 m: r1 at the origin, r2 on x, r3 in the x-y
       plane, r4 above the centroid of r1 r2 r3 (z down, so "above" is +z here).
       r3 = (a/2, a*sqrt(3)/2, 0), r4 = (a/2, a*sqrt(3)/6, a*sqrt(2/3)) with a = 0.6 m.
       Errors: project's choice, within the §8 ranges below. -->
  <array>
    <sensor id="1">
      <position unit="m">0 0 0</position>
      <nonorthogonality unit="deg">-0.312 0.145 0.407</nonorthogonality>
      <scale>0.004 0.008 -0.015</scale>
      <offset unit="nT">-0.212 0.391 0.054</offset>
      <misalignment unit="deg">0.330 -0.127 0.512</misalignment>
      <installation_error unit="mm">0.120 -0.050 0.210</installation_error>
    </sensor>
    <sensor id="2">
      <position unit="m">0.6 0 0</position>
      <nonorthogonality unit="deg">0.451 -0.093 -0.266</nonorthogonality>
      <scale>-0.007 0.012 0.003</scale>
      <offset unit="nT">0.417 -0.145 -0.288</offset>
      <misalignment unit="deg">-0.405 0.221 0.078</misalignment>
      <installation_error unit="mm">-0.210 0.305 -0.118</installation_error>
    </sensor>
    <sensor id="3">
      <position unit="m">0.3 0.5196152422706632 0</position>
      <nonorthogonality unit="deg">-0.128 0.604 0.219</nonorthogonality>
      <scale>0.014 -0.005 0.011</scale>
      <offset unit="nT">-0.063 0.236 0.449</offset>
      <misalignment unit="deg">0.192 0.547 -0.333</misalignment>
      <installation_error unit="mm">0.402 -0.155 0.063</installation_error>
    </sensor>
    <sensor id="4">
      <position unit="m">0.3 0.1732050807568877 0.4898979485566356</position>
      <nonorthogonality unit="deg">0.366 -0.421 -0.158</nonorthogonality>
      <scale>-0.009 -0.016 0.002</scale>
      <offset unit="nT">0.325 0.472 -0.181</offset>
      <misalignment unit="deg">-0.268 -0.119 0.431</misalignment>
      <installation_error unit="mm">-0.087 0.244 -0.371</installation_error>
    </sensor>
  </array>

  <!-- Same bounds as the reference scenario (§8). -->
  <error_ranges>
    <nonorthogonality unit="deg">1</nonorthogonality>
    <scale>0.02</scale>
    <offset unit="nT">0.5</offset>
    <misalignment unit="deg">1</misalignment>
    <installation unit="mm">0.5</installation>
  </error_ranges>

  <environment>
    <!-- A southern-hemisphere field: the vertical component points up (negative down). -->
    <earth_field unit="nT" frame="NED">24000 -3500 -20000</earth_field>
    <dipole>
      <position unit="m">0 0 30</position>              <!-- 20 m below the survey depth -->
      <moment unit="A*m^2">1.5e6 -2.0e6 2.5e6</moment>
    </dipole>
  </environment>

  <noise unit="nT">0.05</noise>
  <seed>6061</seed>
  <sample_rate unit="Hz">10</sample_rate>

  <trajectory>
    <!-- About 3.5 km from the dipole: its gradient there is ~1e-5 nT/m, below the noise. -->
    <uniform_field_manoeuvre name="manoeuvre" samples="400" phase="calibration_manoeuvre">
      <centre unit="m">-2500 2500 10</centre>
      <heading_range unit="deg">0 360</heading_range>
      <pitch_range unit="deg">-30 30</pitch_range>
      <roll_range unit="deg">-40 40</roll_range>
    </uniform_field_manoeuvre>

    <!-- A turn at 10 m depth along a 100 m radius arc centred on (0, -130) m, chords every
         12.5 deg: the range to the dipole falls from 103 m to 36 m (closest, at (0, -30, 10))
         and rises again; the heading follows the tangent from 50 deg to -50 deg, banked 5 deg
         to port while turning. -->
    <waypoints name="arc" samples="250" phase="survey">
      <waypoint><position unit="m">-76.604 -65.721 10</position><attitude unit="deg">50 0 0</attitude></waypoint>
      <waypoint><position unit="m">-60.876 -50.665 10</position><attitude unit="deg">37.5 0 -5</attitude></waypoint>
      <waypoint><position unit="m">-42.262 -39.369 10</position><attitude unit="deg">25 0 -5</attitude></waypoint>
      <waypoint><position unit="m">-21.644 -32.370 10</position><attitude unit="deg">12.5 0 -5</attitude></waypoint>
      <waypoint><position unit="m">0 -30 10</position><attitude unit="deg">0 0 -5</attitude></waypoint>
      <waypoint><position unit="m">21.644 -32.370 10</position><attitude unit="deg">-12.5 0 -5</attitude></waypoint>
      <waypoint><position unit="m">42.262 -39.369 10</position><attitude unit="deg">-25 0 -5</attitude></waypoint>
      <waypoint><position unit="m">60.876 -50.665 10</position><attitude unit="deg">-37.5 0 -5</attitude></waypoint>
      <waypoint><position unit="m">76.604 -65.721 10</position><attitude unit="deg">-50 0 0</attitude></waypoint>
    </waypoints>
  </trajectory>

  <!-- As in the reference scenario: first 50 survey samples identify, the other 200 are scored. -->
  <evaluation>
    <manoeuvre segment="manoeuvre"/>
    <target_window segment="arc" first="0" count="50"/>
    <score segment="arc" first="50" count="200"/>
  </evaluation>
</scenario>
