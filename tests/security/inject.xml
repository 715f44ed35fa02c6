<?xml version="1.0" encoding="UTF-8"?>
<!-- magtensor-test-inject (tests/security): an attacker's participant. -->
<magtensor_component type="inject" name="intruder">
  <dds domain="0" qos_file="../../deploy/qos/magtensor.xml" participant_profile="magtensor_participant"/>
  <log level="info"/>
</magtensor_component>
