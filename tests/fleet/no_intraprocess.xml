<?xml version="1.0" encoding="UTF-8"?>
<!-- For tests that put an actor's and a learner's participant in one process: Fast DDS's
     intra-process delivery (on by default) skips the transport, and with a KEEP_ALL reader
     whose history is full it lost chunks for good (8 of 80 in seam_conformance_test, Fast DDS
     2.9.1); two processes, as a fleet runs, never take that path. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <library_settings>
    <intraprocess_delivery>OFF</intraprocess_delivery>
  </library_settings>
</dds>
