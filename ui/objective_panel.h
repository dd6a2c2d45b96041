// The objective panel (the Plan dock): the landing plan's objective and its weights — alpha1,
// alpha2, alpha3, sigma_explore, the duration and the polynomial order, with the engine's units,
// ranges and help — and the presets for Table I's six objectives; what the plan shown achieved:
// J1, J2 and J3, the vehicle's limits with the plan's peaks beside them; Fig. 5's chart; and the
// plan-history slider. An edit is published as the options before and after it (the window
// makes it an undoable command and re-plans); the panel shows, it decides nothing.
#pragma once

#include <map>
#include <memory>
#include <string>

#include <QWidget>

#include "engine/planning/planning_options.h"
#include "ui/plan_preview.h"

class QComboBox;
class QFormLayout;
class QLabel;
class QSlider;
class QTableWidget;

namespace perch::ui {

class InformationChart;

class ObjectivePanel : public QWidget {
  Q_OBJECT

 public:
  explicit ObjectivePanel(QWidget* parent = nullptr);

  // Shows `planning` in the editors without publishing an edit.
  void SetPlanning(const PlanningOptions& planning);
  // The weights a preset puts back (the session's options: what perch table1 flies).
  void SetDefaults(const PlanningOptions& defaults) { defaults_ = defaults; }
  const PlanningOptions& planning() const { return planning_; }
  // Chooses Table I's objective `name` with the defaults' weights (one edit).
  void ApplyPreset(const std::string& name);
  // The plan shown (null: none) and the history's length with the index shown.
  void ShowPlan(const std::shared_ptr<const PlanPreview>& plan);
  void SetHistory(int size, int shown);
  InformationChart* chart() const { return chart_; }
  // An editor by the planning key it edits ("alpha2", "objective"), or the history slider
  // ("history"), for tests.
  QWidget* EditorFor(const std::string& key) const;
  // The text of a result label: "j1", "j2", "j3", "status".
  QString ResultText(const std::string& key) const;

 signals:
  // One edit: `what` names it for the undo stack ("α2 1 → 2").
  void PlanningEdited(const perch::PlanningOptions& before, const perch::PlanningOptions& after, const QString& what);
  void HistoryRequested(int index);

 private:
  void BuildEditors(QFormLayout* form);
  void Publish(const PlanningOptions& after, const QString& what);
  void ShowLimits(const PlanPreview* plan);

  PlanningOptions planning_, defaults_;
  bool showing_ = false;  // SetPlanning fills the editors: no edit
  std::map<std::string, QWidget*> editors_;
  std::map<std::string, QLabel*> results_;
  QTableWidget* limits_ = nullptr;
  InformationChart* chart_ = nullptr;
  QSlider* history_ = nullptr;
  QLabel* history_label_ = nullptr;
};

}  // namespace perch::ui
