<?xml version="1.0" encoding="UTF-8"?>
<!--
  A long survey at sensor rate (issue 12): the reference instrument (paper.xml's array, errors,
  noise) at 100 Hz on a 2 km straight line, 25 000 samples 0.08 m apart (8 m/s), past ten
  dipoles 200 m apart at different depths and moments, so that the localiser works on almost
  every sample. Used to show that magtensor-eval's time grows linearly with the survey:
  tests/bench/bench_eval_survey.cpp runs the first 250, 2 500 and all 25 000 samples. Every
  choice here is the project's. Format: FORMAT.md in this folder.
-->
<scenario name="survey" array_id="1">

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
    <earth_field unit="nT" frame="NED">20000 1000 45000</earth_field>
    <!-- At x = 10 + 200 k m, y = +-5 m (the line runs at y = 30 m, z = 20 m), depths z from -10 to 40 m. -->
    <dipole>
      <position unit="m">10 5 0</position>
      <moment unit="A*m^2">4e6 0 0</moment>
    </dipole>
    <dipole>
      <position unit="m">210 -5 10</position>
      <moment unit="A*m^2">0 3e6 1e6</moment>
    </dipole>
    <dipole>
      <position unit="m">410 5 -5</position>
      <moment unit="A*m^2">2e6 -1e6 0</moment>
    </dipole>
    <dipole>
      <position unit="m">610 -5 30</position>
      <moment unit="A*m^2">1e6 1e6 2e6</moment>
    </dipole>
    <dipole>
      <position unit="m">810 5 5</position>
      <moment unit="A*m^2">-3e6 0 1e6</moment>
    </dipole>
    <dipole>
      <position unit="m">1010 -5 20</position>
      <moment unit="A*m^2">0 -2e6 -2e6</moment>
    </dipole>
    <dipole>
      <position unit="m">1210 5 -10</position>
      <moment unit="A*m^2">1.5e6 0 0</moment>
    </dipole>
    <dipole>
      <position unit="m">1410 -5 15</position>
      <moment unit="A*m^2">2e6 2e6 0</moment>
    </dipole>
    <dipole>
      <position unit="m">1610 5 0</position>
      <moment unit="A*m^2">0 0 3e6</moment>
    </dipole>
    <dipole>
      <position unit="m">1810 -5 40</position>
      <moment unit="A*m^2">3e6 1e6 -1e6</moment>
    </dipole>
  </environment>

  <noise unit="nT">0.05</noise>
  <seed>2685</seed>
  <sample_rate unit="Hz">100</sample_rate>

  <trajectory>
    <!-- Uniform-field manoeuvre (METHOD §6) more than 3 km from every target. -->
    <uniform_field_manoeuvre name="manoeuvre" samples="400" phase="calibration_manoeuvre">
      <centre unit="m">1000 3500 20</centre>
      <heading_range unit="deg">0 360</heading_range>
      <pitch_range unit="deg">-30 30</pitch_range>
      <roll_range unit="deg">-30 30</roll_range>
    </uniform_field_manoeuvre>
    <straight_pass name="line" samples="25000" phase="survey">
      <start unit="m">0 30 20</start>
      <end unit="m">1999.92 30 20</end>
      <attitude unit="deg">0 0 0</attitude>
    </straight_pass>
  </trajectory>

  <evaluation>
    <manoeuvre segment="manoeuvre"/>
    <target_window segment="line" first="0" count="50"/>
    <score segment="line" first="0" count="25000"/>
  </evaluation>
</scenario>
