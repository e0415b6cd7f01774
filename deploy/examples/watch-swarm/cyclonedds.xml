<!-- What swarmtrack's own Cyclone DDS participants use on one host (common/transport/src/transport.cc,
     CycloneConfigXml): unicast discovery on 127.0.0.1 with well-known ports per participant index. A
     foreign participant must discover the same way to find the swarm. Across hosts, add each host's
     address as a Peer. -->
<CycloneDDS>
  <Domain id="any">
    <SharedMemory><Enable>false</Enable></SharedMemory>
    <General><AllowMulticast>false</AllowMulticast></General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
      <Peers><Peer Address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
