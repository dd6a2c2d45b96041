#include "ui/parameters_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>
#include <limits>
#include <optional>

#include "engine/core/log.h"

namespace perch::ui {
namespace {

QString Tooltip(const FieldSpec& spec) {
  QString tip = QString::fromUtf8(spec.help);
  if (*spec.unit) tip += QString(" [%1]").arg(spec.unit);
  if (std::isfinite(spec.min) || std::isfinite(spec.max)) {
    tip += QString("\nRange: %1 to %2").arg(spec.min).arg(spec.max);
  }
  return tip;
}

// Marks the line edits of point fields (EditedOptions checks their text).
constexpr const char* kPointProperty = "perchPoint";

// "x, y, z" -> the point, "" -> none; anything else -> nothing (not a value).
std::optional<std::optional<Eigen::Vector3d>> ParsePoint(const QString& text) {
  if (text.trimmed().isEmpty()) return std::optional<Eigen::Vector3d>();
  const QStringList parts = text.split(',');
  if (parts.size() != 3) return std::nullopt;
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    bool ok = false;
    p[k] = parts[k].trimmed().toDouble(&ok);
    if (!ok) return std::nullopt;
  }
  return std::optional<Eigen::Vector3d>(p);
}

// Clamps an option's range to what a spin box can hold.
double SpinLimit(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

// Fields the panel leaves to the window's other parts: the interest point is placed in the 3D
// view or the site dock (an undoable edit that chooses the site again without a new run), and a
// run starts at the frame the timeline shows.
bool OwnedElsewhere(const std::string& key) { return key == "mission.interest_point_m" || key == "mission.first_frame"; }

// Builds one editor per field inside a group box per section, and records it by full key.
class EditorBuilder : public OptionsVisitor {
 public:
  EditorBuilder(QWidget* parent, QFormLayout* form, std::string prefix,
                std::map<std::string, QWidget*>* editors, QVBoxLayout* sections)
      : parent_(parent), form_(form), prefix_(std::move(prefix)), editors_(editors),
        sections_(sections) {}

  void Field(const char* key, double& value, const FieldSpec& spec) override {
    auto* box = new QDoubleSpinBox(parent_);
    box->setDecimals(4);
    box->setRange(SpinLimit(spec.min, -1e9), SpinLimit(spec.max, 1e9));
    box->setValue(value);
    if (*spec.unit) box->setSuffix(QString(" %1").arg(spec.unit));
    Add(key, box, spec);
  }
  void Field(const char* key, int& value, const FieldSpec& spec) override {
    if (OwnedElsewhere(prefix_ + key)) return;
    auto* box = new QSpinBox(parent_);
    box->setRange(static_cast<int>(SpinLimit(spec.min, std::numeric_limits<int>::min())),
                  static_cast<int>(SpinLimit(spec.max, std::numeric_limits<int>::max())));
    box->setValue(value);
    if (*spec.unit) box->setSuffix(QString(" %1").arg(spec.unit));
    Add(key, box, spec);
  }
  void Field(const char* key, bool& value, const FieldSpec& spec) override {
    auto* box = new QCheckBox(parent_);
    box->setChecked(value);
    Add(key, box, spec);
  }
  void Field(const char* key, std::string& value, const FieldSpec& spec) override {
    if (!spec.choices.empty()) {
      auto* box = new QComboBox(parent_);
      for (const std::string& c : spec.choices) box->addItem(QString::fromStdString(c));
      box->setCurrentText(QString::fromStdString(value));
      Add(key, box, spec);
    } else {
      auto* edit = new QLineEdit(QString::fromStdString(value), parent_);
      Add(key, edit, spec);
    }
  }
  void Field(const char* key, std::optional<Eigen::Vector3d>&, const FieldSpec& spec) override {
    if (OwnedElsewhere(prefix_ + key)) return;
    auto* edit = new QLineEdit(parent_);
    edit->setPlaceholderText(QObject::tr("x, y, z (empty: none)"));
    edit->setProperty(kPointProperty, true);
    Add(key, edit, spec);
  }
  void Section(const char* key, const char* help, const SectionFn& visit) override {
    auto* group = new QGroupBox(QString::fromUtf8(key), parent_);
    group->setToolTip(QString::fromUtf8(help));
    auto* form = new QFormLayout(group);
    EditorBuilder child(group, form, prefix_ + key + ".", editors_, sections_);
    visit(child);
    sections_->addWidget(group);
  }

 private:
  void Add(const char* key, QWidget* editor, const FieldSpec& spec) {
    const std::string full = prefix_ + key;
    editor->setObjectName(QString::fromStdString(full));
    editor->setToolTip(Tooltip(spec));
    auto* label = new QLabel(QString::fromUtf8(key), parent_);
    label->setToolTip(editor->toolTip());
    form_->addRow(label, editor);
    (*editors_)[full] = editor;
  }

  QWidget* parent_;
  QFormLayout* form_;
  std::string prefix_;
  std::map<std::string, QWidget*>* editors_;
  QVBoxLayout* sections_;
};

// Copies the editors' values into an options struct, or into the editors from one.
class EditorSync : public OptionsVisitor {
 public:
  enum class Direction { kToOptions, kToEditors };
  EditorSync(const std::map<std::string, QWidget*>& editors, std::string prefix, Direction dir)
      : editors_(editors), prefix_(std::move(prefix)), dir_(dir) {}

  void Field(const char* key, double& value, const FieldSpec&) override {
    if (auto* box = Editor<QDoubleSpinBox>(key)) {
      if (dir_ == Direction::kToOptions) value = box->value(); else box->setValue(value);
    }
  }
  void Field(const char* key, int& value, const FieldSpec&) override {
    if (auto* box = Editor<QSpinBox>(key)) {
      if (dir_ == Direction::kToOptions) value = box->value(); else box->setValue(value);
    }
  }
  void Field(const char* key, bool& value, const FieldSpec&) override {
    if (auto* box = Editor<QCheckBox>(key)) {
      if (dir_ == Direction::kToOptions) value = box->isChecked(); else box->setChecked(value);
    }
  }
  void Field(const char* key, std::string& value, const FieldSpec&) override {
    if (auto* box = Editor<QComboBox>(key)) {
      if (dir_ == Direction::kToOptions) value = box->currentText().toStdString();
      else box->setCurrentText(QString::fromStdString(value));
    } else if (auto* edit = Editor<QLineEdit>(key)) {
      if (dir_ == Direction::kToOptions) value = edit->text().toStdString();
      else edit->setText(QString::fromStdString(value));
    }
  }
  // "x, y, z" or empty; text that is not three numbers leaves the value (Check cannot see it):
  // EditedOptions refuses it.
  void Field(const char* key, std::optional<Eigen::Vector3d>& value, const FieldSpec&) override {
    auto* edit = Editor<QLineEdit>(key);
    if (!edit) return;
    if (dir_ == Direction::kToEditors) {
      edit->setText(value ? QString("%1, %2, %3").arg(value->x()).arg(value->y()).arg(value->z()) : QString());
    } else if (std::optional<std::optional<Eigen::Vector3d>> parsed = ParsePoint(edit->text())) {
      value = *parsed;
    }
  }
  void Section(const char* key, const char*, const SectionFn& visit) override {
    EditorSync child(editors_, prefix_ + key + ".", dir_);
    visit(child);
  }

 private:
  template <typename W>
  W* Editor(const char* key) const {
    auto it = editors_.find(prefix_ + key);
    return it == editors_.end() ? nullptr : qobject_cast<W*>(it->second);
  }

  const std::map<std::string, QWidget*>& editors_;
  std::string prefix_;
  Direction dir_;
};

}  // namespace

ParametersPanel::ParametersPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("parametersPanel");
  auto* content = new QWidget;
  form_layout_ = new QVBoxLayout(content);
  auto* scroll = new QScrollArea(this);
  scroll->setWidgetResizable(true);
  scroll->setWidget(content);

  error_label_ = new QLabel(this);
  error_label_->setWordWrap(true);
  error_label_->setStyleSheet("color: #d23c3c");
  error_label_->hide();

  auto* apply = new QPushButton(tr("Apply"), this);
  apply->setObjectName("applyButton");
  apply->setToolTip(tr("Check the values and use them for the next run"));
  auto* reset = new QPushButton(tr("Defaults"), this);
  reset->setToolTip(tr("Put every value back to its default (not applied until Apply)"));
  connect(apply, &QPushButton::clicked, this, &ParametersPanel::Apply);
  connect(reset, &QPushButton::clicked, this, &ParametersPanel::ResetToDefaults);

  auto* buttons = new QHBoxLayout;
  buttons->addWidget(reset);
  buttons->addStretch(1);
  buttons->addWidget(apply);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(scroll, 1);
  layout->addWidget(error_label_);
  layout->addLayout(buttons);

  BuildEditors();
}

void ParametersPanel::BuildEditors() {
  PipelineOptions defaults;
  // Fields outside any section (none today) go in a form above the section groups.
  auto* loose_fields = new QFormLayout;
  form_layout_->addLayout(loose_fields);
  EditorBuilder builder(this, loose_fields, "", &editors_, form_layout_);
  defaults.VisitFields(builder);
  form_layout_->addStretch(1);
}

void ParametersPanel::SetOptions(const PipelineOptions& options) {
  shown_ = options;
  PipelineOptions copy = options;
  EditorSync sync(editors_, "", EditorSync::Direction::kToEditors);
  copy.VisitFields(sync);
}

void ParametersPanel::SetInterestPoint(const std::optional<Eigen::Vector3d>& point_m) {
  shown_.mission.interest_point_m = point_m;
  applied_.mission.interest_point_m = point_m;
}

PipelineOptions ParametersPanel::EditedOptions(bool* ok, std::string* error) const {
  PipelineOptions options = shown_;
  EditorSync sync(editors_, "", EditorSync::Direction::kToOptions);
  options.VisitFields(sync);
  std::string why;
  bool valid = options.Check(&why);
  for (const auto& [key, editor] : editors_) {
    auto* edit = qobject_cast<QLineEdit*>(editor);
    if (valid && edit && edit->property(kPointProperty).toBool() && !ParsePoint(edit->text())) {
      valid = false;
      why = key + ": expected three numbers x, y, z in metres, or nothing";
    }
  }
  if (ok) *ok = valid;
  if (error) *error = why;
  return options;
}

QWidget* ParametersPanel::EditorFor(const std::string& key) const {
  auto it = editors_.find(key);
  return it == editors_.end() ? nullptr : it->second;
}

bool ParametersPanel::Apply() {
  bool ok = false;
  std::string error;
  PipelineOptions edited = EditedOptions(&ok, &error);
  if (!ok) {
    ShowError(QString::fromStdString(error));
    return false;
  }
  error_label_->hide();
  applied_ = edited;
  PERCH_LOG(kInfo, "gui") << "options applied";
  emit OptionsApplied(applied_);
  return true;
}

bool ParametersPanel::ApplyPlanning(const PlanningOptions& planning) {
  PipelineOptions options = applied_;
  options.planning = planning;
  std::string error;
  if (!options.Check(&error)) {
    ShowError(QString::fromStdString(error));
    return false;
  }
  error_label_->hide();
  applied_ = options;
  // The planning editors show it; edits of other sections not applied yet stay in theirs.
  PipelineOptions shown = EditedOptions(nullptr, nullptr);
  shown.planning = planning;
  SetOptions(shown);
  emit OptionsApplied(applied_);
  return true;
}

void ParametersPanel::ResetToDefaults() {
  PipelineOptions defaults = defaults_;
  defaults.mission.interest_point_m = shown_.mission.interest_point_m;  // not the panel's to reset
  SetOptions(defaults);
}

void ParametersPanel::LoadFromFile() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Load options"), QString(),
                                                    tr("Perch options (*.json)"));
  if (path.isEmpty()) return;
  PipelineOptions loaded = defaults_;  // the precedence rule: the file's keys over the session's
  const Status s = ReadPipelineOptionsFile(path.toStdString(), &loaded);
  if (!s.ok()) {
    ShowError(QString::fromStdString(s.message()));
    return;
  }
  // The interest point is the analyst's (placed in the scene or the site dock), not the file's.
  loaded.mission.interest_point_m = shown_.mission.interest_point_m;
  SetOptions(loaded);
  Apply();
}

void ParametersPanel::SaveToFile() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save options"), "options.json",
                                                    tr("Perch options (*.json)"));
  if (path.isEmpty()) return;
  const Status s = WriteOptionsFile(path.toStdString(), applied_);
  if (!s.ok()) ShowError(QString::fromStdString(s.message()));
  else PERCH_LOG(kInfo, "gui") << "options saved to " << path.toStdString();
}

void ParametersPanel::ShowError(const QString& message) {
  error_label_->setText(message);
  error_label_->show();
  PERCH_LOG(kWarning, "gui") << message.toStdString();
}

}  // namespace perch::ui
