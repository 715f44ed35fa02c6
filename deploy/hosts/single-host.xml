<?xml version="1.0" encoding="UTF-8"?>
<!-- Every component on one computer (format: deploy/hosts/FORMAT.md).
     magtensor-launch deploy/hosts/single-host.xml
     Consumers start first and the acquisition last, so no sample is published before its
     readers exist; magtensor-launch stops them in reverse order (the source first). -->
<magtensor_host name="vehicle">
  <dds domain="0" qos_file="../qos/magtensor.xml"/>
  <discovery mode="multicast"/>
  <restart limit="5" window_s="60" backoff_ms="500" backoff_max_ms="8000" stop_timeout_ms="10000"/>
  <component name="monitor" config="../config/monitor.xml" restart="always"/>
  <component name="recorder" config="../config/recorder.xml">
    <arg value="--scenario"/><arg path="../scenarios/paper.xml"/>
    <arg value="--out"/><arg value="recorded-tensors.csv"/>
    <arg value="--timeout-ms"/><arg value="600000"/>
  </component>
  <component name="localisation" config="../config/localisation.xml"/>
  <component name="compensation" config="../config/compensation.xml"/>
  <component name="identification" config="../config/identification-sensor-level.xml"/>
  <component name="acquisition" config="../config/acquisition.xml">
    <!-- compensation + identification must see the first raw sample, identification +
         localisation the first navigation sample (per-topic counts: components/README.md) -->
    <arg value="--wait-readers"/><arg value="raw_sample=2,navigation=2"/>
  </component>
</magtensor_host>
