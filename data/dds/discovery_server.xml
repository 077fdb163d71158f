<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Discovery Server's own participant (fast-discovery-server -x; its -i, -l and -p
     come from the command line). A short lease so that a restart can wait it out: a server
     back before its clients dropped the dead one (same GUID prefix, its histories begun
     anew) is taken by them for the old one, which had all their endpoints already, so
     they never send them again (eProsima/Fast-DDS#2534). Waiting is not enough alone: a
     client keeps the last sequence number it took from each of a server's writers when it
     drops that server by lease, and ignores a new server under the same GUID until that
     one's count passes it, so a participant that joined after the restart stayed unknown
     to a hub for 50 s (its readers: their announcements came under old numbers). So a
     restarted server comes back under the next server id, a GUID the clients have not
     seen (run_scenario.sh, GEI_DISCOVERY_SERVER_IDS in common/dds/Participant.cpp), no
     sooner than the lease plus two announcements (7 s). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="gei_discovery_server" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
