<?xml version="1.0" encoding="UTF-8"?>
<!--
  Reference scenario: the simulation of Yu, Lü, Guo, Zhou, "Error compensation of tetrahedron
  magnetic gradiometer", Opt. Precision Eng. 22(10):2683-2690, 2014, as restated in
  METHOD.md §8. Every number below says where it comes from: "§8 Table 1", "§8" (the text of
  §8, including the values §8 fixes for what the paper leaves unstated) or "project's choice".
  Format: FORMAT.md in this folder.
-->
<scenario name="paper" array_id="1"> <!-- array_id: project's choice -->

  <!-- Right-angle tetrahedron, baseline L = 1.0 m (§2, §8): r1 at the body origin,
       r2, r3, r4 on the body x, y, z axes. Sensor errors: §8 Table 1, one row per sensor. -->
  <array>
    <sensor id="1">
      <position unit="m">0 0 0</position>                                  <!-- §8: r1 = origin -->
      <nonorthogonality unit="deg">0.174 -0.280 0.542</nonorthogonality>   <!-- §8 Table 1: psi theta phi -->
      <scale>0.001 -0.011 0.010</scale>                                    <!-- §8 Table 1: s_x s_y s_z -->
      <offset unit="nT">0.081 -0.268 0.478</offset>                        <!-- §8 Table 1: C_x C_y C_z -->
      <misalignment unit="deg">0.081 0.268 -0.478</misalignment>           <!-- §8 Table 1: alpha beta gamma -->
      <installation_error unit="mm">0 0 0</installation_error>             <!-- §8: d_1 = 0 (table gives d_i - d_1) -->
    </sensor>
    <sensor id="2">
      <position unit="m">1.0 0 0</position>                                <!-- §8: L = 1.0 m on x -->
      <nonorthogonality unit="deg">-0.234 0.382 0.232</nonorthogonality>   <!-- §8 Table 1 -->
      <scale>-0.013 0.001 0.009</scale>                                    <!-- §8 Table 1 -->
      <offset unit="nT">-0.356 0.129 0.357</offset>                        <!-- §8 Table 1 -->
      <misalignment unit="deg">0.159 -0.684 -0.456</misalignment>          <!-- §8 Table 1 -->
      <installation_error unit="mm">0.346 0.172 0.181</installation_error> <!-- §8: d_2 - d_1 -->
    </sensor>
    <sensor id="3">
      <position unit="m">0 1.0 0</position>                                <!-- §8: L = 1.0 m on y -->
      <nonorthogonality unit="deg">0.294 -0.186 -0.732</nonorthogonality>  <!-- §8 Table 1 -->
      <scale>0.010 -0.013 -0.008</scale>                                   <!-- §8 Table 1 -->
      <offset unit="nT">0.278 -0.482 -0.314</offset>                       <!-- §8 Table 1 -->
      <misalignment unit="deg">-0.239 -0.474 0.116</misalignment>          <!-- §8 Table 1 -->
      <installation_error unit="mm">0.025 0.338 0.121</installation_error> <!-- §8: d_3 - d_1 -->
    </sensor>
    <sensor id="4">
      <position unit="m">0 0 1.0</position>                                <!-- §8: L = 1.0 m on z -->
      <nonorthogonality unit="deg">0.114 0.375 0.382</nonorthogonality>    <!-- §8 Table 1 -->
      <scale>-0.012 -0.010 0.006</scale>                                   <!-- §8 Table 1 -->
      <offset unit="nT">0.463 0.265 0.105</offset>                         <!-- §8 Table 1 -->
      <misalignment unit="deg">-0.126 0.364 0.260</misalignment>           <!-- §8 Table 1 -->
      <installation_error unit="mm">-0.297 -0.480 0.332</installation_error> <!-- §8: d_4 - d_1 -->
    </sensor>
  </array>

  <!-- The +/- bounds the errors lie within (§8); identification bounds derive from them. -->
  <error_ranges>
    <nonorthogonality unit="deg">1</nonorthogonality>  <!-- §8: +/-1 deg -->
    <scale>0.02</scale>                                <!-- §8: +/-0.02 -->
    <offset unit="nT">0.5</offset>                     <!-- §8: +/-0.5 nT -->
    <misalignment unit="deg">1</misalignment>          <!-- §8: +/-1 deg -->
    <installation unit="mm">0.5</installation>         <!-- §8: +/-0.5 mm -->
  </error_ranges>

  <environment>
    <earth_field unit="nT" frame="NED">20000 1000 45000</earth_field> <!-- §8: north, east, down -->
    <dipole>
      <position unit="m">0 0 0</position>        <!-- §8: dipole at the world origin -->
      <moment unit="A*m^2">4e6 0 0</moment>      <!-- §8: m = (4x10^6, 0, 0) A m^2 -->
    </dipole>
  </environment>

  <noise unit="nT">0.05</noise>          <!-- §8: white noise 0.05 nT per axis -->
  <seed>2683</seed>                      <!-- project's choice -->
  <sample_rate unit="Hz">10</sample_rate> <!-- project's choice: the paper states no rate -->

  <trajectory>
    <!-- §6/§8: uniform-field manoeuvre, at least 400 samples (400: §8's minimum), 3 km from the
         target (§8); random headings over the full circle (§8) and +/-30 deg pitch and roll (§8).
         Centre (3000, 30, 20) m: project's choice, 3 km north of the pass. -->
    <uniform_field_manoeuvre name="manoeuvre" samples="400" phase="calibration_manoeuvre">
      <centre unit="m">3000 30 20</centre>
      <heading_range unit="deg">0 360</heading_range>
      <pitch_range unit="deg">-30 30</pitch_range>
      <roll_range unit="deg">-30 30</roll_range>
    </uniform_field_manoeuvre>

    <!-- §8: straight level pass, body axes = world axes, sensor 1 (body origin) through
         (x, 30, 20) m for x from -100 m to +100 m; 250 measurement points (§8). -->
    <straight_pass name="pass" samples="250" phase="survey">
      <start unit="m">-100 30 20</start>
      <end unit="m">100 30 20</end>
      <attitude unit="deg">0 0 0</attitude>  <!-- heading pitch roll -->
    </straight_pass>
  </trajectory>

  <!-- §8: of the 250 pass points the first 50 identify E and F, the other 200 are compensated
       and scored. The manoeuvre feeds the methods of §6 that use it. -->
  <evaluation>
    <manoeuvre segment="manoeuvre"/>
    <target_window segment="pass" first="0" count="50"/>
    <score segment="pass" first="50" count="200"/>
  </evaluation>
</scenario>
