#include "zap_handler.hpp"

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "rigsense/core/errors.hpp"
#include "rigsense/rig/endpoint.hpp"
#include "zmq_support.hpp"

namespace rigsense::rig::detail {
namespace {

class ZapHandler {
 public:
  /// Never destroyed, like the context it binds on: its thread answers until the process ends.
  static ZapHandler& instance() {
    static auto* handler = new ZapHandler();
    return *handler;
  }

  std::string add_domain(std::set<std::string> keys) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string domain = "rigsense-" + std::to_string(domains_.size() + 1);
    domains_[domain] = std::move(keys);
    return domain;
  }
  long long refused() const { return refused_; }

 private:
  ZapHandler() : socket_(zmq_context(), zmq::socket_type::rep) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind("inproc://zeromq.zap.01");
    std::thread([this] { run(); }).detach();
  }

  void run() {
    for (;;) {
      std::vector<zmq::message_t> request;
      try {
        do {
          zmq::message_t part;
          if (!socket_.recv(part, zmq::recv_flags::none)) break;
          request.push_back(std::move(part));
        } while (request.back().more());
      } catch (const zmq::error_t&) {
        continue;  // EINTR: a signal; the next request comes as before
      }
      // RFC 27: version, request id, domain, address, identity, mechanism, credentials...
      const auto text = [&](std::size_t k) {
        return k < request.size() ? request[k].to_string() : std::string();
      };
      bool ok = true;
      std::string status = "OK";
      if (request.size() < 6 || text(0) != "1.0") {
        ok = false;
        status = "malformed ZAP request";
      } else {
        std::lock_guard<std::mutex> lock(mutex_);
        const auto domain = domains_.find(text(2));
        if (domain != domains_.end()) {
          ok = text(5) == "CURVE" && request.size() >= 7 && domain->second.count(text(6)) > 0;
          if (!ok) status = "client key not allowed";
        }
      }
      if (!ok) ++refused_;
      const std::string code = ok ? "200" : "400";
      try {
        socket_.send(zmq::buffer(std::string("1.0")), zmq::send_flags::sndmore);
        socket_.send(zmq::buffer(text(1)), zmq::send_flags::sndmore);
        socket_.send(zmq::buffer(code), zmq::send_flags::sndmore);
        socket_.send(zmq::buffer(status), zmq::send_flags::sndmore);
        socket_.send(zmq::buffer(std::string()), zmq::send_flags::sndmore);  // user id
        socket_.send(zmq::buffer(std::string()), zmq::send_flags::none);     // metadata
      } catch (const zmq::error_t&) {
      }
    }
  }

  zmq::socket_t socket_;
  std::mutex mutex_;
  std::map<std::string, std::set<std::string>> domains_;  ///< domain -> allowed 32-byte public keys
  std::atomic<long long> refused_{0};
};

}  // namespace

void require_allowed_clients(zmq::socket_t& socket, const std::vector<std::string>& allowed_clients_z85,
                             const std::string& what) {
  std::set<std::string> keys;
  for (const auto& z85 : allowed_clients_z85) {
    std::string binary(32, '\0');
    require(z85.size() == 40 &&
                zmq_z85_decode(reinterpret_cast<std::uint8_t*>(binary.data()), z85.c_str()) != nullptr,
            what.c_str(), "allowed_clients: '", z85,
            "' is not a 40-character Z85 public key (rigsense-runner keygen)");
    keys.insert(binary);
  }
  socket.set(zmq::sockopt::zap_domain, ZapHandler::instance().add_domain(std::move(keys)));
}

long long refused_clients() { return ZapHandler::instance().refused(); }

}  // namespace rigsense::rig::detail

long long rigsense::rig::curve_clients_refused() { return detail::refused_clients(); }
