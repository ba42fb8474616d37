<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on this machine only: the loopback interface, no multicast, unicast discovery
     of the peers on localhost, participant indices chosen automatically (each process on the
     host takes the next free one, up to MaxAutoParticipantIndex; Cyclone sends its unicast
     discovery to the ports of indices 0 .. MaxAutoParticipantIndex on the peers).
     Use it with CYCLONEDDS_URI=file:///path/to/loopback.xml, or dener deploy/simproxy
     dds-config loopback.xml. The domain id comes from the program (its domain option), not
     from here. -->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="localhost"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
