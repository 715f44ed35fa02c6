<?xml version="1.0" encoding="UTF-8"?>
<!--
  Several targets along one survey line (issue 12): the reference instrument (paper.xml's
  array, errors, noise and manoeuvre) on a 1.6 km straight line past five dipoles at different
  depths and moments. Three stand alone (about 350 m apart, their anomalies do not touch); the
  last two are 15 m apart, so their fields overlap and no single dipole explains them: the
  localiser must flag them, not report one confident wrong position. Every choice here is the
  project's. Format: FORMAT.md in this folder.
-->
<scenario name="targets" array_id="1">

  <!-- The reference array of paper.xml (METHOD §8 Table 1), unchanged. -->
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
    <!-- Depth is z (NED, down); the vehicle runs at z = 20 m, y = 30 m. -->
    <dipole> <!-- T1: the reference target (METHOD §8), z = 0 -->
      <position unit="m">-400 0 0</position>
      <moment unit="A*m^2">4e6 0 0</moment>
    </dipole>
    <dipole> <!-- T2: deeper than the vehicle (z = 50 m), moment tilted down -->
      <position unit="m">-50 5 50</position>
      <moment unit="A*m^2">0 2.5e6 1.5e6</moment>
    </dipole>
    <dipole> <!-- T3: shallow (z = -5 m, above the datum) and four times weaker -->
      <position unit="m">350 40 -5</position>
      <moment unit="A*m^2">1e6 5e5 -8e5</moment>
    </dipole>
    <dipole> <!-- T4 and T5: 15 m apart, overlapping fields -->
      <position unit="m">700 10 0</position>
      <moment unit="A*m^2">2e6 0 1e6</moment>
    </dipole>
    <dipole>
      <position unit="m">712 20 -5</position>
      <moment unit="A*m^2">-1e6 2e6 0</moment>
    </dipole>
  </environment>

  <noise unit="nT">0.05</noise>
  <seed>2684</seed>
  <sample_rate unit="Hz">10</sample_rate>

  <trajectory>
    <!-- Uniform-field manoeuvre (METHOD §6) more than 3 km from every target. -->
    <uniform_field_manoeuvre name="manoeuvre" samples="400" phase="calibration_manoeuvre">
      <centre unit="m">200 3300 20</centre>
      <heading_range unit="deg">0 360</heading_range>
      <pitch_range unit="deg">-30 30</pitch_range>
      <roll_range unit="deg">-30 30</roll_range>
    </uniform_field_manoeuvre>
    <!-- 1.6 km at 0.8 m per sample (8 m/s at 10 Hz), level, heading north. -->
    <straight_pass name="line" samples="2001" phase="survey">
      <start unit="m">-600 30 20</start>
      <end unit="m">1000 30 20</end>
      <attitude unit="deg">0 0 0</attitude>
    </straight_pass>
  </trajectory>

  <evaluation>
    <manoeuvre segment="manoeuvre"/>
    <target_window segment="line" first="0" count="50"/>
    <score segment="line" first="0" count="2001"/>
  </evaluation>
</scenario>
