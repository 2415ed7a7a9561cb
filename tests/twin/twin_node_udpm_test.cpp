// twin/twin_node on LCM's real UDP multicast transport, inside a private network namespace that
// this test process makes for itself (never in the machine's own namespace): a press publishes,
// the twin receives, validates, steps, encodes and publishes, and the whole cycle on this thread,
// the press's publish included, makes exactly zero heap allocations. (LCM's receive thread, which
// reassembles the twin's own fragmented field messages, is another thread and not counted.)
// Skipped where no private network namespace can be made.
#include <fcntl.h>
#include <net/if.h>
#include <net/route.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/heap_guard.hpp"
#include "tests/twin/twin_test_support.hpp"
#include "twin/twin_node.hpp"

namespace forgetwin::twin {
namespace {

constexpr const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";

// Interfaces listed in /proc/self/net/dev (after its two header lines).
std::vector<std::string> Interfaces() {
  std::ifstream in("/proc/self/net/dev");
  std::vector<std::string> names;
  std::string line;
  for (int i = 0; std::getline(in, line); ++i) {
    if (i < 2) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const auto first = line.find_first_not_of(' ');
    names.push_back(line.substr(first, colon - first));
  }
  return names;
}

// Loopback up with multicast, and the multicast route LCM needs (ip link set lo up multicast on;
// ip route add 224.0.0.0/4 dev lo). Returns an empty string or what failed.
std::string ConfigureLoopback() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return "socket()";
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  std::string error;
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) < 0) error = "SIOCGIFFLAGS lo";
  ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP | IFF_MULTICAST);
  if (error.empty() && ioctl(fd, SIOCSIFFLAGS, &ifr) < 0) error = "SIOCSIFFLAGS lo";
  rtentry route{};
  auto* dst = reinterpret_cast<sockaddr_in*>(&route.rt_dst);
  auto* mask = reinterpret_cast<sockaddr_in*>(&route.rt_genmask);
  dst->sin_family = mask->sin_family = AF_INET;
  dst->sin_addr.s_addr = htonl(0xE0000000U);   // 224.0.0.0
  mask->sin_addr.s_addr = htonl(0xF0000000U);  // /4
  route.rt_flags = RTF_UP;
  char device[] = "lo";
  route.rt_dev = device;
  if (error.empty() && ioctl(fd, SIOCADDRT, &route) < 0) error = "SIOCADDRT 224.0.0.0/4 dev lo";
  close(fd);
  return error;
}

// Moves this process into a new network namespace holding only a loopback interface. Returns an
// empty string on success, else why not (the test is then skipped).
std::string EnterPrivateNetwork() {
  if (unshare(CLONE_NEWNET) != 0 && unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) {
    return std::string("unshare(CLONE_NEWNET): ") + std::strerror(errno);
  }
  if (Interfaces() != std::vector<std::string>{"lo"}) return "the new namespace has more than lo";
  return ConfigureLoopback();
}

class TwinNodeUdpm : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = EnterPrivateNetwork();
    if (!why.empty()) GTEST_SKIP() << "no private network namespace: " << why;
    press_ = lcm_create(kUrl);
    twin_lcm_ = lcm_create(kUrl);
    ASSERT_NE(press_, nullptr);
    ASSERT_NE(twin_lcm_, nullptr);
    core_ = std::make_unique<TwinCore>(test::TestCase().press);
    node_ =
        std::make_unique<TwinNode>(twin_lcm_, *core_, ChannelsWithPrefix(kDefaultChannelPrefix));
    buffer_.resize(static_cast<std::size_t>(lcmt_press_measurement{}.getEncodedSize()));
  }
  void TearDown() override {
    node_.reset();
    if (twin_lcm_ != nullptr) lcm_destroy(twin_lcm_);
    if (press_ != nullptr) lcm_destroy(press_);
  }

  // The press publishes one measurement; the twin handles messages until it has processed it
  // (its own published messages come back over the loopback and are dispatched to nobody).
  // Returns false if it did not arrive within 2 s.
  bool Cycle(const lcmt_press_measurement& m) {
    const int n = m.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
    lcm_publish(press_, "FORGE_PRESS_MEASUREMENT", buffer_.data(), static_cast<unsigned int>(n));
    const std::int64_t before = node_->messages();
    for (int i = 0; i < 20 && node_->messages() == before; ++i)
      lcm_handle_timeout(twin_lcm_, 100);
    return node_->messages() > before;
  }

  lcm_t* press_ = nullptr;
  lcm_t* twin_lcm_ = nullptr;
  std::unique_ptr<TwinCore> core_;
  std::unique_ptr<TwinNode> node_;
  std::vector<std::uint8_t> buffer_;
};

TEST_F(TwinNodeUdpm, PressToTwinCycleAllocatesNothing) {
  const std::vector<lcmt_press_measurement> log = test::ReadLog(test::kFaultyLog);
  for (std::size_t i = 0; i < 60; ++i)
    ASSERT_TRUE(Cycle(log[i])) << i;
  std::int64_t cycles = 0;
  {
    forgetwin::test::HeapGuard guard("press publish + twin cycle over udpm");
    for (std::size_t i = 60; i < log.size(); ++i) {
      if (!Cycle(log[i])) break;
      ++cycles;
    }
  }
  EXPECT_EQ(cycles, static_cast<std::int64_t>(log.size()) - 60);
  EXPECT_EQ(node_->publish_errors(), 0);
  EXPECT_EQ(core_->counts().accepted, 582);
}

}  // namespace
}  // namespace forgetwin::twin
