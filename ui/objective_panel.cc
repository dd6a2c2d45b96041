#include "ui/objective_panel.h"

#include <cmath>
#include <limits>

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHeaderView>
#include <QLabel>
#include <QSlider>
#include <QSpinBox>
#include <QTableWidget>
#include <QVBoxLayout>

#include "engine/core/options.h"
#include "ui/information_chart.h"

namespace perch::ui {
namespace {

struct NumberKey {
  const char* key;
  const char* label;
  double PlanningOptions::*member;
  double step;
  int decimals;
};
const NumberKey kNumbers[] = {
    {"alpha1", "α1 (J1: jerk)", &PlanningOptions::alpha1, 0.1, 2},
    {"alpha2", "α2 (J2: exploitation)", &PlanningOptions::alpha2, 0.1, 2},
    {"alpha3", "α3 (J3: exploration)", &PlanningOptions::alpha3, 0.1, 2},
    {"sigma_explore_m", "σ explore", &PlanningOptions::sigma_explore_m, 0.5, 2},
    {"duration_s", "Duration (0: from the limits)", &PlanningOptions::duration_s, 1.0, 1},
};

// The planning section's field descriptions (units, ranges, help) by key.
class SpecCollector : public OptionsVisitor {
 public:
  std::map<std::string, FieldSpec> specs;
  void Field(const char* key, double&, const FieldSpec& spec) override { specs[key] = spec; }
  void Field(const char* key, int&, const FieldSpec& spec) override { specs[key] = spec; }
  void Field(const char* key, bool&, const FieldSpec& spec) override { specs[key] = spec; }
  void Field(const char* key, std::string&, const FieldSpec& spec) override { specs[key] = spec; }
  void Field(const char* key, std::optional<Eigen::Vector3d>&, const FieldSpec& spec) override { specs[key] = spec; }
  void Section(const char*, const char*, const SectionFn&) override {}
};

QString Tooltip(const FieldSpec& spec) {
  QString tip = QString::fromUtf8(spec.help);
  if (*spec.unit) tip += QString(" [%1]").arg(spec.unit);
  if (std::isfinite(spec.min) || std::isfinite(spec.max)) tip += QObject::tr("\nRange: %1 to %2").arg(spec.min).arg(spec.max);
  return tip;
}

double Finite(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

QLabel* ResultLabel(QWidget* parent) {
  auto* label = new QLabel("—", parent);
  label->setTextInteractionFlags(Qt::TextSelectableByMouse);
  return label;
}

}  // namespace

ObjectivePanel::ObjectivePanel(QWidget* parent) : QWidget(parent) {
  setObjectName("objectivePanel");
  auto* layout = new QVBoxLayout(this);
  auto* objective = new QGroupBox(tr("Objective (Eq. 6)"), this);
  auto* form = new QFormLayout(objective);
  BuildEditors(form);
  layout->addWidget(objective);

  auto* plan = new QGroupBox(tr("Plan shown"), this);
  auto* results = new QFormLayout(plan);
  for (const auto& [key, label] : {std::pair{"status", tr("Plan")}, std::pair{"j1", tr("J1 (jerk)")},
                                   std::pair{"j2", tr("J2 (exploitation)")}, std::pair{"j3", tr("J3 (exploration)")}}) {
    results_[key] = ResultLabel(plan);
    results_[key]->setObjectName(QString("result_%1").arg(key));
    results->addRow(label, results_[key]);
  }
  limits_ = new QTableWidget(5, 3, plan);
  limits_->setObjectName("limitsTable");
  limits_->setHorizontalHeaderLabels({tr("Quantity"), tr("Limit"), tr("Plan's peak")});
  limits_->verticalHeader()->hide();
  limits_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  limits_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  limits_->setSelectionMode(QAbstractItemView::NoSelection);
  limits_->setFixedHeight(limits_->horizontalHeader()->sizeHint().height() + 5 * limits_->verticalHeader()->defaultSectionSize() + 4);
  results->addRow(limits_);
  layout->addWidget(plan);

  chart_ = new InformationChart(this);
  layout->addWidget(chart_, 1);
  auto* history = new QHBoxLayout;
  history_ = new QSlider(Qt::Horizontal, this);
  history_->setObjectName("planHistory");
  history_->setToolTip(tr("Show any earlier plan of this run"));
  history_->setEnabled(false);
  history_label_ = new QLabel(tr("no plans"), this);
  history->addWidget(new QLabel(tr("History"), this));
  history->addWidget(history_, 1);
  history->addWidget(history_label_);
  layout->addLayout(history);
  connect(history_, &QSlider::valueChanged, this, [this](int index) {
    if (!showing_) emit HistoryRequested(index);
  });
  ShowLimits(nullptr);
}

void ObjectivePanel::BuildEditors(QFormLayout* form) {
  SpecCollector collector;
  planning_.VisitFields(collector);
  auto* presets = new QComboBox(this);
  presets->setObjectName("objective");
  for (const std::string& name : ObjectiveNames()) presets->addItem(QString::fromStdString(name));
  presets->setToolTip(Tooltip(collector.specs["objective"]) +
                      tr("\nChoosing one puts back the session's weights: Table I's objectives as perch table1 flies them."));
  connect(presets, &QComboBox::activated, this, [this, presets](int) { ApplyPreset(presets->currentText().toStdString()); });
  form->addRow(tr("Objective"), presets);
  editors_["objective"] = presets;
  for (const NumberKey& n : kNumbers) {
    const FieldSpec& spec = collector.specs[n.key];
    auto* box = new QDoubleSpinBox(this);
    box->setObjectName(n.key);
    box->setRange(Finite(spec.min, 0), Finite(spec.max, 1e3));
    box->setSingleStep(n.step);
    box->setDecimals(n.decimals);
    box->setKeyboardTracking(false);  // typed values count on Enter: one edit, not one per key
    if (*spec.unit) box->setSuffix(QString(" %1").arg(spec.unit));
    QString tip = Tooltip(spec);
    if (std::string(n.key) == "sigma_explore_m") {
      tip += tr("\nReplays the session: J3's accumulator is built at this σ from the first frame on.");
    }
    box->setToolTip(tip);
    connect(box, &QDoubleSpinBox::valueChanged, this, [this, n](double value) {
      if (showing_ || planning_.*n.member == value) return;
      PlanningOptions after = planning_;
      after.*n.member = value;
      Publish(after, tr("%1 %2 → %3").arg(QString::fromUtf8(n.label).section(' ', 0, 0)).arg(planning_.*n.member).arg(value));
    });
    form->addRow(QString::fromUtf8(n.label), box);
    editors_[n.key] = box;
  }
  const FieldSpec& order_spec = collector.specs["order"];
  auto* order = new QSpinBox(this);
  order->setObjectName("order");
  order->setRange(static_cast<int>(Finite(order_spec.min, 5)), static_cast<int>(Finite(order_spec.max, 15)));
  order->setKeyboardTracking(false);
  order->setToolTip(Tooltip(order_spec));
  connect(order, &QSpinBox::valueChanged, this, [this](int value) {
    if (showing_ || planning_.order == value) return;
    PlanningOptions after = planning_;
    after.order = value;
    Publish(after, tr("order %1 → %2").arg(planning_.order).arg(value));
  });
  form->addRow(tr("Polynomial order"), order);
  editors_["order"] = order;
}

void ObjectivePanel::Publish(const PlanningOptions& after, const QString& what) {
  const PlanningOptions before = planning_;
  planning_ = after;
  emit PlanningEdited(before, after, what);
}

void ObjectivePanel::ApplyPreset(const std::string& name) {
  PlanningOptions after = planning_;
  after.objective = name;
  after.alpha1 = defaults_.alpha1;
  after.alpha2 = defaults_.alpha2;
  after.alpha3 = defaults_.alpha3;
  after.alpha4 = defaults_.alpha4;
  after.alpha5 = defaults_.alpha5;
  const PlanningOptions before = planning_;
  SetPlanning(after);  // the editors follow at once, without an edit of their own
  emit PlanningEdited(before, after, tr("objective %1").arg(QString::fromStdString(name)));
}

void ObjectivePanel::SetPlanning(const PlanningOptions& planning) {
  showing_ = true;
  planning_ = planning;
  static_cast<QComboBox*>(editors_["objective"])->setCurrentText(QString::fromStdString(planning.objective));
  for (const NumberKey& n : kNumbers) static_cast<QDoubleSpinBox*>(editors_[n.key])->setValue(planning.*n.member);
  static_cast<QSpinBox*>(editors_["order"])->setValue(planning.order);
  // Only the objective's information terms have a weight to set.
  ObjectiveTerms terms;
  ParseObjective(planning.objective, &terms);
  editors_["alpha2"]->setEnabled(terms.j2);
  editors_["alpha3"]->setEnabled(terms.j3);
  editors_["sigma_explore_m"]->setEnabled(terms.j3);
  showing_ = false;
}

void ObjectivePanel::ShowPlan(const std::shared_ptr<const PlanPreview>& plan) {
  if (!plan || !plan->ok) {
    results_["status"]->setText(plan ? tr("none: %1").arg(QString::fromStdString(plan->message)) : tr("none yet"));
    for (const char* key : {"j1", "j2", "j3"}) results_[key]->setText("—");
    ShowLimits(nullptr);
    return;
  }
  const Plan& p = plan->plan;
  QString status = p.accepted ? tr("%1, %2 s to %3, %4 ms")
                                    .arg(QString::fromStdString(p.objective))
                                    .arg(p.trajectory.duration_s(), 0, 'f', 1)
                                    .arg(p.to_site ? tr("the site") : tr("search"))
                                    .arg(p.optimise_ms, 0, 'f', 1)
                              : tr("REFUSED: %1").arg(QString::fromStdString(p.refusal));
  results_["status"]->setText(status);
  results_["status"]->setToolTip(status);
  results_["j1"]->setText(QString::number(p.terms.j1, 'g', 4));
  results_["j2"]->setText(p.used.j2 ? QString::number(p.terms.j2, 'g', 4) : tr("— (not in %1)").arg(QString::fromStdString(p.objective)));
  results_["j3"]->setText(p.used.j3 ? QString::number(p.terms.j3, 'g', 4) : tr("— (not in %1)").arg(QString::fromStdString(p.objective)));
  ShowLimits(plan.get());
}

void ObjectivePanel::ShowLimits(const PlanPreview* plan) {
  const VehicleOptions vehicle = plan ? plan->vehicle : VehicleOptions{};
  const FeasibilityReport* f = plan ? &plan->plan.feasibility : nullptr;
  const struct {
    QString name;
    double limit, peak;
    const char* unit;
  } rows[] = {
      {tr("horizontal speed"), vehicle.max_horizontal_speed_mps, f ? f->max_horizontal_speed_mps : NAN, "m/s"},
      {tr("vertical speed"), vehicle.max_vertical_speed_mps, f ? f->max_vertical_speed_mps : NAN, "m/s"},
      {tr("acceleration"), vehicle.max_acceleration_mps2, f ? f->max_acceleration_mps2 : NAN, "m/s²"},
      {tr("jerk"), vehicle.max_jerk_mps3, f ? f->max_jerk_mps3 : NAN, "m/s³"},
      {tr("yaw rate"), vehicle.max_yaw_rate_dps, f ? f->max_yaw_rate_dps : NAN, "°/s"},
  };
  int r = 0;
  for (const auto& row : rows) {
    const QString unit = QString::fromUtf8(row.unit);
    limits_->setItem(r, 0, new QTableWidgetItem(row.name));
    limits_->setItem(r, 1, new QTableWidgetItem(QString("%1 %2").arg(row.limit, 0, 'g', 3).arg(unit)));
    auto* peak = new QTableWidgetItem(std::isnan(row.peak) ? QString("—") : QString("%1 %2").arg(row.peak, 0, 'f', 2).arg(unit));
    if (!std::isnan(row.peak) && row.peak > row.limit + 1e-9) {
      peak->setForeground(QColor(220, 50, 40));
      peak->setToolTip(tr("beyond the vehicle's limit"));
    }
    limits_->setItem(r, 2, peak);
    ++r;
  }
}

void ObjectivePanel::SetHistory(int size, int shown) {
  showing_ = true;
  history_->setRange(0, std::max(0, size - 1));
  history_->setValue(std::max(0, shown));
  history_->setEnabled(size > 1);
  history_label_->setText(size == 0 ? tr("no plans") : tr("%1 of %2").arg(shown + 1).arg(size));
  showing_ = false;
}

QWidget* ObjectivePanel::EditorFor(const std::string& key) const {
  if (key == "history") return history_;
  const auto it = editors_.find(key);
  return it == editors_.end() ? nullptr : it->second;
}

QString ObjectivePanel::ResultText(const std::string& key) const {
  const auto it = results_.find(key);
  return it == results_.end() ? QString() : it->second->text();
}

}  // namespace perch::ui
