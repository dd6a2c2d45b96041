#include "ui/information_chart.h"

#include <algorithm>
#include <cmath>

#include <QFileInfo>
#include <QImage>
#include <QPainter>
#include <QSaveFile>
#include <QSvgGenerator>

#include "engine/pipeline/flight_report.h"

namespace perch::ui {
namespace {

const QColor kExploitation(0, 190, 220);  // the site's cyan
const QColor kExploration(255, 140, 50);  // the interest point's orange

}  // namespace

std::vector<ChartIteration> ChartIterationsOf(const FlightOutcome& flight, const PlanningOptions& planning) {
  std::vector<ChartIteration> out;
  for (const PlanIteration& it : flight.iterations) {
    const InformationShares shares = SharesOf(it.plan, planning);
    out.push_back({it.iteration, it.t_s, it.plan.to_site, it.plan.terms.j2, it.plan.terms.j3, shares.exploitation,
                   shares.exploration});
  }
  return out;
}

InformationChart::InformationChart(QWidget* parent) : QWidget(parent) {
  setObjectName("informationChart");
  setToolTip(tr("Fig. 5: the shares of α2·J2 (exploitation, at the site) and α3·J3 (exploration, at the "
                "interest point) in each planning iteration's information reward"));
}

void InformationChart::SetIterations(std::vector<ChartIteration> iterations) {
  iterations_ = std::move(iterations);
  highlighted_ = std::min(highlighted_, static_cast<int>(iterations_.size()) - 1);
  update();
}

void InformationChart::SetHighlighted(int index) {
  highlighted_ = index;
  update();
}

void InformationChart::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing);
  Draw(&painter, rect());
}

void InformationChart::Draw(QPainter* p, const QRect& rect) const {
  const QPalette& pal = palette();
  p->fillRect(rect, pal.color(QPalette::Base));
  const QFontMetrics fm(p->font());
  const int line = fm.height();
  // Rows from the bottom: the legend, the axis's name, the iteration numbers.
  const QRect plot = rect.adjusted(fm.horizontalAdvance("100 %") + line, line * 2, -line / 2, -line * 3 - line / 2);
  p->setPen(pal.color(QPalette::Text));
  p->drawText(QRect(rect.left(), rect.top(), rect.width(), line * 2), Qt::AlignCenter,
              tr("Information terms per planning iteration (Fig. 5)"));
  // The axes: share 0..100 % up, iteration along.
  p->setPen(QPen(pal.color(QPalette::Mid), 1));
  for (int k = 0; k <= 4; ++k) {
    const int y = plot.bottom() - plot.height() * k / 4;
    p->drawLine(plot.left(), y, plot.right(), y);
    p->drawText(QRect(rect.left(), y - line / 2, plot.left() - rect.left() - line / 3, line), Qt::AlignRight | Qt::AlignVCenter,
                QString("%1 %").arg(25 * k));
  }
  const int n = static_cast<int>(iterations_.size());
  if (n == 0) {
    p->setPen(pal.color(QPalette::PlaceholderText));
    p->drawText(plot, Qt::AlignCenter, tr("No planning iterations yet"));
    return;
  }
  const double width = static_cast<double>(plot.width()) / n;
  const int label_every = std::max(1, static_cast<int>(std::ceil(fm.horizontalAdvance("000") * 1.5 / width)));
  for (int i = 0; i < n; ++i) {
    const ChartIteration& it = iterations_[static_cast<std::size_t>(i)];
    const double x = plot.left() + i * width + width * 0.1;
    const double w = std::max(1.0, width * 0.8);
    const double h2 = plot.height() * std::clamp(it.share_j2, 0.0, 1.0);
    const double h3 = plot.height() * std::clamp(it.share_j3, 0.0, 1.0);
    p->fillRect(QRectF(x, plot.bottom() - h2, w, h2), kExploitation);
    p->fillRect(QRectF(x, plot.bottom() - h2 - h3, w, h3), kExploration);
    if (i == highlighted_) {
      p->setPen(QPen(pal.color(QPalette::Highlight), 2));
      p->drawRect(QRectF(x - 1, plot.top(), w + 2, plot.height()));
    }
    if (i % label_every == 0) {
      p->setPen(pal.color(QPalette::Text));
      const double half = fm.horizontalAdvance("0000") / 2.0;  // wider than the bar: not clipped to it
      p->drawText(QRectF(x + w / 2 - half, plot.bottom() + 2, 2 * half, line), Qt::AlignHCenter | Qt::AlignTop,
                  QString::number(it.iteration));
    }
  }
  p->setPen(pal.color(QPalette::Text));
  p->drawText(QRect(plot.left(), plot.bottom() + line + 2, plot.width(), line), Qt::AlignHCenter, tr("planning iteration"));
  const int y = rect.bottom() - line;
  int x = plot.left();
  for (const auto& [colour, label] : {std::pair{kExploitation, tr("J2 exploitation")}, std::pair{kExploration, tr("J3 exploration")}}) {
    p->fillRect(QRect(x, y + line / 4, line / 2 + 2, line / 2 + 2), colour);
    x += line;
    p->drawText(QRect(x, y, fm.horizontalAdvance(label) + 2, line), Qt::AlignLeft | Qt::AlignVCenter, label);
    x += fm.horizontalAdvance(label) + line;
  }
}

bool InformationChart::SaveImage(const QString& path, const QSize& size, QString* error) const {
  const bool svg = QFileInfo(path).suffix().compare("svg", Qt::CaseInsensitive) == 0;
  QSaveFile file(path);  // written whole or not at all
  if (!file.open(QIODevice::WriteOnly)) {
    if (error) *error = tr("%1: %2").arg(path, file.errorString());
    return false;
  }
  if (svg) {
    QSvgGenerator generator;
    generator.setOutputDevice(&file);
    generator.setSize(size);
    generator.setViewBox(QRect(QPoint(0, 0), size));
    generator.setTitle(tr("Information terms per planning iteration (Fig. 5)"));
    QPainter painter(&generator);
    Draw(&painter, QRect(QPoint(0, 0), size));
  } else {
    QImage image(size, QImage::Format_ARGB32);
    QPainter painter(&image);
    painter.setRenderHint(QPainter::Antialiasing);
    Draw(&painter, QRect(QPoint(0, 0), size));
    painter.end();
    if (!image.save(&file, "PNG")) {
      file.cancelWriting();
      if (error) *error = tr("%1: the PNG could not be encoded").arg(path);
      return false;
    }
  }
  if (!file.commit()) {
    if (error) *error = tr("%1: %2").arg(path, file.errorString());
    return false;
  }
  return true;
}

}  // namespace perch::ui
