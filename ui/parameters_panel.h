// The parameters dock: an editor for every field of PipelineOptions, built from the options' own
// field descriptions (engine/core/options.h), so units, ranges and tooltips are those of the
// engine. Apply validates with PipelineOptions::Check and publishes the options; a bad value is
// shown with the engine's message and nothing is applied.
#pragma once

#include <map>
#include <optional>
#include <string>

#include <QWidget>

#include "engine/pipeline/pipeline_options.h"

class QLabel;
class QVBoxLayout;

namespace perch::ui {

class ParametersPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ParametersPanel(QWidget* parent = nullptr);

  // Shows `options` in the editors (does not apply them); the fields without an editor (the
  // interest point, the first frame) take these values at the next Apply.
  void SetOptions(const PipelineOptions& options);
  // What Defaults puts back and a loaded file's missing keys keep: the session's options
  // (OptionsForSession: the built-in defaults with the session's suggestions).
  void SetDefaults(const PipelineOptions& defaults) { defaults_ = defaults; }
  // The interest point of the applied options, as the window places it (no OptionsApplied: a
  // new interest point chooses the site again, it runs nothing).
  void SetInterestPoint(const std::optional<Eigen::Vector3d>& point_m);
  // Applies `planning` as the planning section (the objective panel's edits and their undo):
  // the applied options change in that section only, its editors follow, and OptionsApplied is
  // emitted. False (nothing applied, the message shown) when Check refuses it.
  bool ApplyPlanning(const PlanningOptions& planning);
  // The editors' values; `ok` is false (and `error` says why) when they fail Check().
  PipelineOptions EditedOptions(bool* ok, std::string* error) const;
  const PipelineOptions& applied() const { return applied_; }
  // The editor of a field by its full key, "run.threads" (for tests).
  QWidget* EditorFor(const std::string& key) const;

 public slots:
  bool Apply();
  void ResetToDefaults();
  void LoadFromFile();
  void SaveToFile();

 signals:
  void OptionsApplied(const perch::PipelineOptions& options);

 private:
  void BuildEditors();
  void ShowError(const QString& message);

  QVBoxLayout* form_layout_ = nullptr;
  QLabel* error_label_ = nullptr;
  std::map<std::string, QWidget*> editors_;  // full key -> editor widget
  PipelineOptions defaults_;
  PipelineOptions shown_;    // what SetOptions showed: the values of the fields without an editor
  PipelineOptions applied_;
};

}  // namespace perch::ui
