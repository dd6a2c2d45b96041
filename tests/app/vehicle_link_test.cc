// `perch upload` and `perch stream` against a vehicle Perch shares no code with: the Node.js
// vehicle of tests/peers/mavlink-vehicle on node-mavlink, on loopback, dropping and duplicating
// packets on request. The mission it received is compared with the .plan of the same run, the
// setpoints with the CSV; every way the upload can fail ends cleanly with the vehicle's previous
// mission kept.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/vehicle/mission_files.h"
#include "tests/app/box_run.h"
#include "tests/support/node_vehicle.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::Perch;
using testing::Vehicle;
using Json = nlohmann::json;

class VehicleLinkTest : public ::testing::Test {
 protected:
  // The run first: the vehicle gives up after a second of silence, and making the run takes longer.
  void SetUp() override { ASSERT_FALSE(Run().empty()); }
  static std::string Run() { return testing::BoxRun(); }
  // The mission as the .plan of the same run writes it.
  Mission PlannedMission() {
    const std::string plan = out_.File("landing.plan");
    const testing::CommandResult r = Perch("export " + Run() + " --format plan --out " + plan);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    StatusOr<Mission> m = ReadQgcPlan(testing::ReadAll(plan), plan);
    EXPECT_TRUE(m.ok()) << m.status().message();
    return m.ok() ? *m : Mission{};
  }
  testing::TempDir out_;
};

// The received items against the plan's, to MISSION_ITEM_INT's precision.
void ExpectSameMission(const Json& received, const Mission& planned) {
  ASSERT_EQ(received.size(), planned.items.size());
  for (std::size_t i = 0; i < planned.items.size(); ++i) {
    const Json& r = received[i];
    const MissionItem& p = planned.items[i];
    EXPECT_EQ(r["seq"], i);
    EXPECT_EQ(r["command"], p.command) << i;
    EXPECT_EQ(r["frame"], 6) << i;  // MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    EXPECT_EQ(r["x"].get<long long>(), std::llround(p.latitude_deg * 1e7)) << i;
    EXPECT_EQ(r["y"].get<long long>(), std::llround(p.longitude_deg * 1e7)) << i;
    EXPECT_NEAR(r["z"].get<double>(), p.altitude_m, 1e-5) << i;
    EXPECT_NEAR(r["param4"].get<double>(), p.params[3], 1e-4) << i;
    EXPECT_EQ(r["autocontinue"], 1) << i;
  }
}

// A failed upload says what the vehicle holds, and it does: its previous mission, or — when only
// the acknowledgement of a whole upload was lost — possibly the whole new one; never a part.
// Returns whether the failure came before the last item was asked for.
bool ExpectCleanFailure(const std::string& output, const Json& got, const Mission& planned) {
  if (output.find("read its mission back") != std::string::npos) {
    if (got["mission"] != got["previous_mission"]) ExpectSameMission(got["mission"], planned);
    return false;
  }
  EXPECT_THAT(output, HasSubstr("the vehicle keeps its previous mission"));
  EXPECT_EQ(got["mission"], got["previous_mission"]);
  return true;
}

TEST_F(VehicleLinkTest, TheVehicleReceivesTheMissionOfThePlan) {
  const Mission planned = PlannedMission();
  Vehicle vehicle(out_, "--previous-items 3");
  const testing::CommandResult r = Perch("upload " + Run() + " --udp " + vehicle.Address());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("items accepted by system 1 component 1"));
  const Json got = vehicle.Recorded();
  ExpectSameMission(got["mission"], planned);
  EXPECT_EQ(got["uploads_started"], 1);
  EXPECT_GE(got["heartbeats_from_gcs"].get<int>(), 1);
}

// At 20 % loss each way (and 10 % duplicates), over several seeds: the upload either completes
// with the identical mission or fails with a reason that says what the vehicle holds — never a
// part of the new mission.
TEST_F(VehicleLinkTest, AtTwentyPercentLossTheUploadCompletesIdenticalOrFailsCleanly) {
  const Mission planned = PlannedMission();
  int completed = 0, failed = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    Vehicle vehicle(out_, "--loss 0.2 --duplicate 0.1 --previous-items 3 --seed " + std::to_string(seed));
    const testing::CommandResult r = Perch("upload " + Run() + " --udp " + vehicle.Address());
    const Json got = vehicle.Recorded();
    ASSERT_TRUE(got.is_object()) << "seed " << seed;
    EXPECT_GT(got["dropped_in"].get<int>() + got["dropped_out"].get<int>(), 0) << "seed " << seed << ": nothing was lost";
    if (r.exit_code == 0) {
      ++completed;
      EXPECT_THAT(r.output, HasSubstr("resends"));
      ExpectSameMission(got["mission"], planned);
    } else {
      ++failed;
      EXPECT_EQ(r.exit_code, 1) << r.output;
      ExpectCleanFailure(r.output, got, planned);
    }
  }
  // With five resends of each message, a 20 % loss rarely defeats an upload.
  std::printf("at 20 %% loss: %d of 6 uploads completed identical, %d failed cleanly\n", completed, failed);
  EXPECT_GE(completed, 4) << failed << " of 6 failed";
}

// A link too lossy for the retries allowed: uploads fail part-way, and a vehicle that had part of
// the new mission when the ground station gave up still has its previous one.
TEST_F(VehicleLinkTest, AnUploadThatFailsPartWayLeavesThePreviousMission) {
  const Mission planned = PlannedMission();
  int failed_part_way = 0;
  for (int seed = 1; seed <= 4; ++seed) {
    Vehicle vehicle(out_, "--loss 0.5 --previous-items 3 --seed " + std::to_string(seed));
    const testing::CommandResult r = Perch("upload " + Run() + " --udp " + vehicle.Address() +
                                           " --retries 1 --item-timeout-ms 80 --protocol-timeout-ms 150");
    const Json got = vehicle.Recorded();
    if (r.exit_code == 0) {
      ExpectSameMission(got["mission"], planned);
      continue;
    }
    EXPECT_THAT(r.output, HasSubstr("no answer from the vehicle after 1 resends"));
    if (ExpectCleanFailure(r.output, got, planned) && got["uploads_started"].get<int>() > 0) ++failed_part_way;
  }
  EXPECT_GT(failed_part_way, 0) << "no upload failed after it had begun: the test shows nothing";
}

TEST_F(VehicleLinkTest, AnErrorAckEndsTheUploadWithItsName) {
  Vehicle vehicle(out_, "--previous-items 3 --reject 4");
  const testing::CommandResult r = Perch("upload " + Run() + " --udp " + vehicle.Address());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("the vehicle refused the mission: MAV_MISSION_NO_SPACE"));
  const Json got = vehicle.Recorded();
  EXPECT_EQ(got["mission"], got["previous_mission"]);
  EXPECT_EQ(got["mission"].size(), 3u);
}

TEST_F(VehicleLinkTest, ExhaustedRetriesEndCleanlyAndCancelTheUpload) {
  Vehicle vehicle(out_, "--previous-items 3 --ignore-count");
  const testing::CommandResult r =
      Perch("upload " + Run() + " --udp " + vehicle.Address() + " --protocol-timeout-ms 150");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("no answer from the vehicle after 5 resends of MISSION_COUNT"));
  const Json got = vehicle.Recorded();
  EXPECT_EQ(got["mission"], got["previous_mission"]);
}

TEST_F(VehicleLinkTest, WithoutAVehicleTheUploadSaysSo) {
  // A port nobody listens on: the vehicle's own, after it has exited.
  std::string address;
  {
    Vehicle vehicle(out_, "");
    address = vehicle.Address();
    vehicle.Recorded();
  }
  const testing::CommandResult r = Perch("upload " + Run() + " --udp " + address + " --heartbeat-timeout-ms 400");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("no vehicle HEARTBEAT within 400 ms"));
  EXPECT_THAT(Perch("upload " + Run() + " --udp nowhere").output, HasSubstr("--udp nowhere: expected HOST:PORT"));
}

std::vector<std::vector<double>> CsvRows(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    std::vector<double> row;
    std::stringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

TEST_F(VehicleLinkTest, TheStreamedSetpointsAreTheCsvsInNed) {
  const std::string csv = out_.File("setpoints.csv");
  ASSERT_EQ(Perch("export " + Run() + " --format csv --frame ned --offset 1,2,-0.5 --rate 10 --out " + csv).exit_code, 0);
  const std::vector<std::vector<double>> rows = CsvRows(testing::ReadAll(csv));
  Vehicle vehicle(out_, "--duplicate 0.2 --seed 5");
  const testing::CommandResult r = Perch("stream " + Run() + " --udp " + vehicle.Address() + " --offset 1,2,-0.5 --rate 10");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Hz) to system 1 component 1"));
  const Json got = vehicle.Recorded();
  // Duplicated datagrams arrive twice: one setpoint per time.
  std::vector<Json> setpoints;
  for (const Json& s : got["setpoints"]) {
    if (setpoints.empty() || setpoints.back()["time_boot_ms"] != s["time_boot_ms"]) setpoints.push_back(s);
  }
  ASSERT_EQ(setpoints.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Json& s = setpoints[i];
    EXPECT_NEAR(s["time_boot_ms"].get<double>() / 1000, rows[i][0], 1e-3) << i;
    const char* keys[] = {"x", "y", "z", "yaw", "vx", "vy", "vz"};
    for (int k = 0; k < 7; ++k) EXPECT_NEAR(s[keys[k]].get<double>(), rows[i][k + 1], 2e-5) << keys[k] << " at " << i;
    EXPECT_EQ(s["type_mask"], 0x9C0);  // position, velocity and yaw; no acceleration, no yaw rate
    EXPECT_EQ(s["coordinate_frame"], 1);  // MAV_FRAME_LOCAL_NED
    EXPECT_EQ(s["target_system"], 1);
  }
  // Below PX4's 2 Hz the stream is refused before anything is sent.
  const testing::CommandResult slow = Perch("stream " + Run() + " --udp 127.0.0.1:9 --rate 1");
  EXPECT_EQ(slow.exit_code, 1);
  EXPECT_THAT(slow.output, HasSubstr("setpoint_rate_hz"));
}

}  // namespace
}  // namespace perch
