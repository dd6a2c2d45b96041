#include "engine/core/options.h"

#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/core/file_util.h"

namespace perch::internal {
namespace {

using nlohmann::ordered_json;

// The reader's picture of a JSON value, for messages: "expected a number, got a string".
const char* JsonTypeName(const ordered_json& j) {
  switch (j.type()) {
    case ordered_json::value_t::null: return "null";
    case ordered_json::value_t::object: return "an object";
    case ordered_json::value_t::array: return "an array";
    case ordered_json::value_t::string: return "a string";
    case ordered_json::value_t::boolean: return "a boolean";
    case ordered_json::value_t::number_integer:
    case ordered_json::value_t::number_unsigned: return "an integer";
    case ordered_json::value_t::number_float: return "a number with a fraction";
    default: return "an unsupported value";
  }
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

class JsonWriter : public OptionsVisitor {
 public:
  explicit JsonWriter(ordered_json* out) : out_(out) {}
  void Field(const char* key, double& v, const FieldSpec&) override { (*out_)[key] = v; }
  void Field(const char* key, int& v, const FieldSpec&) override { (*out_)[key] = v; }
  void Field(const char* key, bool& v, const FieldSpec&) override { (*out_)[key] = v; }
  void Field(const char* key, std::string& v, const FieldSpec&) override { (*out_)[key] = v; }
  void Field(const char* key, std::optional<Eigen::Vector3d>& v, const FieldSpec&) override {
    (*out_)[key] = v ? ordered_json::array({v->x(), v->y(), v->z()}) : ordered_json(nullptr);
  }
  void Section(const char* key, const char*, const SectionFn& visit) override {
    ordered_json child = ordered_json::object();
    JsonWriter writer(&child);
    visit(writer);
    (*out_)[key] = std::move(child);
  }

 private:
  ordered_json* out_;
};

class JsonReader : public OptionsVisitor {
 public:
  JsonReader(const ordered_json& object, std::string prefix, std::vector<std::string>* problems)
      : object_(object), prefix_(std::move(prefix)), problems_(problems) {}

  void Field(const char* key, double& v, const FieldSpec&) override {
    if (const ordered_json* j = Find(key)) {
      if (!j->is_number()) return Problem(key, std::string("expected a number, got ") + JsonTypeName(*j));
      v = j->get<double>();
    }
  }
  void Field(const char* key, int& v, const FieldSpec&) override {
    if (const ordered_json* j = Find(key)) {
      if (!j->is_number_integer()) {
        return Problem(key, std::string("expected an integer, got ") + JsonTypeName(*j));
      }
      if (j->is_number_unsigned() ? j->get<std::uint64_t>() > INT32_MAX
                                  : (j->get<std::int64_t>() > INT32_MAX ||
                                     j->get<std::int64_t>() < INT32_MIN)) {
        return Problem(key, "integer out of range");
      }
      v = j->get<int>();
    }
  }
  void Field(const char* key, bool& v, const FieldSpec&) override {
    if (const ordered_json* j = Find(key)) {
      if (!j->is_boolean()) return Problem(key, std::string("expected true or false, got ") + JsonTypeName(*j));
      v = j->get<bool>();
    }
  }
  void Field(const char* key, std::string& v, const FieldSpec&) override {
    if (const ordered_json* j = Find(key)) {
      if (!j->is_string()) return Problem(key, std::string("expected a string, got ") + JsonTypeName(*j));
      v = j->get<std::string>();
    }
  }
  void Field(const char* key, std::optional<Eigen::Vector3d>& v, const FieldSpec&) override {
    if (const ordered_json* j = Find(key)) {
      if (j->is_null()) {
        v.reset();
        return;
      }
      if (!j->is_array() || j->size() != 3 || !(*j)[0].is_number() || !(*j)[1].is_number() || !(*j)[2].is_number()) {
        const std::string got = j->is_array() ? "an array of " + std::to_string(j->size()) + " values" : JsonTypeName(*j);
        return Problem(key, "expected three numbers [x, y, z] or null, got " + got);
      }
      v = Eigen::Vector3d((*j)[0].get<double>(), (*j)[1].get<double>(), (*j)[2].get<double>());
    }
  }
  void Section(const char* key, const char*, const SectionFn& visit) override {
    if (const ordered_json* j = Find(key)) {
      if (!j->is_object()) return Problem(key, std::string("expected an object, got ") + JsonTypeName(*j));
      JsonReader child(*j, prefix_ + key + ".", problems_);
      visit(child);
      child.ReportUnknownKeys();
    }
  }

  // Every key in the object that no field claimed is a typo or a stale option: an error.
  void ReportUnknownKeys() {
    for (const auto& item : object_.items()) {
      if (known_.count(item.key())) continue;
      std::string list;
      for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
      problems_->push_back(prefix_ + item.key() + ": unknown key (known here: " + list + ")");
    }
  }

 private:
  const ordered_json* Find(const char* key) {
    known_.insert(key);
    auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  void Problem(const char* key, const std::string& what) {
    problems_->push_back(prefix_ + key + ": " + what);
  }

  const ordered_json& object_;
  std::string prefix_;
  std::vector<std::string>* problems_;
  std::set<std::string> known_;
};

class SpecChecker : public OptionsVisitor {
 public:
  explicit SpecChecker(std::string prefix, std::string* first_error)
      : prefix_(std::move(prefix)), error_(first_error) {}
  bool ok() const { return error_->empty(); }

  void Field(const char* key, double& v, const FieldSpec& spec) override {
    if (!std::isfinite(v)) return Fail(key, "must be a finite number, got " + FormatNumber(v));
    CheckRange(key, v, spec);
  }
  void Field(const char* key, int& v, const FieldSpec& spec) override {
    CheckRange(key, static_cast<double>(v), spec);
  }
  void Field(const char*, bool&, const FieldSpec&) override {}
  void Field(const char* key, std::string& v, const FieldSpec& spec) override {
    if (spec.choices.empty()) return;
    std::string list;
    for (const std::string& c : spec.choices) {
      if (c == v) return;
      list += (list.empty() ? "" : ", ") + c;
    }
    Fail(key, "must be one of " + list + ", got '" + v + "'");
  }
  void Field(const char* key, std::optional<Eigen::Vector3d>& v, const FieldSpec& spec) override {
    if (!v) return;
    for (int k = 0; k < 3 && ok(); ++k) {
      if (!std::isfinite((*v)[k])) return Fail(key, "must be finite numbers, got " + FormatNumber((*v)[k]));
      CheckRange(key, (*v)[k], spec);
    }
  }
  void Section(const char* key, const char*, const SectionFn& visit) override {
    if (!ok()) return;
    SpecChecker child(prefix_ + key + ".", error_);
    visit(child);
  }

 private:
  void CheckRange(const char* key, double v, const FieldSpec& spec) {
    if (v >= spec.min && v <= spec.max) return;
    Fail(key, "must be in [" + FormatNumber(spec.min) + ", " + FormatNumber(spec.max) + "], got " +
                  FormatNumber(v));
  }
  void Fail(const char* key, const std::string& what) {
    if (ok()) *error_ = prefix_ + key + ": " + what;
  }

  std::string prefix_;
  std::string* error_;
};

}  // namespace

std::string ToJson(const OptionsVisitor::SectionFn& root) {
  ordered_json out = ordered_json::object();
  JsonWriter writer(&out);
  root(writer);
  return out.dump(2) + "\n";
}

void FromJson(std::string_view json_text, const OptionsVisitor::SectionFn& root,
              std::vector<std::string>* problems) {
  ordered_json parsed;
  try {
    parsed = ordered_json::parse(json_text.begin(), json_text.end());
  } catch (const ordered_json::exception& e) {  // parse errors and number overflow (1e999)
    // nlohmann's message carries the line and column; drop its "[json.exception...]" prefix.
    std::string what = e.what();
    const auto pos = what.find("] ");
    problems->push_back("not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
    return;
  }
  if (!parsed.is_object()) {
    problems->push_back(std::string("expected a JSON object at the top level, got ") +
                        JsonTypeName(parsed));
    return;
  }
  JsonReader reader(parsed, "", problems);
  root(reader);
  reader.ReportUnknownKeys();
}

bool CheckSpecs(const OptionsVisitor::SectionFn& root, std::string* error) {
  std::string first;
  SpecChecker checker("", &first);
  root(checker);
  if (!checker.ok() && error) *error = first;
  return checker.ok();
}

Status WriteText(const std::string& path, const std::string& text) {
  return WriteFileAtomically(path, text);
}

Status ReadText(const std::string& path, std::string* text) {
  // Options files are a few kilobytes; anything past 16 MiB is the wrong file.
  return ReadFileToString(path, text, std::size_t{16} << 20);
}

Status JoinProblems(std::string_view source, const std::vector<std::string>& problems) {
  std::string message;
  for (const std::string& p : problems) {
    if (!message.empty()) message += '\n';
    message += std::string(source) + ": " + p;
  }
  return InvalidArgument(message);
}

}  // namespace perch::internal
