<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Discovery Server's own participant (fast-discovery-server -x; its -i, -l and -p
     come from the command line). A short lease so that a restart can wait it out: a server
     back before its clients dropped the dead one (same GUID prefix, its histories begun
     anew) is taken by them for the old one, which had all their endpoints already, so
     they never send them again; a later joiner then matched only some of the running
     participants' endpoints (eProsima/Fast-DDS#2534; 2 of 10 runs, five houses). The
     launchers restart it no sooner than the lease plus two announcements (7 s). -->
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
