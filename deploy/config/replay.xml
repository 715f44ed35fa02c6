<?xml version="1.0" encoding="UTF-8"?>
<!-- magtensor-replay (command-line options: run it with the help option). Topic names and
     profiles default to idl/TOPICS.md; override them with topic elements. -->
<magtensor_component type="replay" name="replay">
  <dds domain="0" qos_file="../qos/magtensor.xml" participant_profile="magtensor_participant"/>
  <log level="info"/>
</magtensor_component>
