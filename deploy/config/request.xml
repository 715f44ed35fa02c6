<?xml version="1.0" encoding="UTF-8"?>
<!-- magtensor-request (command-line options: run it with the help option; XML comments cannot hold a double hyphen). -->
<magtensor_component type="request" name="request">
  <dds domain="0" qos_file="../qos/magtensor.xml" participant_profile="magtensor_participant"/>
  <log level="info"/>
</magtensor_component>
