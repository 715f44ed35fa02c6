<?xml version="1.0" encoding="UTF-8"?>
<!-- magtensor-localisation: dipole targets of array 1 from compensated tensors and navigation
     (METHOD §9; common/localisation/include/magtensor/localisation/*.hpp document every option). -->
<magtensor_component type="localisation" name="localisation">
  <dds domain="0" qos_file="../qos/magtensor.xml" participant_profile="magtensor_participant"/>
  <topic role="tensor" profile="tensor_10hz"/>
  <topic role="navigation" profile="sensor_10hz"/>
  <topic role="target_estimate" profile="target_estimate"/>
  <topic role="target" profile="target"/>
  <status period_ms="1000"/>
  <log level="info"/>
  <localisation>
    <!-- Nominal sensor positions from a scenario file, or four
         <sensor index="1..4" x="" y="" z=""/> children (m, body frame). -->
    <array id="1" scenario="../scenarios/paper.xml"/>
    <!-- At most one estimate per period_s (source clock); closed_form: publish the closed form
         (quality 0.5) when the refinement is not usable. -->
    <publish period_s="1.0" closed_form="true"/>
    <!-- Background: samples with |G-hat| <= max_gradient_nT_per_m (0.5: target >~ 300 m away
         for the reference dipole); history_samples: paired samples kept to re-estimate it when a
         new calibration arrives (6000 = 10 min at 10 Hz). -->
    <background max_gradient_nT_per_m="0.5" min_samples="10" history_samples="6000"
                attitude_model="true" correct_absolute_field="true"/>
    <!-- Closed form gates: tensor below min_gradient_nT_per_m (noise) or range above max_range_m
         give no estimate; baseline_corrections: finite-baseline corrections (0 = plain Nara). -->
    <closed_form min_gradient_nT_per_m="2.0" max_range_m="150" baseline_corrections="1"/>
    <!-- Least-squares fit (solver: ceres, eigen-lm, ipopt, ipopt-persistent) over the samples of
         the last window_m metres of track, at least min_samples, at most max_samples (more are
         thinned evenly); noise_nT: sensor noise for the covariance and the residual check (0:
         from the residuals). -->
    <refinement enabled="true" solver="eigen-lm" window_m="16" min_samples="10" max_samples="64"
                noise_nT="0.05" max_range_m="150"/>
    <!-- Target list (topic magtensor/target): anomalies separated along the track into targets
         (common/localisation/include/magtensor/localisation/targets.hpp); open_period_s: an open
         entry is rewritten at most this often (source clock); joint_radius_m: listed targets
         this close to a new one are refitted jointly with it. Refines every sample. -->
    <target_list enabled="true" open_period_s="1.0" joint_radius_m="500"/>
  </localisation>
</magtensor_component>
