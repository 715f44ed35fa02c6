<?xml version="1.0" encoding="UTF-8"?>
<!-- Three-host example (multicast discovery), sensor computer 10.77.0.1 beside the magnetometers:
     acquisition. Format: deploy/hosts/FORMAT.md. -->
<magtensor_host name="sensor">
  <dds domain="0" qos_file="../../qos/magtensor.xml"/>
  <discovery mode="multicast"/>
  <restart limit="5" window_s="60" backoff_ms="500" backoff_max_ms="8000"/>
  <component name="acquisition" config="../../config/acquisition.xml">
    <!-- compensation and identification (mission computer) must see the first sample -->
    <arg value="--wait-readers"/><arg value="2"/>
  </component>
</magtensor_host>
