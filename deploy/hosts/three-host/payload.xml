<?xml version="1.0" encoding="UTF-8"?>
<!-- Three-host example (multicast discovery), navigation/payload computer 10.77.0.3:
     localisation, the recorder (tensors to payload-tensors.csv in the working directory, JSON
     summary on stdout) and the monitor. Format: deploy/hosts/FORMAT.md. -->
<magtensor_host name="payload">
  <dds domain="0" qos_file="../../qos/magtensor.xml"/>
  <discovery mode="multicast"/>
  <restart limit="5" window_s="60" backoff_ms="500" backoff_max_ms="8000"/>
  <component name="monitor" config="../../config/monitor.xml" restart="always"/>
  <component name="recorder" config="../../config/recorder.xml">
    <arg value="--scenario"/><arg path="../../scenarios/paper.xml"/>
    <arg value="--out"/><arg value="payload-tensors.csv"/>
    <arg value="--timeout-ms"/><arg value="600000"/>
  </component>
  <component name="localisation" config="../../config/localisation.xml"/>
</magtensor_host>
