<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for `playmates launch --local`: this host only (loopback), no multicast,
     unicast discovery on 127.0.0.1. MaxAutoParticipantIndex bounds the processes per host and
     domain (ROS 2 nodes on the same host must use the same value to find each other). -->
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
