#pragma once
// What the ROS 2 tests share: every participant on loopback only (Cyclone: 127.0.0.1, no multicast, the peer list
// 127.0.0.1) in a DDS domain of the test's own, so that parallel tests and other machines never meet.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace artvs::testing {

// Sets CYCLONEDDS_URI and ROS_DOMAIN_ID in this process's environment (children inherit them). `slot` tells the
// tests of one binary apart; the process id tells binaries apart.
inline void useLoopbackDds(int slot) {
  const std::string uri =
      "<CycloneDDS><Domain><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize></General>"
      "<Internal><SocketReceiveBufferSize min=\"default\"/></Internal>"
      "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>"
      "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  const int domain = 1 + (static_cast<int>(getpid()) * 7 + slot) % 200;
  setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
}

}  // namespace artvs::testing
