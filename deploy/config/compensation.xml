<?xml version="1.0" encoding="UTF-8"?>
<!-- magtensor-compensation: tensors of array 1 with the geometry of the reference scenario.
     Before any calibration arrives the compensated fields are marked invalid. -->
<magtensor_component type="compensation" name="compensation">
  <dds domain="0" qos_file="../qos/magtensor.xml" participant_profile="magtensor_participant"/>
  <topic role="raw_sample" profile="sensor_10hz"/>
  <topic role="tensor" profile="tensor_10hz"/>
  <status period_ms="1000"/>
  <log level="info"/>
  <compensation>
    <!-- Nominal sensor positions from a scenario file, or four
         <sensor index="1..4" x="" y="" z=""/> children (m, body frame). -->
    <array id="1" scenario="../scenarios/paper.xml"/>
    <!-- pace: real-time (never waits for a tensor reader) or fast (a replay as fast as
         acknowledged: bounded waits, at most ack_wait_ms, through a queue of queue_histories
         raw-reader histories; components/README.md, "Pace and flow"). The pace option overrides it. -->
    <flow pace="real-time" ack_wait_ms="2000" queue_histories="10"/>
    <!-- Refused samples are counted each and logged once per episode, which ends after
         quiet_samples valid samples of the array in a row (components/README.md). -->
    <refusal_log quiet_samples="100"/>
  </compensation>
</magtensor_component>
