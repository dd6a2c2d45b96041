#include "engine/vehicle/mavlink_link.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace perch::mavlink {
namespace {

std::string Errno() { return std::strerror(errno); }

}  // namespace

StatusOr<std::unique_ptr<UdpTransport>> UdpTransport::Open(const std::string& host_port) {
  const std::size_t colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size()) {
    return InvalidArgument("--udp " + host_port + ": expected HOST:PORT");
  }
  const std::string host = host_port.substr(0, colon), port = host_port.substr(colon + 1);
  char* end = nullptr;
  const long number = std::strtol(port.c_str(), &end, 10);
  if (*end != '\0' || number < 1 || number > 65535) return InvalidArgument("--udp " + host_port + ": the port must be 1..65535");
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (const int e = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &found); e != 0) {
    return InvalidArgument("--udp " + host_port + ": cannot resolve " + host + ": " + gai_strerror(e));
  }
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) {
    ::freeaddrinfo(found);
    return IoError("--udp " + host_port + ": cannot open a UDP socket: " + Errno());
  }
  // Connected: datagrams go to the vehicle, and only the vehicle's reach us.
  const int connected = ::connect(s, found->ai_addr, found->ai_addrlen);
  ::freeaddrinfo(found);
  if (connected != 0) {
    const std::string why = Errno();
    ::close(s);
    return IoError("--udp " + host_port + ": " + why);
  }
  return std::unique_ptr<UdpTransport>(new UdpTransport(s, host_port));
}

UdpTransport::~UdpTransport() { ::close(socket_); }

Status UdpTransport::Send(const std::vector<std::uint8_t>& frame) {
  if (::send(socket_, frame.data(), frame.size(), 0) < 0) {
    // Nobody listening yet (ICMP port unreachable) is not fatal: the vehicle may start later.
    if (errno == ECONNREFUSED) return Status::Ok();
    return IoError(Describe() + ": send failed: " + Errno());
  }
  return Status::Ok();
}

Status UdpTransport::Receive(int timeout_ms, std::vector<Frame>* frames) {
  pollfd p{socket_, POLLIN, 0};
  const int ready = ::poll(&p, 1, std::max(timeout_ms, 0));
  if (ready < 0 && errno != EINTR) return IoError(Describe() + ": poll failed: " + Errno());
  if (ready <= 0) return Status::Ok();
  std::uint8_t buffer[2048];
  for (;;) {
    const ssize_t n = ::recv(socket_, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ECONNREFUSED || errno == EINTR) break;
      return IoError(Describe() + ": receive failed: " + Errno());
    }
    parser_.Feed(buffer, static_cast<std::size_t>(n), frames);
    parser_.Reset();  // a datagram holds whole frames: what is left of it is not the next one's start
  }
  return Status::Ok();
}

Status GroundStation::KeepAlive() {
  const Clock::time_point now = Clock::now();
  if (now - last_heartbeat_ < std::chrono::seconds(1)) return Status::Ok();
  last_heartbeat_ = now;
  return Send(Heartbeat{});
}

Status GroundStation::ReceiveOnce(Clock::time_point deadline, std::vector<Frame>* frames) {
  Status s = KeepAlive();
  if (!s.ok()) return s;
  const auto until = std::min(deadline, last_heartbeat_ + std::chrono::seconds(1));
  const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
  return link_->Receive(static_cast<int>(std::max<long long>(wait, 1)), frames);
}

StatusOr<VehicleId> GroundStation::FindVehicle(int timeout_ms) {
  const Clock::time_point deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < deadline) {
    std::vector<Frame> frames;
    if (Status s = ReceiveOnce(deadline, &frames); !s.ok()) return s;
    for (const Frame& f : frames) {
      Heartbeat hb;
      if (Decode(f, &hb) && hb.type != kMavTypeGcs) {
        vehicle_ = VehicleId{f.header.system_id, f.header.component_id, hb.type, hb.autopilot};
        have_vehicle_ = true;
        return vehicle_;
      }
    }
  }
  return FailedPrecondition(link_->Describe() + ": no vehicle HEARTBEAT within " + std::to_string(timeout_ms) +
                            " ms (is the vehicle on that address, and does it answer a ground station's HEARTBEAT?)");
}

Status GroundStation::ReceiveUntil(Clock::time_point deadline, std::vector<Frame>* frames) {
  for (;;) {
    // Past the deadline still once: our HEARTBEAT may be due.
    if (Clock::now() >= deadline) return KeepAlive();
    std::vector<Frame> got;
    if (Status s = ReceiveOnce(deadline, &got); !s.ok()) return s;
    for (Frame& f : got) {
      if (!have_vehicle_ || f.header.system_id == vehicle_.system) frames->push_back(std::move(f));
    }
    if (!frames->empty()) return Status::Ok();
  }
}

Status GroundStation::IdleUntil(Clock::time_point deadline) {
  while (Clock::now() < deadline) {
    std::vector<Frame> ignored;
    if (Status s = ReceiveOnce(deadline, &ignored); !s.ok()) return s;
  }
  return KeepAlive();
}

}  // namespace perch::mavlink
