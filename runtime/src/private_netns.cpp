#include "vine/app/private_netns.hpp"

#include <arpa/inet.h>
#include <net/if.h>
#include <net/route.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace vine::app {
namespace {

std::string lastError(const std::string& what) { return what + ": " + std::strerror(errno); }

void setIpv4(sockaddr& address, const char* dotted) {
  auto* in = reinterpret_cast<sockaddr_in*>(&address);
  in->sin_family = AF_INET;
  in->sin_addr.s_addr = inet_addr(dotted);
}

}  // namespace

void enterPrivateNetworkNamespace() {
  if (geteuid() != 0) throw NetnsUnavailable("a private network namespace needs root (CAP_SYS_ADMIN)");
  if (unshare(CLONE_NEWNET) != 0) throw NetnsUnavailable(lastError("unshare(CLONE_NEWNET)"));
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw NetnsUnavailable(lastError("socket"));
  ifreq lo{};
  std::strncpy(lo.ifr_name, "lo", IFNAMSIZ - 1);
  bool ok = ioctl(fd, SIOCGIFFLAGS, &lo) == 0;
  lo.ifr_flags = static_cast<short>(lo.ifr_flags | IFF_UP | IFF_RUNNING);
  ok = ok && ioctl(fd, SIOCSIFFLAGS, &lo) == 0;  // ip link set lo up
  std::string error = ok ? "" : lastError("bringing lo up");
  if (ok) {
    rtentry route{};  // ip route add 224.0.0.0/4 dev lo
    setIpv4(route.rt_dst, "224.0.0.0");
    setIpv4(route.rt_genmask, "240.0.0.0");
    route.rt_flags = RTF_UP;
    char device[] = "lo";
    route.rt_dev = device;
    if (ioctl(fd, SIOCADDRT, &route) != 0) error = lastError("adding the route 224.0.0.0/4 dev lo");
  }
  close(fd);
  if (!error.empty()) throw NetnsUnavailable(error);
}

}  // namespace vine::app
