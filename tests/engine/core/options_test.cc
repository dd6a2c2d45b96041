// The options machinery on a test struct with every field kind and a nested section.
#include "engine/core/options.h"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>

#include "tests/support/temp_dir.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

struct InnerOptions {
  double radius_m = 0.13;
  std::string mode = "fast";
  void VisitFields(OptionsVisitor& v) {
    v.Field("radius_m", radius_m, {"m", "Vehicle radius", 0.01, 5.0});
    v.Field("mode", mode, FieldSpec::OneOf("Mode", {"fast", "exact"}));
  }
  bool Check(std::string* error) const { return CheckFieldSpecs(*this, error); }
};

struct OuterOptions {
  int count = 40;
  bool enabled = true;
  std::string name = "perch";
  InnerOptions inner;
  void VisitFields(OptionsVisitor& v) {
    v.Field("count", count, {"", "How many", 1, 1000});
    v.Field("enabled", enabled, {"", "On or off"});
    v.Field("name", name, {"", "Free text"});
    v.Section("inner", "Nested", VisitSection(inner));
  }
  // A cross-field rule beyond the ranges, as stages have.
  bool Check(std::string* error) const {
    if (!CheckFieldSpecs(*this, error)) return false;
    if (inner.mode == "exact" && count > 100) {
      *error = "count: must be at most 100 when inner.mode is exact";
      return false;
    }
    return true;
  }
};

TEST(OptionsTest, WritesEveryFieldInDeclarationOrder) {
  const std::string json = OptionsToJson(OuterOptions{});
  EXPECT_EQ(json,
            "{\n  \"count\": 40,\n  \"enabled\": true,\n  \"name\": \"perch\",\n  \"inner\": {\n"
            "    \"radius_m\": 0.13,\n    \"mode\": \"fast\"\n  }\n}\n");
}

TEST(OptionsTest, RoundTripKeepsEveryValueExactly) {
  OuterOptions a;
  a.count = 7;
  a.enabled = false;
  a.name = "quote \" and unicode \xC3\xA9";
  a.inner.radius_m = 0.1 + 0.2;  // not representable in few digits: must survive exactly
  a.inner.mode = "exact";
  OuterOptions b;
  ASSERT_TRUE(OptionsFromJson(OptionsToJson(a), &b).ok());
  EXPECT_EQ(b.count, 7);
  EXPECT_FALSE(b.enabled);
  EXPECT_EQ(b.name, a.name);
  EXPECT_EQ(b.inner.radius_m, a.inner.radius_m);
  EXPECT_EQ(b.inner.mode, "exact");
}

TEST(OptionsTest, MissingKeysKeepDefaults) {
  OuterOptions o;
  ASSERT_TRUE(OptionsFromJson(R"({"inner": {"mode": "exact"}})", &o).ok());
  EXPECT_EQ(o.count, 40);
  EXPECT_EQ(o.inner.radius_m, 0.13);
  EXPECT_EQ(o.inner.mode, "exact");
}

TEST(OptionsTest, UnknownKeysAreErrorsNamingTheKey) {
  OuterOptions o;
  Status s = OptionsFromJson(R"({"cuont": 3, "inner": {"radius": 1}})", &o, "my.json");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("my.json: cuont: unknown key"));
  EXPECT_THAT(s.message(), HasSubstr("my.json: inner.radius: unknown key"));
  EXPECT_THAT(s.message(), HasSubstr("radius_m"));  // the known keys are listed
}

TEST(OptionsTest, WrongTypesAreErrorsNamingTheKey) {
  OuterOptions o;
  struct Case { const char* json; const char* expected; };
  for (const Case& c : {
           Case{R"({"count": "40"})", "count: expected an integer, got a string"},
           Case{R"({"count": 4.5})", "count: expected an integer, got a number with a fraction"},
           Case{R"({"count": 99999999999})", "count: integer out of range"},
           Case{R"({"enabled": 1})", "enabled: expected true or false, got an integer"},
           Case{R"({"name": null})", "name: expected a string, got null"},
           Case{R"({"inner": []})", "inner: expected an object, got an array"},
           Case{R"({"inner": {"radius_m": true}})", "inner.radius_m: expected a number, got a boolean"},
       }) {
    Status s = OptionsFromJson(c.json, &o);
    ASSERT_FALSE(s.ok()) << c.json;
    EXPECT_THAT(s.message(), HasSubstr(c.expected)) << c.json;
  }
}

TEST(OptionsTest, IntegerJsonIsAcceptedForDoubles) {
  OuterOptions o;
  ASSERT_TRUE(OptionsFromJson(R"({"inner": {"radius_m": 1}})", &o).ok());
  EXPECT_EQ(o.inner.radius_m, 1.0);
}

TEST(OptionsTest, BadValuesFailCheckAndLeaveTheTargetUntouched) {
  OuterOptions o;
  Status s = OptionsFromJson(R"({"count": 5, "inner": {"radius_m": 9}})", &o);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("inner.radius_m: must be in [0.01, 5], got 9"));
  EXPECT_EQ(o.count, 40);  // not half-applied
  s = OptionsFromJson(R"({"inner": {"mode": "slow"}})", &o);
  EXPECT_THAT(s.message(), HasSubstr("inner.mode: must be one of fast, exact, got 'slow'"));
  s = OptionsFromJson(R"({"count": 500, "inner": {"mode": "exact"}})", &o);
  EXPECT_THAT(s.message(), HasSubstr("count: must be at most 100 when inner.mode is exact"));
}

TEST(OptionsTest, MalformedJsonIsAnErrorWithItsPosition) {
  OuterOptions o;
  for (const char* text : {"", "{", "{\"count\": 3,}", "[1, 2]", "\xff\xfe", "{\"count\": NaN}",
                           "{\"inner\": {\"radius_m\": 1e999}}"}) {
    Status s = OptionsFromJson(text, &o, "bad.json");
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_THAT(s.message(), HasSubstr("bad.json: ")) << text;
  }
  EXPECT_THAT(OptionsFromJson("{\n\"count\": 3,\n}", &o).message(), HasSubstr("line 3"));
}

TEST(OptionsTest, CheckRejectsNonFiniteValues) {
  OuterOptions o;
  o.inner.radius_m = std::numeric_limits<double>::quiet_NaN();
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("inner.radius_m: must be a finite number"));
}

TEST(OptionsTest, FileRoundTripAndMissingFile) {
  testing::TempDir dir;
  OuterOptions a;
  a.count = 12;
  ASSERT_TRUE(WriteOptionsFile(dir.File("o.json"), a).ok());
  OuterOptions b;
  ASSERT_TRUE(ReadOptionsFile(dir.File("o.json"), &b).ok());
  EXPECT_EQ(b.count, 12);
  Status s = ReadOptionsFile(dir.File("absent.json"), &b);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr("absent.json"));
}

// An optional point (the mission's interest point): [x, y, z] or null, each coordinate checked.
struct PointOptions {
  std::optional<Eigen::Vector3d> point_m;
  void VisitFields(OptionsVisitor& v) { v.Field("point_m", point_m, {"m", "A point", -100, 100}); }
  bool Check(std::string* error) const { return CheckFieldSpecs(*this, error); }
};

TEST(OptionsTest, OptionalPointsRoundTripAsArraysOrNull) {
  PointOptions a;
  EXPECT_EQ(OptionsToJson(a), "{\n  \"point_m\": null\n}\n");
  a.point_m = Eigen::Vector3d(0.1 + 0.2, -4, 3.5);
  PointOptions b;
  ASSERT_TRUE(OptionsFromJson(OptionsToJson(a), &b).ok());
  EXPECT_EQ(*b.point_m, *a.point_m);  // exactly
  ASSERT_TRUE(OptionsFromJson(R"({"point_m": null})", &b).ok());
  EXPECT_FALSE(b.point_m.has_value());
  ASSERT_TRUE(OptionsFromJson(R"({"point_m": [1, 2, 3]})", &b).ok());  // integers are numbers
  EXPECT_EQ(*b.point_m, Eigen::Vector3d(1, 2, 3));
}

TEST(OptionsTest, BadPointsAreErrorsNamingTheKey) {
  struct Case { const char* json; const char* expected; };
  for (const Case& c : {
           Case{R"({"point_m": [1, 2]})", "point_m: expected three numbers [x, y, z] or null, got an array of 2 values"},
           Case{R"({"point_m": [1, "a", 3]})", "point_m: expected three numbers"},
           Case{R"({"point_m": 3})", "point_m: expected three numbers [x, y, z] or null, got an integer"},
           Case{R"({"point_m": [1, 2, 300]})", "point_m: must be in [-100, 100], got 300"},
       }) {
    PointOptions o;
    o.point_m = Eigen::Vector3d(7, 8, 9);
    const Status s = OptionsFromJson(c.json, &o, "p.json");
    ASSERT_FALSE(s.ok()) << c.json;
    EXPECT_THAT(s.message(), HasSubstr(c.expected)) << c.json;
    EXPECT_EQ(*o.point_m, Eigen::Vector3d(7, 8, 9)) << "untouched on failure";
  }
  PointOptions nan;
  nan.point_m = Eigen::Vector3d(0, std::nan(""), 0);
  std::string error;
  EXPECT_FALSE(nan.Check(&error));
  EXPECT_THAT(error, HasSubstr("point_m: must be finite numbers"));
}

}  // namespace
}  // namespace perch
