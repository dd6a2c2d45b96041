// Reading what an export needs from a run folder or a perch plan file: a whole replay run is read
// with its start, origin and the field at the touchdown; every missing or malformed part is
// refused with the file and what is wrong, never a crash.
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/file_util.h"
#include "engine/pipeline/run_planning.h"
#include "engine/planning/plan_json.h"
#include "engine/vehicle/export_source.h"
#include "engine/vehicle/exporter.h"
#include "tests/engine/vehicle/vehicle_fixture.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

// A replay run folder of the test landing: trajectory.json, options.json, plan_start.json (with
// the PX4 home as the rig's origin) and a field with one confident observation at the touchdown.
class ExportSourceTest : public ::testing::Test {
 protected:
  std::string MakeRun() {
    const ExportSource s = testing::LandingSource();
    std::filesystem::create_directories(dir_.path() / "run");
    nlohmann::ordered_json traj;
    traj["objective"] = "J1";
    traj["segments"] = nlohmann::ordered_json::array({SegmentJson(s.path.segments[0], s.path.t_end())});
    Write("run/trajectory.json", traj.dump());
    Write("run/options.json", "{}");
    PlanStart start;
    start.t0 = s.start_t;
    start.state = s.start;
    start.rig.name = "test";
    start.rig.camera = CameraModel::Pinhole(752, 480, 300, 300, 375.5, 239.5);
    start.rig.geodetic_origin = testing::Px4Home();
    Write("run/plan_start.json", PlanStartToJson(start));
    FieldOptions field_options;
    ConfidenceField field(field_options, 0.2);
    Eigen::Vector3d touchdown = s.path.SampleAt(s.path.t_end()).position.head<3>();
    touchdown.z() -= PlanningOptions{}.touchdown_offset_m;
    std::vector<FieldObservation> observations;
    for (int i = 0; i < 50; ++i) observations.push_back(FieldObservation{touchdown, 0.9, i});
    field.Add(observations);
    Write("run/field.bin", field.Serialise());
    return dir_.File("run");
  }
  void Write(const std::string& name, const std::string& text) { ASSERT_TRUE(WriteFileAtomically(dir_.File(name), text).ok()); }
  testing::TempDir dir_;
};

TEST_F(ExportSourceTest, AReplayRunGivesItsStartOriginAndTheFieldAtTheTouchdown) {
  StatusOr<ExportSource> s = LoadExportSource(MakeRun());
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->kind, "plan");
  EXPECT_EQ(s->objective, "J1");
  EXPECT_EQ(s->path.segments.size(), 1u);
  EXPECT_DOUBLE_EQ(s->start_t, 20.0);
  ASSERT_TRUE(s->geodetic_origin.has_value());
  EXPECT_DOUBLE_EQ(s->geodetic_origin->latitude_deg, 47.397742);
  ASSERT_TRUE(s->site.has_value());
  EXPECT_NEAR(s->site->mean, 0.9, 1e-9);
  EXPECT_GT(s->site->support, 20);
  EXPECT_THAT(s->site_source, HasSubstr("field.bin"));
}

// A plan held in memory (the GUI's) exports as the same plan read from its run folder would.
TEST_F(ExportSourceTest, APlanInMemoryIsTheSameSourceAsItsRunFolder) {
  StatusOr<ExportSource> from_disk = LoadExportSource(MakeRun());
  ASSERT_TRUE(from_disk.ok()) << from_disk.status().message();
  PlanStart start;
  ASSERT_TRUE(PlanStartFromJson(testing::ReadAll(dir_.File("run/plan_start.json")), "plan_start.json", &start).ok());
  StatusOr<ConfidenceField> field = ConfidenceField::Deserialise(testing::ReadAll(dir_.File("run/field.bin")), "field.bin");
  ASSERT_TRUE(field.ok());
  const ExportSource in_memory =
      ExportSourceOfPlan(from_disk->path.segments[0], "J1", from_disk->options, start, &*field, "the plan shown");
  EXPECT_EQ(in_memory.kind, "plan");
  EXPECT_EQ(in_memory.path.until_s, from_disk->path.until_s);
  EXPECT_EQ(in_memory.start_t, from_disk->start_t);
  EXPECT_EQ(in_memory.start.value, from_disk->start.value);
  ASSERT_TRUE(in_memory.site && in_memory.geodetic_origin);
  EXPECT_EQ(in_memory.site->mean, from_disk->site->mean);
  EXPECT_EQ(in_memory.geodetic_origin->latitude_deg, from_disk->geodetic_origin->latitude_deg);
  StatusOr<PreparedExport> a = PrepareExport(in_memory, ExportRequest{}), b = PrepareExport(*from_disk, ExportRequest{});
  ASSERT_TRUE(a.ok() && b.ok()) << (a.ok() ? b.status().message() : a.status().message());
  EXPECT_EQ(a->review.Reason(), b->review.Reason());
  // Without a field the touchdown's confidence is unknown: the site check says so.
  const ExportSource no_field = ExportSourceOfPlan(from_disk->path.segments[0], "J1", from_disk->options, start, nullptr, "x");
  EXPECT_FALSE(no_field.site.has_value());
  EXPECT_FALSE(PrepareExport(no_field, ExportRequest{}).ok());
}

TEST_F(ExportSourceTest, APlanFileReadsItsRunAndRefusesOneItCannotFind) {
  const std::string run = MakeRun();
  nlohmann::json plan = nlohmann::json::parse(testing::ReadAll(run + "/trajectory.json"));
  plan["run"] = run;
  Write("plan.json", plan.dump());
  StatusOr<ExportSource> s = LoadExportSource(dir_.File("plan.json"));
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->trajectory_file, dir_.File("plan.json"));
  plan["run"] = dir_.File("gone");
  Write("plan.json", plan.dump());
  EXPECT_THAT(LoadExportSource(dir_.File("plan.json")).status().message(), HasSubstr("is not a folder"));
  plan.erase("run");
  Write("plan.json", plan.dump());
  EXPECT_THAT(LoadExportSource(dir_.File("plan.json")).status().message(), HasSubstr("plan.json: run: missing"));
}

TEST_F(ExportSourceTest, EveryMalformedPartIsRefusedByName) {
  const std::string run = MakeRun();
  struct Case {
    std::string file, text, expected;
  };
  const std::vector<Case> cases = {
      {"trajectory.json", "{", "trajectory.json: not valid JSON"},
      {"trajectory.json", R"({"segments": []})", "segments: expected a non-empty array"},
      {"trajectory.json", R"({"segments": [{"t0_s": 0, "duration_s": -1, "order": 1, "coefficients": {}}]})",
       "the duration positive"},
      {"trajectory.json", R"({"segments": [{"t0_s": 0, "duration_s": 1, "order": 1, "coefficients": {"x": [0, 1]}}]})",
       "coefficients.y: expected 2 numbers"},
      {"trajectory.json", R"({"segments": [{"t0_s": "a", "duration_s": 1, "order": 1}]})", "t0_s: expected a number"},
      {"trajectory.json", R"({"objective": 7, "segments": [{"t0_s": 0, "duration_s": 1, "order": 99}]})", "order: must be in"},
      {"plan_start.json", "{}", "plan_start.json"},
      {"options.json", R"({"vehicle": {"radius_m": -1}})", "vehicle.radius_m"},
      {"field.bin", "not a field", "field.bin"},
  };
  for (const Case& c : cases) {
    const std::string path = run + "/" + c.file;
    const std::string before = testing::ReadAll(path);
    Write("run/" + c.file, c.text);
    StatusOr<ExportSource> s = LoadExportSource(run);
    EXPECT_FALSE(s.ok()) << c.file << ": " << c.text;
    EXPECT_THAT(s.status().message(), HasSubstr(c.expected)) << c.file << ": " << c.text;
    Write("run/" + c.file, before);
  }
  std::filesystem::remove(run + "/plan_start.json");
  EXPECT_THAT(LoadExportSource(run).status().message(), HasSubstr("neither a perch replay run"));
  EXPECT_THAT(LoadExportSource(dir_.File("nothing")).status().message(), HasSubstr("no such file"));
}

}  // namespace
}  // namespace perch
