<?xml version="1.0" encoding="UTF-8"?>
<!-- magtensor-identification with the sensor-level-eddy method (METHOD §10) on the vehicle scenario: affine correction plus eddy terms from a continuous manoeuvre. Swapping the method means starting another
     identifier process with another of these files; nothing else changes. -->
<magtensor_component type="identification" name="identification-sensor-level-eddy">
  <dds domain="0" qos_file="../qos/magtensor.xml" participant_profile="magtensor_participant"/>
  <topic role="raw_sample" profile="sensor_10hz"/>
  <status period_ms="1000"/>
  <log level="info"/>
  <identification>
    <!-- Geometry, error ranges (parameter bounds) and Earth field from the scenario file;
         without a scenario give four <sensor index x y z/>, <error_ranges nonorthogonality_deg
         scale offset_nT misalignment_deg installation_m/> and optionally <earth_field x_nT y_nT z_nT/>. -->
    <array id="3" scenario="../scenarios/vehicle.xml"/>
    <method name="sensor-level-eddy" seed="1"/>
    <!-- Segments the method is given; it identifies when one of them ends and all are present. -->
    <inputs manoeuvre="true" target_window="false" min_manoeuvre_samples="30" min_window_samples="10"/>
    <!-- No raw sample for idle_ms ends an open segment. -->
    <segments idle_ms="2000"/>
    <!-- Number versions above those seen on the tensor topic (takeover after another identifier). -->
    <versions observe_tensors="true"/>
  </identification>
</magtensor_component>
