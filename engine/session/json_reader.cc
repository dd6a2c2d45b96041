#include "engine/session/json_reader.h"

#include <cmath>

namespace perch::session_internal {
namespace {

const char* TypeName(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::object: return "an object";
    case Json::value_t::array: return "an array";
    case Json::value_t::string: return "a string";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

}  // namespace

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

void JsonReader::Error(const std::string& field, const std::string& message) {
  report_->problems.push_back({Severity::kError, file_, field, message});
  ++errors_;
}

void JsonReader::Warning(const std::string& field, const std::string& message) {
  report_->problems.push_back({Severity::kWarning, file_, field, message});
}

const Json* JsonReader::Member(const Json& object, const char* key, const std::string& path,
                               bool required) {
  if (!object.is_object()) return nullptr;
  auto it = object.find(key);
  if (it == object.end()) {
    if (required) Error(Join(path, key), "missing");
    return nullptr;
  }
  return &*it;
}

bool JsonReader::Number(const Json& object, const char* key, const std::string& path, double* out,
                        bool required) {
  const Json* j = Member(object, key, path, required);
  if (!j) return false;
  if (!j->is_number()) {
    Error(Join(path, key), std::string("expected a number, got ") + TypeName(*j));
    return false;
  }
  const double v = j->get<double>();
  if (!std::isfinite(v)) {
    Error(Join(path, key), "not a finite number");
    return false;
  }
  *out = v;
  return true;
}

bool JsonReader::Integer(const Json& object, const char* key, const std::string& path,
                         long long* out, bool required) {
  const Json* j = Member(object, key, path, required);
  if (!j) return false;
  if (!j->is_number_integer()) {
    Error(Join(path, key), std::string("expected an integer, got ") + TypeName(*j));
    return false;
  }
  if (j->is_number_unsigned() && j->get<unsigned long long>() > (1ULL << 62)) {
    Error(Join(path, key), "integer out of range");
    return false;
  }
  *out = j->get<long long>();
  return true;
}

bool JsonReader::String(const Json& object, const char* key, const std::string& path,
                        std::string* out, bool required) {
  const Json* j = Member(object, key, path, required);
  if (!j) return false;
  if (!j->is_string()) {
    Error(Join(path, key), std::string("expected a string, got ") + TypeName(*j));
    return false;
  }
  *out = j->get<std::string>();
  return true;
}

bool JsonReader::Boolean(const Json& object, const char* key, const std::string& path, bool* out,
                         bool required) {
  const Json* j = Member(object, key, path, required);
  if (!j) return false;
  if (!j->is_boolean()) {
    Error(Join(path, key), std::string("expected true or false, got ") + TypeName(*j));
    return false;
  }
  *out = j->get<bool>();
  return true;
}

bool JsonReader::Vector(const Json& object, const char* key, const std::string& path, int size,
                        double* out, bool required) {
  const Json* j = Member(object, key, path, required);
  if (!j) return false;
  const std::string field = Join(path, key);
  if (!j->is_array() || static_cast<int>(j->size()) != size) {
    Error(field, "expected an array of " + std::to_string(size) + " numbers");
    return false;
  }
  for (int i = 0; i < size; ++i) {
    const Json& e = (*j)[static_cast<std::size_t>(i)];
    if (!e.is_number()) {
      Error(Index(field, i), std::string("expected a number, got ") + TypeName(e));
      return false;
    }
    out[i] = e.get<double>();
    if (!std::isfinite(out[i])) {
      Error(Index(field, i), "not a finite number");
      return false;
    }
  }
  return true;
}

bool JsonReader::ReadPose(const Json& object, const char* key, const std::string& path, Pose* out,
                          bool required) {
  const Json* j = Member(object, key, path, required);
  if (!j) return false;
  const std::string field = Join(path, key);
  if (!j->is_object()) {
    Error(field, std::string("expected an object, got ") + TypeName(*j));
    return false;
  }
  double p[3], q[4];
  const bool have_p = Vector(*j, "position_m", field, 3, p);
  const bool have_q = Vector(*j, "quaternion_wxyz", field, 4, q);
  if (!have_p || !have_q) return false;
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::fabs(norm - 1.0) > kQuaternionNormTolerance) {
    Error(Join(field, "quaternion_wxyz"),
          "not a unit quaternion (norm " + std::to_string(norm) + ")");
    return false;
  }
  out->translation = Eigen::Vector3d(p[0], p[1], p[2]);
  out->rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  return true;
}

Json VectorToJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json PoseToJson(const Pose& pose) {
  const Eigen::Quaterniond& q = pose.rotation;
  return Json{{"position_m", VectorToJson(pose.translation)},
              {"quaternion_wxyz", Json::array({q.w(), q.x(), q.y(), q.z()})}};
}

void ReportOptionsProblem(JsonReader& r, const std::string& block, const std::string& problem) {
  const auto colon = problem.find(": ");
  if (colon == std::string::npos) return r.Error(block, problem);
  r.Error(block + "." + problem.substr(0, colon), problem.substr(colon + 2));
}

}  // namespace perch::session_internal
