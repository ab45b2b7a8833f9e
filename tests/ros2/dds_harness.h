#pragma once
// What the ROS 2 tests share: every participant on loopback only (Cyclone: 127.0.0.1, no multicast, the peer list
// 127.0.0.1) in a DDS domain of the test process's own, so that parallel tests and other machines never meet.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace artvs::testing {

// A DDS domain of this process's own: the first free of 200, held by a lock file until the process exits, so that
// the tests that ctest runs side by side (one process each) never share a domain, whatever their process ids.
inline int reservedDomain() {
  static const int domain = [] {
    const int start = static_cast<int>(getpid()) % 200;
    for (int k = 0; k < 200; ++k) {
      const int d = 1 + (start + k) % 200;
      const std::string path = "/tmp/artvs-dds-domain-" + std::to_string(d) + ".lock";
      const int fd = open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // the descriptor stays open: the lock lasts the process
      close(fd);
    }
    return 1 + start;
  }();
  return domain;
}

// Sets CYCLONEDDS_URI and ROS_DOMAIN_ID (reservedDomain) in this process's environment; children inherit them.
inline void useLoopbackDds() {
  const std::string uri =
      "<CycloneDDS><Domain><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize></General>"
      "<Internal><SocketReceiveBufferSize min=\"default\"/></Internal>"
      "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>"
      "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  setenv("ROS_DOMAIN_ID", std::to_string(reservedDomain()).c_str(), 1);
}

}  // namespace artvs::testing
