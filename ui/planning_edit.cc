#include "ui/planning_edit.h"

#include <utility>

#include "engine/core/options.h"

namespace perch::ui {
namespace {

// The one field `a` and `b` differ in, or "" when they differ in none or in several.
std::string OnlyChangedField(const PlanningOptions& a, const PlanningOptions& b) {
  struct Collector : OptionsVisitor {
    std::vector<std::pair<std::string, std::string>> values;
    void Field(const char* key, double& v, const FieldSpec&) override { values.emplace_back(key, std::to_string(v)); }
    void Field(const char* key, int& v, const FieldSpec&) override { values.emplace_back(key, std::to_string(v)); }
    void Field(const char* key, bool& v, const FieldSpec&) override { values.emplace_back(key, v ? "1" : "0"); }
    void Field(const char* key, std::string& v, const FieldSpec&) override { values.emplace_back(key, v); }
    void Field(const char* key, std::optional<Eigen::Vector3d>& v, const FieldSpec&) override {
      values.emplace_back(key, v ? std::to_string(v->x()) + "," + std::to_string(v->y()) + "," + std::to_string(v->z()) : "");
    }
    void Section(const char*, const char*, const SectionFn&) override {}
  };
  Collector ca, cb;
  PlanningOptions copy_a = a, copy_b = b;
  copy_a.VisitFields(ca);
  copy_b.VisitFields(cb);
  std::string changed;
  for (std::size_t i = 0; i < ca.values.size() && i < cb.values.size(); ++i) {
    if (ca.values[i].second == cb.values[i].second) continue;
    if (!changed.empty()) return "";
    changed = ca.values[i].first;
  }
  return changed;
}

}  // namespace

PlanningEditCommand::PlanningEditCommand(const PlanningOptions& before, const PlanningOptions& after,
                                         const QString& what, Apply apply)
    : QUndoCommand(what), before_(before), after_(after), apply_(std::move(apply)) {
  made_.start();
}

bool PlanningEditCommand::mergeWith(const QUndoCommand* other) {
  const auto* next = static_cast<const PlanningEditCommand*>(other);  // same id(): same type
  if (made_.elapsed() > kMergeMs) return false;
  const std::string field = OnlyChangedField(before_, after_);
  if (field.empty() || OnlyChangedField(next->before_, next->after_) != field) return false;
  after_ = next->after_;
  setText(QString::fromStdString(field) + " → " + next->text().section(QString::fromUtf8("→"), -1).trimmed());
  made_.restart();
  return true;
}

}  // namespace perch::ui
