// Options I/O shared by every stage's option struct: one description of the fields (key, unit,
// help, range) drives the JSON reader and writer, the range checks and the GUI's parameter panel,
// so defaults live in the struct alone (design.md, trap 2).
//
// A stage's options describe themselves with VisitFields:
//
//   struct RunOptions {
//     int threads = 0;  // 0: all cores
//     void VisitFields(OptionsVisitor& v) {
//       v.Field("threads", threads, {"", "Worker threads; 0 uses every core", 0, 256});
//     }
//     bool Check(std::string* error) const { return CheckFieldSpecs(*this, error); }
//   };
//
//   RunOptions run;
//   Status s = ReadOptionsFile("run.json", &run);  // unknown keys, wrong types and bad values fail
//   s = WriteOptionsFile("copy.json", run);        // atomic: a reader never sees half a file
#pragma once

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "engine/core/status.h"

namespace perch {

// What a field means. Messages, tooltips and the JSON writer read it; nothing else holds defaults.
struct FieldSpec {
  const char* unit = "";  // SI unit or "px"; empty for dimensionless values
  const char* help = "";  // one sentence: what the value does and why one would change it
  double min = -std::numeric_limits<double>::infinity();  // numeric fields: inclusive range
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices = {};  // string fields: the allowed values; empty = any

  // A string field limited to a set of values: FieldSpec::OneOf("Lens model", {"pinhole", ...}).
  static FieldSpec OneOf(const char* help, std::vector<std::string> allowed) {
    FieldSpec spec;
    spec.help = help;
    spec.choices = std::move(allowed);
    return spec;
  }
};

class OptionsVisitor {
 public:
  using SectionFn = std::function<void(OptionsVisitor&)>;
  virtual ~OptionsVisitor() = default;
  virtual void Field(const char* key, double& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, int& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, bool& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, std::string& value, const FieldSpec& spec) = 0;
  // A point that may be unset (the mission's interest point): JSON [x, y, z] or null; min and
  // max bound each coordinate.
  virtual void Field(const char* key, std::optional<Eigen::Vector3d>& value, const FieldSpec& spec) = 0;
  // A nested options struct: `visit` runs the struct's VisitFields on the visitor it is given.
  virtual void Section(const char* key, const char* help, const SectionFn& visit) = 0;
};

// Binds a section to a struct with a VisitFields member.
template <typename T>
OptionsVisitor::SectionFn VisitSection(T& options) {
  return [&options](OptionsVisitor& v) { options.VisitFields(v); };
}

namespace internal {
// Visitors that only read (writers, checks) see the struct through VisitFields, which takes a
// non-const visitor target; they never assign, so casting const away is safe here.
template <typename T>
OptionsVisitor::SectionFn ReadOnlyRoot(const T& options) {
  return VisitSection(const_cast<T&>(options));
}
std::string ToJson(const OptionsVisitor::SectionFn& root);
// Fills the fields present in `json_text`; every problem is appended to `problems`
// as "key.path: what is wrong".
void FromJson(std::string_view json_text, const OptionsVisitor::SectionFn& root,
              std::vector<std::string>* problems);
bool CheckSpecs(const OptionsVisitor::SectionFn& root, std::string* error);
Status WriteText(const std::string& path, const std::string& text);
Status ReadText(const std::string& path, std::string* text);
Status JoinProblems(std::string_view source, const std::vector<std::string>& problems);
}  // namespace internal

// Pretty-printed JSON with every field, in declaration order, 2-space indent, trailing newline.
template <typename T>
std::string OptionsToJson(const T& options) {
  return internal::ToJson(internal::ReadOnlyRoot(options));
}

// Checks every numeric field against its range and every string field against its choices.
// On failure `*error` names the first bad key: "run.threads: must be in [0, 256], got 300".
template <typename T>
bool CheckFieldSpecs(const T& options, std::string* error) {
  return internal::CheckSpecs(internal::ReadOnlyRoot(options), error);
}

// Parses JSON into a copy of `*out` (missing keys keep their current value), then runs Check().
// Unknown keys, wrong types and values Check() rejects are errors; `*out` changes only on success.
// `source` names the input in messages (usually the file name).
template <typename T>
Status OptionsFromJson(std::string_view json_text, T* out, std::string_view source = "options") {
  T candidate = *out;
  std::vector<std::string> problems;
  internal::FromJson(json_text, VisitSection(candidate), &problems);
  if (problems.empty()) {
    std::string error;
    if (!candidate.Check(&error)) problems.push_back(error);
  }
  if (!problems.empty()) return internal::JoinProblems(source, problems);
  *out = std::move(candidate);
  return Status::Ok();
}

template <typename T>
Status ReadOptionsFile(const std::string& path, T* out) {
  std::string text;
  Status s = internal::ReadText(path, &text);
  if (!s.ok()) return s;
  return OptionsFromJson(text, out, path);
}

template <typename T>
Status WriteOptionsFile(const std::string& path, const T& options) {
  return internal::WriteText(path, OptionsToJson(options));
}

}  // namespace perch
