// The log dock: every record of the engine's logging facade (engine/core/log.h), coloured by
// level, filterable by level, capped so a long replay cannot grow it without bound.
#pragma once

#include <QWidget>

#include "engine/core/log.h"

class QComboBox;
class QPlainTextEdit;

namespace perch::ui {

class LogPanel : public QWidget {
  Q_OBJECT

 public:
  explicit LogPanel(QWidget* parent = nullptr);
  ~LogPanel() override;

  // Lines currently shown (for tests and the status bar).
  int line_count() const;
  QString text() const;

 private:
  void Append(int level, const QString& line);

  QPlainTextEdit* view_ = nullptr;
  QComboBox* level_filter_ = nullptr;
  SinkId sink_ = 0;
};

}  // namespace perch::ui
