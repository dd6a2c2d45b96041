#include "ui/layers_dock.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QListWidget>
#include <QVBoxLayout>

#include "ui/vtk_view.h"

namespace perch::ui {
namespace {

// One control's editor, wired to the view; named "<layer>.<key>" (for tests).
QWidget* ControlEditor(const std::string& layer, const LayerControl& c, VtkView* view, QWidget* parent) {
  const QString name = QString::fromStdString(layer + "." + c.key);
  const std::string id = layer, key = c.key;
  if (!c.choices.empty()) {
    auto* box = new QComboBox(parent);
    for (const std::string& choice : c.choices) box->addItem(QObject::tr(choice.c_str()));
    box->setCurrentIndex(static_cast<int>(c.value));
    QObject::connect(box, &QComboBox::currentIndexChanged, view, [view, id, key](int i) { view->SetLayerControl(id, key, i); });
    box->setObjectName(name);
    box->setToolTip(QString::fromStdString(c.tooltip));
    return box;
  }
  auto* box = new QDoubleSpinBox(parent);
  box->setRange(c.min, c.max);
  box->setSingleStep(c.step);
  box->setDecimals(c.decimals);
  box->setValue(c.value);
  box->setSuffix(QString::fromStdString(c.suffix));
  QObject::connect(box, &QDoubleSpinBox::valueChanged, view, [view, id, key](double v) { view->SetLayerControl(id, key, v); });
  box->setObjectName(name);
  box->setToolTip(QString::fromStdString(c.tooltip));
  return box;
}

}  // namespace

LayersDock::LayersDock(VtkView* view, QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* list = new QListWidget(this);
  list->setObjectName("layerList");
  auto* form = new QFormLayout;
  for (const auto& layer : view->layers()) {
    auto* item = new QListWidgetItem(tr(layer->name().c_str()), list);
    item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
    item->setCheckState(layer->wanted() ? Qt::Checked : Qt::Unchecked);
    item->setData(Qt::UserRole, QString::fromStdString(layer->id()));
    for (const LayerControl& control : layer->controls()) {
      form->addRow(tr(control.label.c_str()), ControlEditor(layer->id(), control, view, this));
    }
  }
  connect(list, &QListWidget::itemChanged, view, [view](QListWidgetItem* item) {
    view->SetLayerVisible(item->data(Qt::UserRole).toString().toStdString(), item->checkState() == Qt::Checked);
  });
  layout->addWidget(list, 1);
  layout->addLayout(form);
}

}  // namespace perch::ui
