// A checked reader over a parsed JSON document for the session format: every accessor validates
// type and finiteness, and reports each problem as "FILE: FIELD: what is wrong" instead of
// throwing, so one pass lists everything that is wrong with a file.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/core/geometry.h"
#include "engine/core/options.h"
#include "engine/session/session.h"

namespace perch::session_internal {

using Json = nlohmann::ordered_json;

class JsonReader {
 public:
  JsonReader(std::string file, ValidationReport* report) : file_(std::move(file)), report_(report) {}

  void Error(const std::string& field, const std::string& message);
  void Warning(const std::string& field, const std::string& message);
  int errors() const { return errors_; }
  const std::string& file() const { return file_; }

  // The member `key` of `object` (at `path`); nullptr when absent (an error if `required`).
  const Json* Member(const Json& object, const char* key, const std::string& path, bool required);
  // Typed members: false (with a reported problem) when missing-and-required, mistyped or
  // non-finite. Optional members that are absent return false without a problem.
  bool Number(const Json& object, const char* key, const std::string& path, double* out,
              bool required = true);
  bool Integer(const Json& object, const char* key, const std::string& path, long long* out,
               bool required = true);
  bool String(const Json& object, const char* key, const std::string& path, std::string* out,
              bool required = true);
  bool Boolean(const Json& object, const char* key, const std::string& path, bool* out,
               bool required = true);
  bool Vector(const Json& object, const char* key, const std::string& path, int size, double* out,
              bool required = true);
  // {"position_m": [x, y, z], "quaternion_wxyz": [w, x, y, z]}, quaternion unit within tolerance.
  bool ReadPose(const Json& object, const char* key, const std::string& path, Pose* out,
                bool required = true);

 private:
  std::string file_;
  ValidationReport* report_;
  int errors_ = 0;
};

std::string Join(const std::string& path, const std::string& key);
std::string Index(const std::string& path, std::size_t i);
Json PoseToJson(const Pose& pose);
Json VectorToJson(const Eigen::Vector3d& v);

// An options problem ("key.path: what is wrong") reported as the field `block`.key.path.
void ReportOptionsProblem(JsonReader& r, const std::string& block, const std::string& problem);

// Fills `*options` (a struct with VisitFields and Check, engine/core/options.h) from the object
// `block`: the keys it leaves out keep their values. False, with every problem reported under
// `name` and `*options` unchanged, when anything is wrong (unknown keys included).
template <typename T>
bool ReadOptionsBlock(JsonReader& r, const Json& block, const std::string& name, T* options) {
  if (!block.is_object()) {
    r.Error(name, "expected an object");
    return false;
  }
  std::vector<std::string> problems;
  T candidate = *options;
  internal::FromJson(block.dump(), VisitSection(candidate), &problems);
  std::string error;
  if (problems.empty() && !candidate.Check(&error)) problems.push_back(error);
  for (const std::string& p : problems) ReportOptionsProblem(r, name, p);
  if (!problems.empty()) return false;
  *options = std::move(candidate);
  return true;
}

}  // namespace perch::session_internal
