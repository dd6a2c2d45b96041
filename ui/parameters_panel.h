// The parameters dock: an editor for every field of PipelineOptions, built from the options' own
// field descriptions (engine/core/options.h), so units, ranges and tooltips are those of the
// engine. Apply validates with PipelineOptions::Check and publishes the options; a bad value is
// shown with the engine's message and nothing is applied.
#pragma once

#include <map>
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

  // Shows `options` in the editors (does not apply them).
  void SetOptions(const PipelineOptions& options);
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
  PipelineOptions applied_;
};

}  // namespace perch::ui
