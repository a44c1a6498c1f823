<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for tests and CI: loopback only, no multicast, unicast discovery on 127.0.0.1.
     MaxAutoParticipantIndex bounds how many processes may join one domain on this host. -->
<CycloneDDS>
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
