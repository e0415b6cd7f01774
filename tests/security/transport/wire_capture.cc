// wire_capture: every Ethernet frame on one interface of this network namespace, to a pcap file.
//
//   wire_capture --iface IF --out FILE.pcap
//
// Used by wire_test (run with `ip netns exec NS wire_capture ...`) to look for a marker on the
// wire; the file opens in Wireshark or tcpdump -r for a human look. A packet socket (AF_PACKET,
// ETH_P_ALL) sees the frames both ways, as tcpdump does, without a libpcap dependency. Prints
// "READY" once the socket is bound and "FINAL frames=N bytes=B" on SIGTERM. Needs CAP_NET_RAW.

#include <arpa/inet.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void OnTerm(int /*sig*/) { g_stop = 1; }

/// The classic pcap format (libpcap 2.4, microsecond stamps, LINKTYPE_ETHERNET).
struct PcapFileHeader {
  std::uint32_t magic = 0xa1b2c3d4;
  std::uint16_t major = 2, minor = 4;
  std::int32_t zone = 0;
  std::uint32_t sigfigs = 0, snaplen = 65535, linktype = 1;
};
struct PcapRecordHeader {
  std::uint32_t sec, usec, captured, original;
};
}  // namespace

int main(int argc, char** argv) {
  std::string iface, out;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help") {
      std::printf("usage: wire_capture --iface IF --out FILE.pcap  (until SIGTERM)\n");
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "wire_capture: %s needs a value\n", k.c_str());
      return 2;
    }
    if (k == "--iface") {
      iface = argv[++i];
    } else if (k == "--out") {
      out = argv[++i];
    } else {
      std::fprintf(stderr, "wire_capture: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (iface.empty() || out.empty()) {
    std::fprintf(stderr, "wire_capture: --iface and --out are required\n");
    return 2;
  }
  const unsigned index = if_nametoindex(iface.c_str());
  if (index == 0) {
    std::fprintf(stderr, "wire_capture: no interface '%s' here: %s\n", iface.c_str(), std::strerror(errno));
    return 1;
  }
  const int fd = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
  if (fd < 0) {
    std::fprintf(stderr, "wire_capture: packet socket: %s (needs CAP_NET_RAW)\n", std::strerror(errno));
    return 1;
  }
  sockaddr_ll addr{};
  addr.sll_family = AF_PACKET;
  addr.sll_protocol = htons(ETH_P_ALL);
  addr.sll_ifindex = static_cast<int>(index);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::fprintf(stderr, "wire_capture: bind to %s: %s\n", iface.c_str(), std::strerror(errno));
    return 1;
  }
  std::FILE* file = std::fopen(out.c_str(), "wb");
  if (file == nullptr) {
    std::fprintf(stderr, "wire_capture: cannot write %s: %s\n", out.c_str(), std::strerror(errno));
    return 1;
  }
  const PcapFileHeader fh;
  std::fwrite(&fh, sizeof fh, 1, file);
  std::signal(SIGTERM, OnTerm);
  std::signal(SIGINT, OnTerm);
  std::printf("READY\n");
  std::fflush(stdout);
  std::array<unsigned char, 65536> frame{};
  std::uint64_t frames = 0, bytes = 0;
  while (g_stop == 0) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;  // the timeout only lets SIGTERM end the loop
    const ssize_t n = recv(fd, frame.data(), frame.size(), 0);
    if (n <= 0) continue;
    timeval now{};
    gettimeofday(&now, nullptr);
    const PcapRecordHeader rh{static_cast<std::uint32_t>(now.tv_sec), static_cast<std::uint32_t>(now.tv_usec),
                              static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n)};
    std::fwrite(&rh, sizeof rh, 1, file);
    std::fwrite(frame.data(), 1, static_cast<std::size_t>(n), file);
    ++frames;
    bytes += static_cast<std::uint64_t>(n);
  }
  std::fclose(file);
  close(fd);
  std::printf("FINAL frames=%llu bytes=%llu\n", static_cast<unsigned long long>(frames),
              static_cast<unsigned long long>(bytes));
  std::fflush(stdout);
  return 0;
}
