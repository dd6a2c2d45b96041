#include "ui/timeline.h"

#include <algorithm>
#include <cmath>

#include <QComboBox>
#include <QEvent>
#include <QIcon>
#include <QPainter>
#include <QPainterPath>
#include <QPixmap>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QTimer>
#include <QToolButton>

namespace perch::ui {
namespace {
constexpr double kMinSpeed = 0.25, kMaxSpeed = 8.0;
constexpr int kTickMs = 15;          // playback's clock: finer than a 30 Hz camera's frames
constexpr int kScrubberStepsPerS = 100;  // the scrubber's resolution: 10 ms of flight time

// The transport buttons' glyphs, drawn in the palette's button text colour (the style's
// standard media icons are fixed dark pixmaps: nearly invisible in the dark theme).
enum class Glyph { kPlay, kPause, kBack, kForward };
QIcon GlyphIcon(Glyph glyph, const QPalette& palette) {
  QIcon icon;
  for (const QPalette::ColorGroup group : {QPalette::Active, QPalette::Disabled}) {
    constexpr int kSize = 64;  // drawn large, scaled down crisp at any device pixel ratio
    QPixmap pixmap(kSize, kSize);
    pixmap.fill(Qt::transparent);
    QPainter painter(&pixmap);
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setPen(Qt::NoPen);
    painter.setBrush(palette.color(group, QPalette::ButtonText));
    auto triangle = [&](double left, double right) {  // pointing right when left < right
      QPainterPath path;
      path.moveTo(left, 12);
      path.lineTo(right, 32);
      path.lineTo(left, 52);
      path.closeSubpath();
      painter.drawPath(path);
    };
    switch (glyph) {
      case Glyph::kPlay: triangle(18, 50); break;
      case Glyph::kPause:
        painter.drawRect(QRectF(17, 12, 11, 40));
        painter.drawRect(QRectF(36, 12, 11, 40));
        break;
      case Glyph::kForward:
        triangle(10, 34);
        triangle(32, 56);
        break;
      case Glyph::kBack:
        triangle(54, 30);
        triangle(32, 8);
        break;
    }
    painter.end();
    icon.addPixmap(pixmap, group == QPalette::Active ? QIcon::Normal : QIcon::Disabled);
  }
  return icon;
}
}  // namespace

Timeline::Timeline(QWidget* parent) : QWidget(parent) {
  setObjectName("timeline");
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(6, 2, 6, 2);
  auto button = [&](const QString& tip, const char* name) {
    auto* b = new QToolButton(this);
    b->setToolTip(tip);
    b->setObjectName(name);
    b->setAutoRaise(true);
    layout->addWidget(b);
    return b;
  };
  back_ = button(tr("One frame back (,)"), "stepBack");
  play_ = button(tr("Play / pause (Space)"), "playPause");
  forward_ = button(tr("One frame forward (.)"), "stepForward");
  connect(back_, &QToolButton::clicked, this, &Timeline::StepBack);
  connect(play_, &QToolButton::clicked, this, &Timeline::TogglePlay);
  connect(forward_, &QToolButton::clicked, this, &Timeline::StepForward);

  speed_box_ = new QComboBox(this);
  speed_box_->setObjectName("speed");
  speed_box_->setToolTip(tr("Playback speed, in the flight's own time"));
  for (double s : {0.25, 0.5, 1.0, 2.0, 4.0, 8.0}) speed_box_->addItem(QString("%1×").arg(s), s);
  speed_box_->setCurrentIndex(2);
  connect(speed_box_, &QComboBox::currentIndexChanged, this,
          [this](int i) { SetSpeed(speed_box_->itemData(i).toDouble()); });
  layout->addWidget(speed_box_);

  scrubber_ = new QSlider(Qt::Horizontal, this);
  scrubber_->setObjectName("scrubber");
  scrubber_->setToolTip(tr("Flight time"));
  connect(scrubber_, &QSlider::valueChanged, this,
          [this](int value) { JumpToTime(value / static_cast<double>(kScrubberStepsPerS)); });
  layout->addWidget(scrubber_, 1);

  time_box_ = new QDoubleSpinBox(this);
  time_box_->setObjectName("jumpToTime");
  time_box_->setSuffix(" s");
  time_box_->setDecimals(2);
  time_box_->setKeyboardTracking(false);
  time_box_->setToolTip(tr("Jump to a flight time"));
  connect(time_box_, &QDoubleSpinBox::valueChanged, this, &Timeline::JumpToTime);
  layout->addWidget(time_box_);

  position_ = new QLabel(this);
  position_->setObjectName("position");
  position_->setMinimumWidth(150);
  layout->addWidget(position_);

  timer_ = new QTimer(this);
  timer_->setInterval(kTickMs);
  connect(timer_, &QTimer::timeout, this, &Timeline::Tick);
  UpdateControls();
}

void Timeline::SetFrameTimes(const std::vector<double>& times_s) {
  Pause();
  times_s_ = times_s;
  processed_ = 0;
  current_ = 0;
  play_time_s_ = times_s_.empty() ? 0 : times_s_.front();
  UpdateControls();
  if (!times_s_.empty()) emit CurrentFrameChanged(0);
}

void Timeline::AppendFrameTimes(const std::vector<double>& times_s) {
  const bool first = times_s_.empty() && !times_s.empty();
  times_s_.insert(times_s_.end(), times_s.begin(), times_s.end());
  if (first) play_time_s_ = times_s_.front();
  UpdateControls();
  if (first) emit CurrentFrameChanged(0);
}

void Timeline::SetProcessedFrames(int count) {
  processed_ = std::clamp(count, 0, frame_count());
  UpdateControls();
}

int Timeline::Limit() const { return std::max(0, std::min(processed_, frame_count()) - 1); }

int Timeline::FrameAt(double time_s) const {
  if (times_s_.empty()) return 0;
  const auto after = std::upper_bound(times_s_.begin(), times_s_.end(), time_s);
  return std::max(0, static_cast<int>(after - times_s_.begin()) - 1);
}

void Timeline::Play() {
  if (times_s_.empty() || playing_) return;
  if (current_ >= frame_count() - 1) SetCurrentFrame(0);  // at the end: play from the start
  playing_ = true;
  play_time_s_ = times_s_[current_];
  clock_.start();
  timer_->start();
  UpdateControls();
}

void Timeline::Pause() {
  playing_ = false;
  timer_->stop();
  UpdateControls();
}

void Timeline::TogglePlay() { playing_ ? Pause() : Play(); }

void Timeline::StepForward() {
  Pause();
  SetCurrentFrame(std::min(current_ + 1, Limit()));
}

void Timeline::StepBack() {
  Pause();
  SetCurrentFrame(current_ - 1);
}

void Timeline::SetSpeed(double speed) {
  speed_ = std::clamp(speed, kMinSpeed, kMaxSpeed);
  const QSignalBlocker block(speed_box_);
  const int i = speed_box_->findData(speed_);
  if (i >= 0) speed_box_->setCurrentIndex(i);
}

void Timeline::SetCurrentFrame(int index) {
  if (times_s_.empty()) return;
  index = std::clamp(index, 0, frame_count() - 1);
  if (index == current_) return UpdateControls();
  current_ = index;
  if (!playing_) play_time_s_ = times_s_[current_];
  UpdateControls();
  emit CurrentFrameChanged(current_);
}

void Timeline::JumpToTime(double time_s) { SetCurrentFrame(FrameAt(time_s)); }

void Timeline::Tick() {
  // Flight time advances with the wall clock times the speed; at the processed frontier it
  // waits (and resumes as frames arrive); at the session's end playback stops.
  const double elapsed_s = clock_.restart() / 1000.0;
  const double frontier_s = times_s_[Limit()];
  play_time_s_ = std::min(play_time_s_ + elapsed_s * speed_, std::max(frontier_s, times_s_[current_]));
  const int next = std::min(FrameAt(play_time_s_), Limit());
  if (next != current_) {
    current_ = next;
    UpdateControls();
    emit CurrentFrameChanged(current_);
  }
  if (current_ >= frame_count() - 1) Pause();
}

void Timeline::UpdateControls() {
  const bool has = !times_s_.empty();
  const double start = has ? times_s_.front() : 0, end = has ? times_s_.back() : 0;
  for (QWidget* w : std::initializer_list<QWidget*>{play_, back_, forward_, scrubber_, time_box_}) w->setEnabled(has);
  UpdateIcons();
  const QSignalBlocker block_scrubber(scrubber_), block_time(time_box_);
  scrubber_->setRange(static_cast<int>(std::floor(start * kScrubberStepsPerS)),
                      static_cast<int>(std::ceil(end * kScrubberStepsPerS)));
  time_box_->setRange(start, end);
  const double t = has ? times_s_[current_] : 0;
  scrubber_->setValue(static_cast<int>(std::lround(t * kScrubberStepsPerS)));
  time_box_->setValue(t);
  // Frames numbered from 0, as the session's images and the reports number them.
  const QString position = tr("frame %1 of 0–%2").arg(current_).arg(frame_count() - 1);
  position_->setText(!has                          ? tr("no session")
                     : processed_ < frame_count() ? position + tr(" · %1 processed").arg(processed_)
                                                  : position);
}

void Timeline::UpdateIcons() {
  back_->setIcon(GlyphIcon(Glyph::kBack, palette()));
  forward_->setIcon(GlyphIcon(Glyph::kForward, palette()));
  play_->setIcon(GlyphIcon(playing_ ? Glyph::kPause : Glyph::kPlay, palette()));
}

void Timeline::changeEvent(QEvent* event) {
  if (event->type() == QEvent::PaletteChange) UpdateIcons();
  QWidget::changeEvent(event);
}

}  // namespace perch::ui
