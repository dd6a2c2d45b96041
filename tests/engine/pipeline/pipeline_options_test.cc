#include "engine/pipeline/pipeline_options.h"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

namespace perch {
namespace {

using ::testing::HasSubstr;

TEST(PipelineOptionsTest, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(PipelineOptions{}.Check(&error)) << error;
  EXPECT_TRUE(RunOptions{}.Check(&error)) << error;
}

TEST(PipelineOptionsTest, JsonRoundTrip) {
  PipelineOptions a;
  a.run.threads = 3;
  a.run.log_level = "debug";
  PipelineOptions b;
  ASSERT_TRUE(OptionsFromJson(OptionsToJson(a), &b).ok());
  EXPECT_EQ(OptionsToJson(b), OptionsToJson(a));
  EXPECT_EQ(b.run.threads, 3);
  EXPECT_EQ(b.run.log_level, "debug");
}

TEST(PipelineOptionsTest, CheckNamesTheSectionAndKey) {
  PipelineOptions o;
  o.run.threads = -1;
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("run.threads: must be in [0, 256], got -1"));
  o = PipelineOptions{};
  o.run.log_level = "loud";
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("run.log_level: must be one of debug, info"));
}

TEST(PipelineOptionsTest, DefaultsDumpListsEverySection) {
  const std::string json = OptionsToJson(PipelineOptions{});
  EXPECT_THAT(json, HasSubstr("\"run\": {"));
  EXPECT_THAT(json, HasSubstr("\"threads\": 0"));
}

}  // namespace
}  // namespace perch
