<?xml version="1.0" encoding="UTF-8"?>
<!-- Three-host example (unicast discovery), mission computer 10.77.0.2: compensation and
     identification. Format: deploy/hosts/FORMAT.md. -->
<magtensor_host name="mission">
  <dds domain="0" qos_file="../../qos/magtensor.xml"/>
  <discovery mode="unicast">
    <!-- every host of the vehicle, this one included -->
    <peer address="10.77.0.1"/>
    <peer address="10.77.0.2"/>
    <peer address="10.77.0.3"/>
  </discovery>
  <restart limit="5" window_s="60" backoff_ms="500" backoff_max_ms="8000"/>
  <component name="compensation" config="../../config/compensation.xml"/>
  <component name="identification" config="../../config/identification-sensor-level.xml"/>
</magtensor_host>
