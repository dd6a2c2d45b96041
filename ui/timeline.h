// The timeline: play, pause, one frame back and forward, playback speed (0.25x to 8x of the
// flight's own time), a scrubber by time and a jump to a time. It owns the current frame, which
// drives every view (frames numbered from 0, as everywhere in Perch); playback never runs ahead of the frames the worker has processed (it waits
// at the frontier and goes on as results arrive).
//
//   timeline->SetFrameTimes(times_s);
//   connect(timeline, &Timeline::CurrentFrameChanged, window, &MainWindow::ShowFrame);
//   timeline->SetProcessedFrames(n);   // as the worker reports them
#pragma once

#include <vector>

#include <QElapsedTimer>
#include <QWidget>

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSlider;
class QTimer;
class QToolButton;

namespace perch::ui {

class Timeline : public QWidget {
  Q_OBJECT

 public:
  explicit Timeline(QWidget* parent = nullptr);

  // The session's frame timestamps, seconds, non-decreasing; resets to frame 0, paused.
  void SetFrameTimes(const std::vector<double>& times_s);
  // More frames at the end (a flight as it is flown): the current frame and playback stay.
  void AppendFrameTimes(const std::vector<double>& times_s);
  // Frames 0 .. count - 1 have results; playback and stepping stop at the last of them.
  void SetProcessedFrames(int count);
  int current_frame() const { return current_; }
  int processed_frames() const { return processed_; }
  int frame_count() const { return static_cast<int>(times_s_.size()); }
  bool playing() const { return playing_; }
  double speed() const { return speed_; }
  // The frame at or before `time_s` (clamped to the session).
  int FrameAt(double time_s) const;

 public slots:
  void Play();
  void Pause();
  void TogglePlay();
  void StepForward();
  void StepBack();
  void SetSpeed(double speed);  // clamped to [0.25, 8]
  void SetCurrentFrame(int index);
  void JumpToTime(double time_s);

 signals:
  void CurrentFrameChanged(int index);

 protected:
  void changeEvent(QEvent* event) override;  // a new palette: the buttons' icons in its colours

 private:
  void Tick();
  void UpdateControls();
  void UpdateIcons();
  int Limit() const;  // the last frame playback may reach

  std::vector<double> times_s_;
  int current_ = 0, processed_ = 0;
  bool playing_ = false;
  double speed_ = 1.0;
  double play_time_s_ = 0;  // the flight time playback stands at
  QElapsedTimer clock_;
  QTimer* timer_ = nullptr;
  QToolButton *play_ = nullptr, *back_ = nullptr, *forward_ = nullptr;
  QComboBox* speed_box_ = nullptr;
  QSlider* scrubber_ = nullptr;
  QDoubleSpinBox* time_box_ = nullptr;
  QLabel* position_ = nullptr;
};

}  // namespace perch::ui
