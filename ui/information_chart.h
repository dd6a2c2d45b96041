// The information terms' relative contribution per planning iteration, the paper's Fig. 5:
// for each iteration a bar of alpha2 J2's share (exploitation, at the site) under alpha3 J3's
// (exploration, at the interest point), as SharesOf gives them and perch table1 writes them to
// fig5.csv. Drawn with QPainter (Qt Charts in Debian is GPLv3-only); the same drawing goes to
// the widget, a PNG or an SVG.
//
//   chart->SetIterations(ChartIterationsOf(flight, options.planning));
//   chart->SaveImage("fig5.svg", QSize(1200, 600));
#pragma once

#include <string>
#include <vector>

#include <QString>
#include <QWidget>

#include "engine/pipeline/closed_loop.h"
#include "engine/planning/planning_options.h"

class QPainter;

namespace perch::ui {

struct ChartIteration {
  int iteration = 0;
  double t_s = 0;
  bool to_site = false;
  double j2 = 0, j3 = 0;
  double share_j2 = 0, share_j3 = 0;  // InformationShares: exploitation, exploration
};

// A flight's iterations as fig5.csv lists them (perch table1).
std::vector<ChartIteration> ChartIterationsOf(const FlightOutcome& flight, const PlanningOptions& planning);

class InformationChart : public QWidget {
  Q_OBJECT

 public:
  explicit InformationChart(QWidget* parent = nullptr);

  void SetIterations(std::vector<ChartIteration> iterations);
  const std::vector<ChartIteration>& iterations() const { return iterations_; }
  // The iteration drawn highlighted (the plan shown; -1: none).
  void SetHighlighted(int index);
  // The chart at `size` (logical pixels; SVG in the same units) into `path`, PNG or SVG by its
  // suffix; false with `error` when it cannot be written.
  bool SaveImage(const QString& path, const QSize& size, QString* error) const;
  // Draws the chart into `rect` of `painter`.
  void Draw(QPainter* painter, const QRect& rect) const;

  QSize sizeHint() const override { return {360, 200}; }
  QSize minimumSizeHint() const override { return {200, 140}; }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  std::vector<ChartIteration> iterations_;
  int highlighted_ = -1;
};

}  // namespace perch::ui
