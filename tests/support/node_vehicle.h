// The test vehicle: the Node.js MAVLink vehicle of tests/peers/mavlink-vehicle (node-mavlink, a
// MAVLink implementation Perch shares no code with), started on loopback for one test. The
// including target defines PERCH_PEER_VEHICLE_JS (its script) and PERCH_PEER_NODE_MODULES (where
// packaging/install-test-peers.sh put its npm packages).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.h"

namespace perch::testing {

// The vehicle, started with `flags`; its port is the first line it prints. Recorded() waits for it
// to fall idle and exit, then reads what it received.
class Vehicle {
 public:
  Vehicle(const TempDir& dir, const std::string& flags) : record_(dir.File("vehicle.json")) {
    if (!std::filesystem::exists(std::string(PERCH_PEER_NODE_MODULES) + "/node-mavlink")) {
      ADD_FAILURE() << "node-mavlink is not installed in " << PERCH_PEER_NODE_MODULES
                    << ": run bash packaging/install-test-peers.sh BUILD_DIR (the Quick start's test command does)";
      return;
    }
    const std::string command = "NODE_PATH=" + std::string(PERCH_PEER_NODE_MODULES) + " node " + PERCH_PEER_VEHICLE_JS +
                                " --record " + record_ + " --idle-ms 1200 " + flags;
    pipe_ = ::popen(command.c_str(), "r");
    char line[64] = {0};
    if (pipe_ && std::fgets(line, sizeof line, pipe_)) port_ = std::atoi(line);
    if (port_ <= 0) ADD_FAILURE() << "the vehicle did not start: " << command;
  }
  ~Vehicle() {
    if (pipe_) ::pclose(pipe_);
  }
  std::string Address() const { return "127.0.0.1:" + std::to_string(port_); }
  nlohmann::json Recorded() {
    if (pipe_) ::pclose(pipe_);
    pipe_ = nullptr;
    return std::filesystem::exists(record_) ? nlohmann::json::parse(ReadAll(record_)) : nlohmann::json();
  }

 private:
  std::string record_;
  FILE* pipe_ = nullptr;
  int port_ = 0;
};

}  // namespace perch::testing
