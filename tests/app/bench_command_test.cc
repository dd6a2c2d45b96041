// `perch bench` as a user meets it: a short run writes the documented JSON layout with every
// stage of timing_ms, the baselines and the scaling figures, all measured (positive); bad
// arguments and an unwritable --out are refused without leaving a file.
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

testing::CommandResult Perch(const std::string& args) {
  return testing::RunCommand(std::string(PERCH_CLI_PATH) + " " + args);
}

TEST(BenchCommandTest, AShortRunWritesTheLayoutWithEveryFigureMeasured) {
  testing::TempDir dir;
  const std::string out = dir.File("bench.json");
  // 150 frames: the field is fitted by about frame 110, so field_update has samples.
  const testing::CommandResult r = Perch("bench --frames 150 --scaling-frames 200 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto doc = nlohmann::json::parse(testing::ReadAll(out));
  for (const char* stage : {"decode", "stereo_front_end", "match", "landing_map", "field_update", "scene_update", "cloud",
                            "evaluation"}) {
    ASSERT_TRUE(doc["stages"].contains(stage)) << stage;
    for (const char* key : {"median_ms", "p90_ms", "median_ms_all_cores"}) {
      EXPECT_GT(doc["stages"][stage][key].get<double>(), 0) << stage << " " << key;
    }
    EXPECT_GE(doc["stages"][stage]["p90_ms"].get<double>(), doc["stages"][stage]["median_ms"].get<double>()) << stage;
  }
  EXPECT_FALSE(doc["stages"].contains("wall")) << "a frame's wall is frame_ms, not a stage";
  EXPECT_GT(doc["frame_ms"]["median"].get<double>(), doc["stages"]["stereo_front_end"]["median_ms"].get<double>());
  EXPECT_GT(doc["replay_fps"].get<double>(), 0);
  EXPECT_GT(doc["replan_ms"]["median"].get<double>(), 0);
  EXPECT_GT(doc["baselines"]["stereo_bm_ms"].get<double>(), 0);
  EXPECT_GT(doc["baselines"]["klt_ms"].get<double>(), 0);
  EXPECT_EQ(doc["scaling"]["frames"], 200);
  EXPECT_GT(doc["scaling"]["per_frame_ms_at_100"].get<double>(), 0);
  EXPECT_GT(doc["scaling"]["per_frame_ms_at_200"].get<double>(), 0);
  EXPECT_GT(doc["scaling"]["peak_rss_mb_at_200"].get<double>(), 10);
}

TEST(BenchCommandTest, BadArgumentsAndAnUnwritableOutputAreRefused) {
  testing::TempDir dir;
  testing::CommandResult r = Perch("bench --frames 10 --scaling-frames 0 --out " + dir.File("a.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("--frames 10: at least 60"));
  r = Perch("bench --frames 60 --scaling-frames 50 --out " + dir.File("a.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("--scaling-frames 50: 0 or at least 200"));
  EXPECT_FALSE(std::filesystem::exists(dir.File("a.json")));
  const std::string missing = dir.File("no/such/folder/bench.json");
  r = Perch("bench --frames 60 --scaling-frames 0 --out " + missing);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr(missing));
  EXPECT_FALSE(std::filesystem::exists(missing));
}

}  // namespace
}  // namespace perch
