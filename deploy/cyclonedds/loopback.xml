<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 configuration for talking to the magtensor suite on one host
     (CYCLONEDDS_URI=file://.../loopback.xml). Loopback carries no multicast here, so discovery
     is unicast to the peer 127.0.0.1: Cyclone sends its participant announcements to the
     well-known ports of participant indices 0..MaxAutoParticipantIndex there, where the Fast DDS
     processes (profile magtensor_participant_interop) listen. ParticipantIndex auto: Cyclone
     listens on such a well-known port too, so a Fast DDS process that starts later (sending to
     the first 16 indices, maxInitialPeersRange) finds it at once rather than at Cyclone's next
     periodic announcement. idl/TOPICS.md explains the pair. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>15</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
