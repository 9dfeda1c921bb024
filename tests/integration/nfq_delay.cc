// nfq_delay: holds every packet of an iptables NFQUEUE for a fixed delay, then
// lets it through: the network delay of issue 14's fault test on a kernel without
// tc's sch_netem. Run it inside the namespace whose rules send packets to the
// queue (`iptables -A OUTPUT -j NFQUEUE --queue-num 0 --queue-bypass`); packets
// keep their order, nothing is dropped or changed (the queue fails open when full).
// Speaks nfnetlink_queue over a raw netlink socket (linux/netfilter/
// nfnetlink_queue.h), so it needs no library; root (CAP_NET_ADMIN) is required.
// On SIGTERM or SIGINT it releases what it holds and prints what it did:
//   nfq_delay: queue 0: delayed 12345 packets by 50 ms (0 receive overruns)
//
// Usage: nfq_delay [--queue N] [--delay-ms D]
#include <arpa/inet.h>
#include <linux/netfilter.h>
#include <linux/netfilter/nfnetlink.h>
#include <linux/netfilter/nfnetlink_queue.h>
#include <linux/netlink.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

[[noreturn]] void Die(const std::string& what) {
  std::fprintf(stderr, "nfq_delay: %s: %s\n", what.c_str(), std::strerror(errno));
  std::exit(1);
}

// One nfnetlink message being built: header, nfgenmsg, attributes.
class Message {
 public:
  Message(uint16_t type, uint16_t flags, uint16_t queue) {
    buf_.resize(NLMSG_HDRLEN + NLMSG_ALIGN(sizeof(nfgenmsg)));
    auto* h = reinterpret_cast<nlmsghdr*>(buf_.data());
    h->nlmsg_type = static_cast<uint16_t>((NFNL_SUBSYS_QUEUE << 8) | type);
    h->nlmsg_flags = static_cast<uint16_t>(NLM_F_REQUEST | flags);
    auto* g = reinterpret_cast<nfgenmsg*>(buf_.data() + NLMSG_HDRLEN);
    g->nfgen_family = AF_UNSPEC;
    g->version = NFNETLINK_V0;
    g->res_id = htons(queue);
  }
  void Add(uint16_t type, const void* data, size_t len) {
    const size_t at = buf_.size();
    buf_.resize(at + NLA_ALIGN(NLA_HDRLEN + len));
    auto* a = reinterpret_cast<nlattr*>(buf_.data() + at);
    a->nla_type = type;
    a->nla_len = static_cast<uint16_t>(NLA_HDRLEN + len);
    std::memcpy(buf_.data() + at + NLA_HDRLEN, data, len);
  }
  void Send(int fd, uint32_t seq) {
    auto* h = reinterpret_cast<nlmsghdr*>(buf_.data());
    h->nlmsg_len = static_cast<uint32_t>(buf_.size());
    h->nlmsg_seq = seq;
    if (::send(fd, buf_.data(), buf_.size(), 0) < 0) Die("netlink send");
  }

 private:
  std::vector<char> buf_;
};

// Sends a config message and waits for its acknowledgement; returns the error (0: ok).
int Configure(int fd, Message m, uint32_t seq) {
  m.Send(fd, seq);
  char buf[8192];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n < 0) Die("netlink recv (config)");
    int left = static_cast<int>(n);
    for (auto* h = reinterpret_cast<nlmsghdr*>(buf); NLMSG_OK(h, left); h = NLMSG_NEXT(h, left)) {
      if (h->nlmsg_type == NLMSG_ERROR && h->nlmsg_seq == seq) {
        return -reinterpret_cast<nlmsgerr*>(NLMSG_DATA(h))->error;
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  uint16_t queue = 0;
  long delay_ms = 50;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--queue" && i + 1 < argc) {
      queue = static_cast<uint16_t>(std::atoi(argv[++i]));
    } else if (a == "--delay-ms" && i + 1 < argc) {
      delay_ms = std::atol(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: nfq_delay [--queue N] [--delay-ms D]\n");
      return 2;
    }
  }
  if (delay_ms < 0 || delay_ms > 10000) {
    std::fprintf(stderr, "nfq_delay: --delay-ms must be within 0..10000\n");
    return 2;
  }
  const int fd = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_NETFILTER);
  if (fd < 0) Die("netlink socket");
  const int rcvbuf = 8 << 20;
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof(rcvbuf));
  sockaddr_nl local{};
  local.nl_family = AF_NETLINK;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof(local)) < 0) Die("netlink bind");

  uint32_t seq = 1;
  {
    Message m(NFQNL_MSG_CONFIG, NLM_F_ACK, queue);
    nfqnl_msg_config_cmd cmd{};
    cmd.command = NFQNL_CFG_CMD_BIND;
    cmd.pf = htons(AF_INET);
    m.Add(NFQA_CFG_CMD, &cmd, sizeof(cmd));
    if (const int e = Configure(fd, m, seq++); e != 0) {
      errno = e;
      Die("binding queue " + std::to_string(queue));
    }
  }
  {
    Message m(NFQNL_MSG_CONFIG, NLM_F_ACK, queue);
    nfqnl_msg_config_params params{};
    params.copy_range = htonl(0);
    params.copy_mode = NFQNL_COPY_META;  // the verdict needs only the packet id
    m.Add(NFQA_CFG_PARAMS, &params, sizeof(params));
    const uint32_t maxlen = htonl(65536);
    m.Add(NFQA_CFG_QUEUE_MAXLEN, &maxlen, sizeof(maxlen));
    const uint32_t flags = htonl(NFQA_CFG_F_FAIL_OPEN), mask = htonl(NFQA_CFG_F_FAIL_OPEN);
    m.Add(NFQA_CFG_FLAGS, &flags, sizeof(flags));
    m.Add(NFQA_CFG_MASK, &mask, sizeof(mask));
    if (const int e = Configure(fd, m, seq++); e != 0) {
      errno = e;
      Die("configuring queue " + std::to_string(queue));
    }
  }
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);
  std::fprintf(stderr, "nfq_delay: queue %u: holding each packet %ld ms\n", queue, delay_ms);

  struct Held {
    Clock::time_point due;
    uint32_t id;  // network order, as it came
  };
  std::deque<Held> held;
  uint64_t delayed = 0, overruns = 0;
  auto release = [&](uint32_t id) {
    Message m(NFQNL_MSG_VERDICT, 0, queue);
    nfqnl_msg_verdict_hdr v{};
    v.verdict = htonl(NF_ACCEPT);
    v.id = id;
    m.Add(NFQA_VERDICT_HDR, &v, sizeof(v));
    m.Send(fd, seq++);
    ++delayed;
  };
  std::vector<char> buf(1 << 16);
  while (!g_stop) {
    const auto now = Clock::now();
    while (!held.empty() && held.front().due <= now) {
      release(held.front().id);
      held.pop_front();
    }
    int timeout = -1;
    if (!held.empty()) {
      timeout = static_cast<int>(
          std::chrono::ceil<std::chrono::milliseconds>(held.front().due - now).count());
    }
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout) < 0) {
      if (errno == EINTR) continue;
      Die("poll");
    }
    if (!(p.revents & POLLIN)) continue;
    const ssize_t n = ::recv(fd, buf.data(), buf.size(), MSG_DONTWAIT);
    if (n < 0) {
      if (errno == ENOBUFS) {  // the kernel dropped queue messages: their packets fail open
        ++overruns;
        continue;
      }
      if (errno == EAGAIN || errno == EINTR) continue;
      Die("netlink recv");
    }
    const auto arrived = Clock::now();
    int left = static_cast<int>(n);
    for (auto* h = reinterpret_cast<nlmsghdr*>(buf.data()); NLMSG_OK(h, left);
         h = NLMSG_NEXT(h, left)) {
      if ((h->nlmsg_type & 0xff) != NFQNL_MSG_PACKET) continue;
      const char* at = static_cast<const char*>(NLMSG_DATA(h)) + NLMSG_ALIGN(sizeof(nfgenmsg));
      const char* end = reinterpret_cast<const char*>(h) + h->nlmsg_len;
      while (at + NLA_HDRLEN <= end) {
        const auto* a = reinterpret_cast<const nlattr*>(at);
        if (a->nla_len < NLA_HDRLEN || at + a->nla_len > end) break;
        if ((a->nla_type & NLA_TYPE_MASK) == NFQA_PACKET_HDR) {
          nfqnl_msg_packet_hdr ph{};
          std::memcpy(&ph, at + NLA_HDRLEN, sizeof(ph));
          held.push_back({arrived + std::chrono::milliseconds(delay_ms), ph.packet_id});
          break;
        }
        at += NLA_ALIGN(a->nla_len);
      }
    }
  }
  for (const Held& h : held) release(h.id);
  std::printf("nfq_delay: queue %u: delayed %llu packets by %ld ms (%llu receive overruns)\n",
              queue, static_cast<unsigned long long>(delayed), delay_ms,
              static_cast<unsigned long long>(overruns));
  std::fflush(stdout);
  ::close(fd);
  return 0;
}
