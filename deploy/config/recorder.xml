<?xml version="1.0" encoding="UTF-8"?>
<!-- magtensor-recorder: records tensors and calibrations (command-line options: run it with the help option; XML comments cannot hold a double hyphen). -->
<magtensor_component type="recorder" name="recorder">
  <dds domain="0" qos_file="../qos/magtensor.xml" participant_profile="magtensor_participant"/>
  <topic role="tensor" profile="tensor_10hz"/>
  <status period_ms="1000"/>
  <log level="info"/>
</magtensor_component>
