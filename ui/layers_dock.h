// The layers dock: every layer of the 3D view with a check box (shown or not), and below the
// list the controls the layers declare (SceneLayer::controls: the cloud's colour and point size,
// the field's floor, ...), built from the layers themselves: a new layer brings its own.
#pragma once

#include <QWidget>

namespace perch::ui {

class VtkView;

class LayersDock : public QWidget {
  Q_OBJECT

 public:
  explicit LayersDock(VtkView* view, QWidget* parent = nullptr);
};

}  // namespace perch::ui
