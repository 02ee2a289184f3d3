// ZeroMQ on 127.0.0.1 only, every wait bounded: PUB/SUB of JSON messages with the JSONL log, the
// REP control socket, NTP-style clock offsets against a node with a skewed clock, loopback-only
// binds, CURVE.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "rigsense/core/errors.hpp"
#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/clock_offset.hpp"
#include "rigsense/rig/control.hpp"
#include "rigsense/rig/node_people.hpp"
#include "rigsense/rig/primitive_topics.hpp"
#include "rigsense/rig/publisher.hpp"
#include "rigsense/rig/subscriber.hpp"
#include "scratch_dir.hpp"

using namespace rigsense::rig;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  return rigsense::testing::process_scratch_dir("rigsense_rig_test") / name;
}

Message sample(int number, double t) {
  Message m;
  m.topic = primitive_topic(number);
  m.function = std::string(kPrimitiveTopics[number - 1].function);
  m.timestamp_s = t;
  m.vector = {1.5, -2.0, std::nan("")};
  m.state = 1;
  m.source = "test";
  return m;
}
}  // namespace

TEST(PrimitiveTopics, TwentyFiveDistinctSeedPortNames) {
  std::set<std::string> topics;
  for (const auto& p : kPrimitiveTopics) {
    topics.insert(std::string(p.topic));
    EXPECT_EQ(std::string(p.topic).rfind("/sensoryInterpretation/", 0), 0u);
    EXPECT_EQ(std::string(p.topic).substr(std::string(p.topic).size() - 2), ":o");
  }
  EXPECT_EQ(topics.size(), 25u);
  EXPECT_EQ(primitive_topic(2), "/sensoryInterpretation/getArmAngle:o");
  EXPECT_THROW(primitive_topic(26), rigsense::InvalidArgument);
}

TEST(Message, JsonRoundTripKeepsNanAsNull) {
  Message m = sample(2, 12.25);
  m.text = "hello robot";
  m.latency_s = 0.004;
  const std::string json = to_json(m);
  EXPECT_NE(json.find("null"), std::string::npos);
  const Message back = message_from_json(json);
  EXPECT_EQ(back.topic, m.topic);
  EXPECT_DOUBLE_EQ(back.timestamp_s, 12.25);
  ASSERT_EQ(back.vector.size(), 3u);
  EXPECT_DOUBLE_EQ(back.vector[1], -2.0);
  EXPECT_TRUE(std::isnan(back.vector[2]));
  EXPECT_EQ(back.text, "hello robot");
  EXPECT_NEAR(back.latency_s, 0.004, 1e-12);
  EXPECT_THROW(message_from_json("{\"topic\": 1"), rigsense::InvalidArgument);
  EXPECT_THROW(message_from_json("{\"timestamp_s\": 1e309}"), rigsense::InvalidArgument);  // out_of_range
  // Fields of the wrong type are malformed messages too (they escaped as json::type_error).
  EXPECT_THROW(message_from_json(R"({"topic": 1, "timestamp_s": 0, "vector": [], "state": 0})"),
               rigsense::InvalidArgument);
  EXPECT_THROW(message_from_json(R"({"topic": "t", "timestamp_s": 0, "vector": [], "state": "x"})"),
               rigsense::InvalidArgument);
  EXPECT_THROW(message_from_json(R"({"topic": "t", "timestamp_s": 0, "vector": [], "state": 0, "text": 5})"),
               rigsense::InvalidArgument);
  Message bytes;
  bytes.topic = "/t";
  bytes.text = "caf\xe9";  // Latin-1, not UTF-8
  EXPECT_EQ(message_from_json(to_json(bytes)).text, "caf\xef\xbf\xbd");
  EXPECT_THROW(message_from_json("{\"topic\": \"x\"}"), rigsense::InvalidArgument);
}

TEST(NodePeople, RoundTripKeepsIdsChildAndUnusableJointsAndRejectsABadLength) {
  std::vector<rigsense::world::Person> people(2);
  for (int k = 0; k < 2; ++k) {
    people[std::size_t(k)].id = 7 + k;
    people[std::size_t(k)].is_child = k == 1;
    for (int j = 0; j < rigsense::world::kJointCount; ++j)
      people[std::size_t(k)].skeleton_in_world.joints[std::size_t(j)] = Eigen::Vector3d(k, j, 0.5 * j);
  }
  people[0].skeleton_in_world.joints[3] = Eigen::Vector3d::Constant(std::nan(""));
  // Through the wire's JSON too: NaN travels as null and comes back as NaN.
  Message m;
  m.vector = encode_node_people(people);
  ASSERT_EQ(m.vector.size(), 1u + 2u * std::size_t(kNodePersonValues));
  // A person kept while hidden (last seen before the instant) is not sent: it is no observation.
  std::vector<rigsense::world::Person> with_hidden = people;
  with_hidden.push_back(people[0]);
  with_hidden.back().id = 9;
  with_hidden.back().unseen_s = 0.5;
  const auto without_hidden = encode_node_people(with_hidden);
  ASSERT_EQ(without_hidden.size(), m.vector.size());
  EXPECT_EQ(without_hidden[0], 2);
  EXPECT_EQ(without_hidden[1 + std::size_t(kNodePersonValues)], 8);  // the second person sent is id 8
  const auto back = decode_node_people(message_from_json(to_json(m)).vector);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].id, 7);
  EXPECT_EQ(back[1].id, 8);
  EXPECT_FALSE(back[0].is_child);
  EXPECT_TRUE(back[1].is_child);
  EXPECT_TRUE(back[0].skeleton_in_world.joints[3].hasNaN());
  EXPECT_EQ(back[1].skeleton_in_world.joints[9], Eigen::Vector3d(1, 9, 4.5));
  EXPECT_TRUE(decode_node_people({0}).empty());

  std::vector<double> cut = m.vector;
  cut.pop_back();
  try {
    decode_node_people(cut);
    FAIL() << "a cut-off people vector was accepted";
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("people: holds 64 values; 2 people need 65"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(decode_node_people({}), rigsense::InvalidArgument);
  EXPECT_THROW(decode_node_people({-1}), rigsense::InvalidArgument);
  EXPECT_THROW(decode_node_people({1.5}), rigsense::InvalidArgument);
}

TEST(Endpoint, NonLoopbackBindMustBeExplicit) {
  EXPECT_TRUE(is_loopback_endpoint("tcp://127.0.0.1:5560"));
  EXPECT_TRUE(is_loopback_endpoint("ipc:///tmp/x"));
  EXPECT_FALSE(is_loopback_endpoint("tcp://0.0.0.0:5560"));
  EXPECT_FALSE(is_loopback_endpoint("tcp://*:5560"));
  EXPECT_THROW(check_bind({"tcp://*:5560"}, "publish"), rigsense::InvalidArgument);
  // remote and in plain text: refused unless asked for by name (the runner then warns)
  try {
    check_bind({"tcp://*:5560", true}, "publish");
    FAIL() << "a remote bind without CURVE was accepted";
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("no CURVE keys"), std::string::npos) << e.what();
  }
  EndpointOptions plaintext("tcp://*:5560", true);
  plaintext.allow_plaintext = true;
  EXPECT_NO_THROW(check_bind(plaintext, "publish"));
  EXPECT_TRUE(plaintext.remote_plaintext());
  const auto [public_key, secret_key] = curve_keypair();
  EXPECT_NO_THROW(
      check_bind({"tcp://*:5560", true, {public_key, secret_key, "", "", {public_key}}}, "publish"));
  // ports that do not exist (99999 once bound 34463), and * for any free one
  EXPECT_THROW(check_bind({"tcp://127.0.0.1:99999"}, "publish"), rigsense::InvalidArgument);
  EXPECT_THROW(check_bind({"tcp://127.0.0.1:0"}, "publish"), rigsense::InvalidArgument);
  EXPECT_THROW(check_bind({"tcp://127.0.0.1:port"}, "publish"), rigsense::InvalidArgument);
  EXPECT_NO_THROW(check_bind({"tcp://127.0.0.1:*"}, "publish"));
  // an ipc path that is a file: binding would replace it
  const auto file = scratch("not-a-socket");
  fs::create_directories(file.parent_path());
  std::ofstream(file) << "keep me";
  EXPECT_THROW(check_bind({"ipc://" + file.string()}, "publish"), rigsense::InvalidArgument);
  EXPECT_NO_THROW(check_bind({"ipc://" + scratch("fresh.sock").string()}, "publish"));
  // ... and only in a folder of this user's that others cannot write to: not /tmp, not a folder
  // its group may write, not one that does not exist
  const auto refusal = [](const std::string& endpoint) {
    try {
      check_bind({endpoint}, "publish");
    } catch (const rigsense::InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refusal("ipc:///tmp/rigsense-test.sock").find("writable by it alone"), std::string::npos);
  const auto shared = scratch("group-writable");
  fs::create_directories(shared);
  fs::permissions(shared, fs::perms::owner_all | fs::perms::group_all);
  EXPECT_NE(refusal("ipc://" + (shared / "x.sock").string()).find("writable by it alone"), std::string::npos);
  EXPECT_NE(refusal("ipc://" + scratch("missing/x.sock").string()).find("does not exist"), std::string::npos);
}

namespace {
/// A listening Unix stream socket at `path`: another program's socket, as ZeroMQ's ipc and most
/// daemons make them. Closing it leaves the file behind (a stale socket).
int listen_at(const fs::path& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(fd, 4) != 0)
    return -1;
  return fd;
}

bool accepts_connections(const fs::path& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  ::close(fd);
  return ok;
}
}  // namespace

TEST(Endpoint, AnIpcSocketAnotherProgramListensOnIsNeverReplaced) {
  // Binding ipc://PATH on a live socket unlinked it and bound in its place: the other program's
  // clients got "Connection refused" from then on (issue 31).
  const fs::path path = scratch("other-program.sock");
  fs::create_directories(path.parent_path());
  fs::remove(path);
  const int other = listen_at(path);
  ASSERT_GE(other, 0) << std::strerror(errno);
  PublisherOptions options;
  options.bind.endpoint = "ipc://" + path.string();
  try {
    Publisher publisher(options);
    FAIL() << "a publisher bound over another program's live socket";
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("another program listens on it"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ControlServer(
                   options.bind, [](const std::string&) { return std::string("{}"); }, wall_time_s),
               rigsense::InvalidArgument);
  EXPECT_TRUE(accepts_connections(path));  // the other program's socket still works
  {
    // a ZeroMQ socket of this process is just as live
    PublisherOptions first_options;
    first_options.bind.endpoint = "ipc://" + scratch("first.sock").string();
    Publisher first(first_options);
    EXPECT_THROW(check_bind({"ipc://" + scratch("first.sock").string()}, "publish"),
                 rigsense::InvalidArgument);
  }
  // the program ends without removing its socket: nobody listens, the stale file is replaced
  ::close(other);
  ASSERT_TRUE(fs::is_socket(path));
  EXPECT_FALSE(accepts_connections(path));
  Publisher publisher(options);
  Subscriber subscriber({publisher.endpoint()}, {"/sensoryInterpretation/"});
  bool heard = false;
  for (int i = 0; i < 200 && !heard; ++i) {
    publisher.publish(sample(1, i));
    heard = subscriber.receive(0.01).has_value();
  }
  EXPECT_TRUE(heard);
}

TEST(Curve, KeysWithoutAllowedClientsAreRefusedNamingTheKeyUnlessAnyClientIsAskedFor) {
  // CURVE alone authenticates the server only, and its public key is no secret: with keys and no
  // curve.allowed_clients, any client that knew it got every message and its commands worked.
  const auto [server_public, server_secret] = curve_keypair();
  for (const char* what : {"control", "publish"}) {
    EndpointOptions bind("tcp://127.0.0.1:*");
    bind.curve.server_public = server_public;
    bind.curve.server_secret = server_secret;
    try {
      check_bind(bind, what);
      FAIL() << what << ": CURVE keys without allowed_clients were accepted";
    } catch (const rigsense::InvalidArgument& e) {
      const std::string text = e.what();
      EXPECT_NE(text.find("no curve.allowed_clients"), std::string::npos) << text;
      EXPECT_NE(text.find(server_public), std::string::npos) << text;  // names the key
      EXPECT_NE(text.find("allow_any_client"), std::string::npos) << text;
    }
    bind.curve.allow_any_client = true;
    EXPECT_NO_THROW(check_bind(bind, what));
  }
  EndpointOptions control("tcp://127.0.0.1:*");
  control.curve.server_public = server_public;
  control.curve.server_secret = server_secret;
  EXPECT_THROW(ControlServer(
                   control, [](const std::string&) { return std::string("{}"); }, wall_time_s),
               rigsense::InvalidArgument);
}

TEST(Publisher, EveryMessageReachesTheSubscriberAndTheLog) {
  const auto log = scratch("pubsub.jsonl");
  fs::remove(log);
  PublisherOptions options;
  options.bind.endpoint = "tcp://127.0.0.1:*";
  options.jsonl_log = log.string();
  Publisher publisher(options);
  Subscriber subscriber({publisher.endpoint()}, {"/sensoryInterpretation/"});
  // PUB/SUB joins late: publish a probe until the subscription is live (bounded).
  bool joined = false;
  for (int i = 0; i < 200 && !joined; ++i) {
    publisher.publish(sample(1, 0));
    joined = subscriber.receive(0.01).has_value();
  }
  ASSERT_TRUE(joined);
  while (subscriber.receive(0.05)) {
  }
  const std::int64_t before = publisher.published();
  for (int k = 0; k < 10; ++k) {
    for (int f = 1; f <= 25; ++f) publisher.publish(sample(f, k * 0.1));
  }
  std::set<std::string> seen;
  int received = 0;
  while (auto m = subscriber.receive(0.5)) {
    seen.insert(m->topic);
    ++received;
    if (received == 250) break;
  }
  EXPECT_EQ(received, 250);
  EXPECT_EQ(seen.size(), 25u);
  publisher.close();
  std::ifstream in(log);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    EXPECT_NO_THROW(message_from_json(line));
    ++lines;
  }
  EXPECT_EQ(lines, before + 250);
}

TEST(Publisher, ASlowSubscriberNeverBlocksThePublisherNorCostsALogLine) {
  const auto log = scratch("slow.jsonl");
  fs::remove(log);
  PublisherOptions options;
  options.bind.endpoint = "tcp://127.0.0.1:*";
  options.jsonl_log = log.string();
  options.send_high_water_mark = 50;
  Publisher publisher(options);
  Subscriber slow({publisher.endpoint()}, {});  // never reads
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const double start = monotonic_time_s();
  for (int i = 0; i < 20000; ++i) publisher.publish(sample(1 + i % 25, i));
  const double elapsed = monotonic_time_s() - start;
  EXPECT_LT(elapsed, 5.0);  // it would hang forever if a full subscriber blocked it
  publisher.close();
  std::ifstream in(log);
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  EXPECT_EQ(lines, 20000);
}

TEST(ControlServer, AnswersStatusAndRejectsBadRequests) {
  ControlServer server(
      {"tcp://127.0.0.1:*"},
      [](const std::string& request) {
        const auto j = nlohmann::json::parse(request);
        if (j.value("cmd", "") == "status") return std::string(R"({"ok":true,"fps":30})");
        return std::string(R"({"ok":false,"error":"unknown cmd"})");
      },
      wall_time_s);
  const auto reply = nlohmann::json::parse(control_request(server.endpoint(), R"({"cmd":"status"})", 2.0));
  EXPECT_TRUE(reply["ok"].get<bool>());
  EXPECT_EQ(reply["fps"].get<int>(), 30);
  const auto bad = nlohmann::json::parse(control_request(server.endpoint(), "not json", 2.0));
  EXPECT_FALSE(bad["ok"].get<bool>());
  EXPECT_EQ(control_request("tcp://127.0.0.1:1", R"({"cmd":"status"})", 0.2), "");  // nobody there: times out
}

TEST(ClockOffset, MeasuresASkewedNodeClockOverTheControlSocket) {
  const double skew_s = 3.25;  // the node's wall clock runs 3.25 s ahead
  ControlServer node(
      {"tcp://127.0.0.1:*"}, [](const std::string&) { return std::string("{}"); },
      [&] { return wall_time_s() + skew_s; });
  ClockOffsetEstimator estimator;
  for (int i = 0; i < 5; ++i) {
    double t0, t1, t2, t3;
    ASSERT_TRUE(probe_clock(node.endpoint(), wall_time_s, 2.0, t0, t1, t2, t3));
    estimator.add(t0, t1, t2, t3);
  }
  EXPECT_NEAR(estimator.offset_s(), skew_s, 0.005);
  EXPECT_LT(estimator.uncertainty_s(), 0.005);
  EXPECT_NEAR(estimator.to_local(100.0 + skew_s), 100.0, 0.005);
}

TEST(ClockOffset, KeepsTheLowestDelaySample) {
  ClockOffsetEstimator estimator(4);
  estimator.add(0.0, 10.05, 10.05, 0.1);   // symmetric 50 ms each way: offset 10
  estimator.add(1.0, 11.30, 11.30, 1.32);  // asymmetric, 320 ms round trip: biased
  EXPECT_NEAR(estimator.offset_s(), 10.0, 1e-9);
  EXPECT_NEAR(estimator.uncertainty_s(), 0.05, 1e-9);
}

TEST(Curve, EncryptedPubSubWorksAndAPlainSubscriberHearsNothing) {
  const auto [server_public, server_secret] = curve_keypair();
  const auto [client_public, client_secret] = curve_keypair();
  PublisherOptions options;
  options.bind.endpoint = "tcp://127.0.0.1:*";
  options.bind.curve = {server_public, server_secret, "", "", {},
                        true};  // allow_any_client: encryption alone
  Publisher publisher(options);
  Subscriber good({publisher.endpoint()}, {}, CurveKeys{server_public, "", client_public, client_secret});
  Subscriber plain({publisher.endpoint()}, {});
  bool heard = false;
  for (int i = 0; i < 200 && !heard; ++i) {
    publisher.publish(sample(3, i));
    heard = good.receive(0.01).has_value();
  }
  EXPECT_TRUE(heard);
  EXPECT_FALSE(plain.receive(0.2).has_value());
}

TEST(Curve, OnlyTheAllowedClientsAreServedAndTheOthersAreRefused) {
  // CURVE alone served any client that knew the server's public key (issue 31).
  const auto [server_public, server_secret] = curve_keypair();
  const auto [friend_public, friend_secret] = curve_keypair();
  const auto [stranger_public, stranger_secret] = curve_keypair();
  PublisherOptions options;
  options.bind.endpoint = "tcp://127.0.0.1:*";
  options.bind.curve = {server_public, server_secret, "", "", {friend_public}};
  Publisher publisher(options);
  Subscriber good({publisher.endpoint()}, {}, CurveKeys{server_public, "", friend_public, friend_secret});
  Subscriber stranger({publisher.endpoint()}, {},
                      CurveKeys{server_public, "", stranger_public, stranger_secret});
  const long long refused_before = curve_clients_refused();
  bool heard = false, overheard = false;
  for (int i = 0; i < 200 && !heard; ++i) {
    publisher.publish(sample(3, i));
    heard = good.receive(0.01).has_value();
  }
  for (int i = 0; i < 20; ++i) {
    publisher.publish(sample(3, 1000 + i));
    overheard = overheard || stranger.receive(0.01).has_value();
  }
  EXPECT_TRUE(heard);
  EXPECT_FALSE(overheard);
  EXPECT_GT(curve_clients_refused(), refused_before);

  // the control socket: the stranger's command never reaches the handler
  std::atomic<int> handled{0};
  EndpointOptions control("tcp://127.0.0.1:*");
  control.curve = {server_public, server_secret, "", "", {friend_public}};
  ControlServer server(
      control,
      [&](const std::string&) {
        ++handled;
        return std::string(R"({"ok":true})");
      },
      wall_time_s);
  EXPECT_EQ(control_request(server.endpoint(), R"({"cmd":"stop"})", 0.5,
                            CurveKeys{server_public, "", stranger_public, stranger_secret}),
            "");
  EXPECT_EQ(handled.load(), 0);
  EXPECT_EQ(control_request(server.endpoint(), R"({"cmd":"stop"})", 2.0,
                            CurveKeys{server_public, "", friend_public, friend_secret}),
            R"({"ok":true})");
  EXPECT_EQ(handled.load(), 1);
  // a key that is not Z85, and allowed clients without server keys: refused naming the field
  options.bind.curve.allowed_clients = {"not-a-key"};
  EXPECT_THROW(Publisher{options}, rigsense::InvalidArgument);
  EndpointOptions keyless("tcp://127.0.0.1:*");
  keyless.curve.allowed_clients = {friend_public};
  EXPECT_THROW(check_bind(keyless, "publish"), rigsense::InvalidArgument);
}
