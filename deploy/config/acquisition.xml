<?xml version="1.0" encoding="UTF-8"?>
<!-- magtensor-acquisition: the reference scenario simulated and paced in real time
     (components/acquisition/FORMAT.md for the csv and stream sources). -->
<magtensor_component type="acquisition" name="acquisition">
  <dds domain="0" qos_file="../qos/magtensor.xml" participant_profile="magtensor_participant"/>
  <!-- 10 Hz scenario: the default sensor_10hz profile fits (deploy/qos/magtensor.xml). -->
  <topic role="raw_sample" profile="sensor_10hz"/>
  <status period_ms="1000"/>
  <log level="info"/>
  <acquisition>
    <!-- kind: scenario | csv (file="...") | stream (stream="stdin" | "tcp://127.0.0.1:5000" | device path)
         pace: real-time (by sample timestamps) | fast -->
    <source kind="scenario" scenario="../scenarios/paper.xml" pace="real-time"
            tag_from_evaluation_plan="true"/>
    <!-- wait_for_readers: readers to wait for before the first sample, per topic: "N" (raw
         samples) or "raw_sample=2,navigation=1,truth=1" (components/README.md);
         ack_wait_ms: with pace="fast" only, the longest wait for the readers' acknowledgments
         (every half history); in real time the acquisition never waits for a reader. -->
    <publish truth="true" wait_for_readers="0" reader_wait_ms="10000" ack_wait_ms="2000"/>
    <at_end exit="true" drain_ms="5000"/>
    <!-- Refused lines and samples are counted each and logged once per episode, which ends
         after quiet_samples valid samples in a row (FORMAT.md). -->
    <refusal_log quiet_samples="100"/>
  </acquisition>
</magtensor_component>
