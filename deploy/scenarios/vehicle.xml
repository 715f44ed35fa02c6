<?xml version="1.0" encoding="UTF-8"?>
<!--
  Vehicle scenario (METHOD §10; project's choice throughout unless marked): the §8 sensor errors
  on a right-angle tetrahedron of 0.5 m baseline, carried by a magnetic vehicle (three body-fixed
  sources with permanent, induced and eddy-current moments), noise 0.1 nT. The vehicle calibrates
  with a 10-minute continuous manoeuvre far from any target, then runs a sinuous survey at 2 m/s
  past one dipole, turning at up to about 6 deg/s. Format: FORMAT.md in this folder.
-->
<scenario name="vehicle" array_id="3">

  <!-- §8 Table 1 errors and installation-centre errors; baseline L = 0.5 m. -->
  <array>
    <sensor id="1">
      <position unit="m">0 0 0</position>
      <nonorthogonality unit="deg">0.174 -0.280 0.542</nonorthogonality>
      <scale>0.001 -0.011 0.010</scale>
      <offset unit="nT">0.081 -0.268 0.478</offset>
      <misalignment unit="deg">0.081 0.268 -0.478</misalignment>
      <installation_error unit="mm">0 0 0</installation_error>
    </sensor>
    <sensor id="2">
      <position unit="m">0.5 0 0</position>
      <nonorthogonality unit="deg">-0.234 0.382 0.232</nonorthogonality>
      <scale>-0.013 0.001 0.009</scale>
      <offset unit="nT">-0.356 0.129 0.357</offset>
      <misalignment unit="deg">0.159 -0.684 -0.456</misalignment>
      <installation_error unit="mm">0.346 0.172 0.181</installation_error>
    </sensor>
    <sensor id="3">
      <position unit="m">0 0.5 0</position>
      <nonorthogonality unit="deg">0.294 -0.186 -0.732</nonorthogonality>
      <scale>0.010 -0.013 -0.008</scale>
      <offset unit="nT">0.278 -0.482 -0.314</offset>
      <misalignment unit="deg">-0.239 -0.474 0.116</misalignment>
      <installation_error unit="mm">0.025 0.338 0.121</installation_error>
    </sensor>
    <sensor id="4">
      <position unit="m">0 0 0.5</position>
      <nonorthogonality unit="deg">0.114 0.375 0.382</nonorthogonality>
      <scale>-0.012 -0.010 0.006</scale>
      <offset unit="nT">0.463 0.265 0.105</offset>
      <misalignment unit="deg">-0.126 0.364 0.260</misalignment>
      <installation_error unit="mm">-0.297 -0.480 0.332</installation_error>
    </sensor>
  </array>

  <error_ranges>
    <nonorthogonality unit="deg">1</nonorthogonality>
    <scale>0.02</scale>
    <offset unit="nT">0.5</offset>
    <misalignment unit="deg">1</misalignment>
    <installation unit="mm">0.5</installation>
  </error_ranges>

  <environment>
    <earth_field unit="nT" frame="NED">20000 1000 45000</earth_field>  <!-- §8 -->
    <dipole>
      <position unit="m">0 0 40</position>              <!-- 30 m below the survey depth -->
      <moment unit="A*m^2">4e5 -2e5 3e5</moment>
    </dipole>
  </environment>

  <!-- The vehicle (body frame: x forward, y starboard, z down; sensor 1 at the origin). Sizes
       chosen for a small UUV: a few hundred nT at the sensors, 100-300 nT/m of vehicle gradient
       across the array, several nT of eddy field during 10 deg/s turns (measured figures: the
       METHOD §10 table). -->
  <vehicle>
    <source>  <!-- aft: thruster motor and hull section behind the array -->
      <position unit="m">-2.0 0.1 0.4</position>
      <permanent unit="A*m^2">9.0 -3.5 4.5</permanent>
      <induced unit="A*m^2/nT">1.1e-4 5e-6 -2e-6  5e-6 5e-5 2e-6  -2e-6 2e-6 5e-5</induced>
      <eddy unit="A*m^2*s/nT">8e-6 0 0  0 3e-5 2e-6  0 2e-6 3e-5</eddy>
    </source>
    <source>  <!-- battery pack below and behind -->
      <position unit="m">-0.8 -0.3 0.9</position>
      <permanent unit="A*m^2">-0.25 0.15 0.3</permanent>
      <induced unit="A*m^2/nT">3e-6 0 0  0 2e-6 0  0 0 4e-6</induced>
      <eddy unit="A*m^2*s/nT">1.5e-6 0 0  0 1.5e-6 0  0 0 1e-6</eddy>
    </source>
    <source>  <!-- forward pressure-housing end cap -->
      <position unit="m">1.2 0.5 -0.2</position>
      <permanent unit="A*m^2">0.1 -0.08 0.04</permanent>
      <induced unit="A*m^2/nT">1e-6 0 0  0 1e-6 0  0 0 1e-6</induced>
      <eddy unit="A*m^2*s/nT">5e-7 0 0  0 1.5e-6 0  0 0 1.5e-6</eddy>
    </source>
  </vehicle>

  <noise unit="nT">0.1</noise>
  <seed>1313</seed>
  <sample_rate unit="Hz">10</sample_rate>

  <trajectory>
    <!-- §10: 10 minutes (6000 samples at 10 Hz) 3 km from the target: heading swept +/-180 deg
         with a 113 s period (peak turn rate 10.0 deg/s), pitch +/-20 deg (37 s period, peak
         3.4 deg/s), roll +/-20 deg (23 s period, peak 5.5 deg/s). -->
    <continuous_manoeuvre name="manoeuvre" samples="6000" phase="calibration_manoeuvre">
      <centre unit="m">3000 0 10</centre>
      <heading unit="deg">0 180</heading>
      <heading_period unit="s">113</heading_period>
      <pitch_amplitude unit="deg">20</pitch_amplitude>
      <pitch_period unit="s">37</pitch_period>
      <roll_amplitude unit="deg">20</roll_amplitude>
      <roll_period unit="s">23</roll_period>
    </continuous_manoeuvre>

    <!-- A sinuous survey at 10 m depth past the dipole: 205 m at 2 m/s (1025 samples); the
         heading swings between 0 and +/-38.66 deg every 6.4 s (about 6 deg/s), banking 8 deg. -->
    <waypoints name="survey" samples="1025" phase="survey">
      <waypoint><position unit="m">-80 8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
      <waypoint><position unit="m">-70 0 10</position><attitude unit="deg">-38.66 0 -8</attitude></waypoint>
      <waypoint><position unit="m">-60 -8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
      <waypoint><position unit="m">-50 0 10</position><attitude unit="deg">38.66 0 8</attitude></waypoint>
      <waypoint><position unit="m">-40 8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
      <waypoint><position unit="m">-30 0 10</position><attitude unit="deg">-38.66 0 -8</attitude></waypoint>
      <waypoint><position unit="m">-20 -8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
      <waypoint><position unit="m">-10 0 10</position><attitude unit="deg">38.66 0 8</attitude></waypoint>
      <waypoint><position unit="m">0 8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
      <waypoint><position unit="m">10 0 10</position><attitude unit="deg">-38.66 0 -8</attitude></waypoint>
      <waypoint><position unit="m">20 -8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
      <waypoint><position unit="m">30 0 10</position><attitude unit="deg">38.66 0 8</attitude></waypoint>
      <waypoint><position unit="m">40 8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
      <waypoint><position unit="m">50 0 10</position><attitude unit="deg">-38.66 0 -8</attitude></waypoint>
      <waypoint><position unit="m">60 -8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
      <waypoint><position unit="m">70 0 10</position><attitude unit="deg">38.66 0 8</attitude></waypoint>
      <waypoint><position unit="m">80 8 10</position><attitude unit="deg">0.00 0 0</attitude></waypoint>
    </waypoints>
  </trajectory>

  <evaluation>
    <manoeuvre segment="manoeuvre"/>
    <target_window segment="survey" first="0" count="100"/>
    <score segment="survey" first="100" count="925"/>
  </evaluation>
</scenario>
