// The control socket under bad input (issue 31): bytes that are not UTF-8, multipart requests,
// oversized requests, wrong types, a handler that throws, and thousands of random and structured
// requests. Every request gets a JSON reply with "ok" (or, over the hard size limit, none), and the
// server keeps answering. Loopback only; every wait bounded.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <zmq.hpp>

#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/control.hpp"

using namespace rigsense::rig;
using nlohmann::json;

namespace {

/// A server whose handler answers "status", throws on "boom", and echoes the command otherwise
/// (as the runner's does: its replies are built from the parsed request).
ControlServer make_server() {
  return ControlServer(
      {"tcp://127.0.0.1:*"},
      [](const std::string& request) {
        const auto j = json::parse(request);
        const std::string cmd = j.is_string() ? j.get<std::string>() : j.at("cmd").get<std::string>();
        if (cmd == "boom") throw std::runtime_error("handler failed");
        if (cmd == "status") return json{{"ok", true}, {"fps", 30}}.dump();
        return json{{"ok", false}, {"error", "unknown cmd '" + cmd + "'"}}.dump();
      },
      wall_time_s);
}

/// The reply to `request` parsed, or a null json on timeout; fails the test if it is not JSON with "ok".
json ask(const std::string& endpoint, const std::string& request, double timeout_s = 2.0) {
  const std::string reply = control_request(endpoint, request, timeout_s);
  if (reply.empty()) return nullptr;
  json j;
  EXPECT_NO_THROW(j = json::parse(reply)) << "reply is not JSON: " << reply;
  EXPECT_TRUE(j.is_object() && j.contains("ok")) << reply;
  return j;
}

void still_answers(const std::string& endpoint) {
  const json status = ask(endpoint, R"({"cmd":"status"})");
  ASSERT_FALSE(status.is_null()) << "the server stopped answering";
  EXPECT_TRUE(status["ok"].get<bool>());
}

}  // namespace

TEST(ControlServer, BytesThatAreNotUtf8GetAnErrorReplyAndTheServerGoesOn) {
  // Each of these once killed the runner (the error reply quoted the bad bytes and threw).
  ControlServer server = make_server();
  for (const std::string request : {std::string("\xa8"), std::string("{\"cmd\":\"status\"}\xff"),
                                    std::string("{\"cmd\":\"st\xc3\x28tus\"}"), std::string("\0\0\0", 3)}) {
    const json reply = ask(server.endpoint(), request);
    ASSERT_FALSE(reply.is_null());
    EXPECT_FALSE(reply["ok"].get<bool>());
    EXPECT_NE(reply["error"].get<std::string>().find("bad request"), std::string::npos) << reply.dump();
  }
  still_answers(server.endpoint());
}

TEST(ControlServer, AMultipartRequestIsRefusedAndTheServerGoesOn) {
  ControlServer server = make_server();
  zmq::context_t context(1);
  zmq::socket_t req(context, zmq::socket_type::req);
  req.set(zmq::sockopt::linger, 0);
  req.connect(server.endpoint());
  req.send(zmq::str_buffer("{\"cmd\":"), zmq::send_flags::sndmore);
  req.send(zmq::str_buffer("\"status\"}"), zmq::send_flags::none);
  zmq::pollitem_t item{req.handle(), 0, ZMQ_POLLIN, 0};
  ASSERT_EQ(zmq::poll(&item, 1, std::chrono::milliseconds(2000)), 1) << "no reply to a two-part request";
  zmq::message_t reply;
  ASSERT_TRUE(req.recv(reply, zmq::recv_flags::dontwait));
  const json j = json::parse(reply.to_string());
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_NE(j["error"].get<std::string>().find("2 parts"), std::string::npos) << j.dump();
  still_answers(server.endpoint());
}

TEST(ControlServer, AnOversizedRequestIsRefusedAndAHugeOneDroppedBeforeItIsHeld) {
  ControlServer server = make_server();
  const std::string big = "{\"cmd\":\"status\",\"pad\":\"" + std::string(100 * 1024, 'x') + "\"}";
  const json reply = ask(server.endpoint(), big);
  ASSERT_FALSE(reply.is_null());
  EXPECT_FALSE(reply["ok"].get<bool>());
  EXPECT_NE(reply["error"].get<std::string>().find("request too large: " + std::to_string(big.size()) +
                                                   " bytes (at most 65536)"),
            std::string::npos)
      << reply.dump();
  // Past 16 x the limit ZeroMQ drops the message and the connection: no reply, nothing held.
  EXPECT_TRUE(ask(server.endpoint(), std::string(2 * 1024 * 1024, ' '), 0.5).is_null());
  still_answers(server.endpoint());
}

TEST(ControlServer, WrongTypesAndAThrowingHandlerGetErrorReplies) {
  ControlServer server = make_server();
  for (const char* request : {"[]", "123", "null", "{}", R"({"cmd":5})", R"({"cmd":null})",
                              R"({"cmd":["status"]})", R"({"cmd":"boom"})", R"("boom")", ""}) {
    const json reply = ask(server.endpoint(), request);
    ASSERT_FALSE(reply.is_null()) << request;
    EXPECT_FALSE(reply["ok"].get<bool>()) << request;
    EXPECT_FALSE(reply["error"].get<std::string>().empty()) << request;
  }
  EXPECT_TRUE(ask(server.endpoint(), R"("status")")["ok"].get<bool>());  // the short form
  const json time = ask(server.endpoint(), R"({"cmd":"time"})");
  EXPECT_TRUE(time["ok"].get<bool>());
  EXPECT_TRUE(time.contains("t_receive_s") && time.contains("t_send_s"));
}

TEST(ControlServer, ThousandsOfRandomAndStructuredRequestsEachGetAReply) {
  ControlServer server = make_server();
  std::mt19937 random(2026);
  const std::vector<std::string> pieces = {"{",    "}",     "[",          "]",           "\"cmd\"",
                                           ":",    ",",     "\"status\"", "\"time\"",    "\"boom\"",
                                           "null", "1e999", "-0",         "\"\\u0000\"", "\"\\ud800\"",
                                           "\xff", "\xc3",  "true",       "\"name\""};
  int answered = 0;
  const int requests = 1500;
  for (int i = 0; i < requests; ++i) {
    std::string request;
    if (i % 2 == 0) {  // random bytes
      std::uniform_int_distribution<int> length(0, 64), byte(0, 255);
      for (int n = length(random); n > 0; --n) request.push_back(char(byte(random)));
    } else {  // structured: JSON-like pieces in random order
      std::uniform_int_distribution<std::size_t> count(1, 12), piece(0, pieces.size() - 1);
      for (std::size_t n = count(random); n > 0; --n) request += pieces[piece(random)];
    }
    const json reply = ask(server.endpoint(), request);
    ASSERT_FALSE(reply.is_null()) << "no reply to request " << i << " (" << request.size() << " bytes)";
    ++answered;
  }
  EXPECT_EQ(answered, requests);
  still_answers(server.endpoint());
}
