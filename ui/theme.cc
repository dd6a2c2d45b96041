#include "ui/theme.h"

#include <QApplication>
#include <QPalette>
#include <QSettings>
#include <QStyle>

namespace perch::ui {

void ApplyTheme(Theme theme) {
  QPalette palette = QApplication::style()->standardPalette();  // Fusion's light palette
  if (theme == Theme::kDark) {
    // Greys a step apart, so panels, fields and buttons stay distinct; text at 90 % white.
    const QColor window(45, 48, 53), base(30, 32, 36), text(230, 230, 230), disabled(128, 128, 128);
    palette.setColor(QPalette::Window, window);
    palette.setColor(QPalette::WindowText, text);
    palette.setColor(QPalette::Base, base);
    palette.setColor(QPalette::AlternateBase, window);
    palette.setColor(QPalette::ToolTipBase, base);
    palette.setColor(QPalette::ToolTipText, text);
    palette.setColor(QPalette::Text, text);
    palette.setColor(QPalette::Button, window);
    palette.setColor(QPalette::ButtonText, text);
    palette.setColor(QPalette::BrightText, QColor(255, 90, 90));
    palette.setColor(QPalette::Link, QColor(90, 160, 255));
    palette.setColor(QPalette::Highlight, QColor(42, 130, 218));
    palette.setColor(QPalette::HighlightedText, Qt::white);
    palette.setColor(QPalette::PlaceholderText, disabled);
    palette.setColor(QPalette::Dark, QColor(20, 22, 25));
    palette.setColor(QPalette::Disabled, QPalette::Text, disabled);
    palette.setColor(QPalette::Disabled, QPalette::WindowText, disabled);
    palette.setColor(QPalette::Disabled, QPalette::ButtonText, disabled);
  }
  QApplication::setPalette(palette);
}

Theme SavedTheme() { return QSettings().value("theme").toString() == "dark" ? Theme::kDark : Theme::kLight; }

void SaveTheme(Theme theme) { QSettings().setValue("theme", theme == Theme::kDark ? "dark" : "light"); }

}  // namespace perch::ui
