#include "ui/log_panel.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMetaObject>
#include <QPlainTextEdit>
#include <QPointer>
#include <QPushButton>
#include <QVBoxLayout>

namespace perch::ui {
namespace {

constexpr int kMaxLines = 5000;  // oldest lines drop first

QString LevelColour(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug: return "#7f8c99";
    case LogLevel::kWarning: return "#d08a00";
    case LogLevel::kError: return "#d23c3c";
    default: return QString();
  }
}

}  // namespace

LogPanel::LogPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("logPanel");
  view_ = new QPlainTextEdit(this);
  view_->setReadOnly(true);
  view_->setMaximumBlockCount(kMaxLines);
  view_->setLineWrapMode(QPlainTextEdit::NoWrap);
  view_->setFont(QFont("Monospace"));

  level_filter_ = new QComboBox(this);
  for (LogLevel level : {LogLevel::kDebug, LogLevel::kInfo, LogLevel::kWarning, LogLevel::kError}) {
    level_filter_->addItem(LogLevelName(level), static_cast<int>(level));
  }
  level_filter_->setCurrentIndex(1);
  level_filter_->setToolTip(tr("Lowest level shown here (new lines only)"));
  auto* clear = new QPushButton(tr("Clear"), this);
  connect(clear, &QPushButton::clicked, view_, &QPlainTextEdit::clear);

  auto* bar = new QHBoxLayout;
  bar->addWidget(new QLabel(tr("Show from:"), this));
  bar->addWidget(level_filter_);
  bar->addStretch(1);
  bar->addWidget(clear);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addLayout(bar);
  layout->addWidget(view_);

  // The sink runs on whatever thread logged; it only posts the line to the GUI thread. QPointer
  // guards the window between this panel's destruction and the sink's removal.
  QPointer<LogPanel> self(this);
  sink_ = AddLogSink([self](const LogRecord& record) {
    if (!self) return;
    const QString line = QString::fromStdString(FormatLogRecord(record));
    const int level = static_cast<int>(record.level);
    QMetaObject::invokeMethod(
        self.data(), [self, level, line] { if (self) self->Append(level, line); },
        Qt::QueuedConnection);
  });
}

LogPanel::~LogPanel() { RemoveLogSink(sink_); }

int LogPanel::line_count() const { return view_->document()->isEmpty() ? 0 : view_->blockCount(); }

QString LogPanel::text() const { return view_->toPlainText(); }

void LogPanel::Append(int level, const QString& line) {
  if (level < level_filter_->currentData().toInt()) return;
  const QString colour = LevelColour(static_cast<LogLevel>(level));
  if (colour.isEmpty()) {
    view_->appendPlainText(line);
  } else {
    view_->appendHtml(QString("<span style=\"color:%1\">%2</span>").arg(colour, line.toHtmlEscaped()));
  }
}

}  // namespace perch::ui
