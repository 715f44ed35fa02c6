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
    <!-- Full scale of what is published (magtensor/target_estimate and magtensor/target): an
         estimate or list entry with a value beyond it, or a non-finite one, is not published
         (counted as target_estimate_out_of_range / target_out_of_range in ComponentStatus,
         logged once per episode naming topic and field); the outputs around it are unaffected.
         These are bounds on absurd values, above the quality gates (max_range_m) above, not
         quality gates themselves. Defaults, and why:
           range_m 1000: range of the estimate from the array (closest_range in the list). A
             dipole's gradient is about 300 |m| / r^4 nT/m (m in A m^2, r in m): at 1 km even
             1e7 A m^2 (a large ship) gives 0.003 nT/m, far below the 2 nT/m closed-form gate.
           position_m 1e7: each world NED coordinate (the acquisition's position bound, beyond
             the Earth's radius).
           moment_Am2 1e10: each moment component (the scenario bound; a ship is about 1e6).
           field_nT 1e6: residual_rms, signal_rms, noise (the magnetometers' full scale).
           position_sigma_m 1000, moment_sigma_Am2 1e10: square root of each variance of the
             covariances (variances must also be >= 0; other entries within +-sigma^2): an
             uncertainty beyond the range or moment full scale says nothing. -->
    <full_scale range_m="1000" position_m="1e7" moment_Am2="1e10" field_nT="1e6"
                position_sigma_m="1000" moment_sigma_Am2="1e10"/>
  </localisation>
</magtensor_component>
