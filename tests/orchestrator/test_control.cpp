// The control channel (orchestrator/control.cpp): one request line in, one JSON line out, through the run's
// Unix-domain socket, here with both ends in this process. `swarm status` of a run of more than about 25 robots
// failed with "did not answer" when answers were read with a 4 KiB limit (the answer is ~200 bytes per robot).
#include "orchestrator/control.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <future>
#include <string>

namespace swarm::orchestrator {
namespace {

// Serves one request on `server` and answers it with `answer`; returns the request.
std::string serve_one(ControlServer& server, const nlohmann::json& answer) {
  for (int waited = 0; waited < 100; ++waited) {
    pollfd p{server.fd(), POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    if (auto request = server.accept_request()) {
      server.reply(answer);
      return *request;
    }
  }
  return "";
}

TEST(ControlChannel, AnAnswerOfMegabytesArrivesWhole) {
  ControlServer server(nlohmann::json{{"out", "unused"}});
  // The status of 100,000 robots is about 20 MB; a 4 MB answer stands for it.
  nlohmann::json answer{{"ok", true}, {"robots", nlohmann::json::array()}};
  for (int i = 0; i < 20000; ++i) {
    answer["robots"].push_back({{"robot", "fb" + std::to_string(i)}, {"pid", 100000 + i}, {"alive", true},
                                {"padding", std::string(150, 'x')}});
  }
  auto client = std::async(std::launch::async, [] { return send_control(::getpid(), "status"); });
  EXPECT_EQ(serve_one(server, answer), "status");
  const nlohmann::json received = client.get();
  ASSERT_EQ(received["robots"].size(), 20000u);
  EXPECT_EQ(received["robots"][19999]["robot"], "fb19999");
  EXPECT_EQ(received, answer);
}

TEST(ControlChannel, ARequestLongerThanFourKilobytesIsRefused) {
  ControlServer server(nlohmann::json{{"out", "unused"}});
  auto client = std::async(std::launch::async, [] {
    try {
      send_control(::getpid(), "kill " + std::string(5000, 'a'));
      return std::string("answered");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
  });
  for (int waited = 0; waited < 30; ++waited) {
    pollfd p{server.fd(), POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    EXPECT_FALSE(server.accept_request().has_value());
    break;
  }
  EXPECT_NE(client.get(), "answered");
}

}  // namespace
}  // namespace swarm::orchestrator
