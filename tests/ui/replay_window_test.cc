// The main window replaying a session through its PipelineWorker, in a real window under Xvfb:
// replaying, scrubbing back, placing the interest point by a click, undo and redo, cancelling,
// the site against `perch replay`'s, autosave and recovery, and how long the GUI thread stalls.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QFile>
#include <QPlainTextEdit>
#include <QWindow>
#include <QSignalSpy>
#include <QTest>
#include <QTimer>
#include <QUndoStack>

#include "engine/pipeline/pipeline.h"
#include "engine/session/session.h"
#include "engine/sim/simulator.h"
#include "tests/support/temp_dir.h"
#include "tests/ui/gui_sessions.h"
#include "ui/image_view.h"
#include "ui/main_window.h"
#include "ui/parameters_panel.h"
#include "ui/pipeline_worker.h"
#include "ui/timeline.h"
#include "ui/vtk_view.h"
#include "ui/workspace.h"

namespace perch::ui {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr int kReplayTimeoutMs = 240000;  // a 120-frame building flight takes some 15 s here
constexpr qint64 kStallBoundMs = 100;  // issue 7: the longest stall of the GUI thread during a replay
constexpr qint64 kAfterGuardMs = 300;  // after it, while the cloud is filled in (see TheGuiThread…)


// Pixels whose red, green and blue differ: the landing map's colours over the grey image.
int CountColouredPixels(const QImage& image) {
  int coloured = 0;
  const QImage rgb = image.convertToFormat(QImage::Format_RGB32);
  for (int y = 0; y < rgb.height(); ++y) {
    for (int x = 0; x < rgb.width(); ++x) {
      const QRgb p = rgb.pixel(x, y);
      if (qRed(p) != qGreen(p) || qGreen(p) != qBlue(p)) ++coloured;
    }
  }
  return coloured;
}

class ReplayWindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    window_ = std::make_unique<MainWindow>(false);
    window_->set_recovery_prompt([](const QString&) { return true; });
    window_->set_close_prompt([] { return MainWindow::CloseAnswer::kDiscard; });
    window_->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(window_.get()));
  }
  void Open(const std::string& folder) {
    QString problems;
    ASSERT_TRUE(window_->OpenSession(QString::fromStdString(folder), &problems)) << problems.toStdString();
  }
  void ReplayToTheEnd() {
    QSignalSpy finished(window_.get(), &MainWindow::ReplayFinished);
    ASSERT_TRUE(window_->StartReplay());
    ASSERT_TRUE(finished.wait(kReplayTimeoutMs));
    ASSERT_TRUE(finished.front().front().toBool()) << window_->last_result()->message.toStdString();
  }
  std::unique_ptr<MainWindow> window_;
};

TEST_F(ReplayWindowTest, ReplaysEveryFrameIntoEveryView) {
  Open(BuildingSession());
  const int frames = static_cast<int>(window_->session()->frames.size());
  ReplayToTheEnd();
  EXPECT_FALSE(window_->replay_running());
  EXPECT_EQ(window_->frame_cache().size(), static_cast<std::size_t>(frames));
  EXPECT_EQ(window_->timeline()->frame_count(), frames);
  // The views follow the run to its end: the last frame, the cloud, the field, its candidates.
  EXPECT_EQ(window_->timeline()->current_frame(), frames - 1);
  ASSERT_NE(window_->image_view()->record(), nullptr);
  EXPECT_EQ(window_->image_view()->record()->index, frames - 1);
  if (!window_->image_view()->record()->has_pair) {
    EXPECT_EQ(CountColouredPixels(window_->image_view()->displayed_image()), 0);
  }
  EXPECT_GT(window_->scene_view()->cloud_points(), 10000);
  EXPECT_GT(window_->scene_view()->field_cells(), 100);
  EXPECT_GT(window_->scene_view()->candidate_count(), 0);
  ASSERT_TRUE(window_->site().has_value());
  const RunReport& report = window_->last_result()->report;
  EXPECT_EQ(report.stereo.frames, frames);
  EXPECT_GT(report.stereo.pairs_used, frames / 2);
}

TEST_F(ReplayWindowTest, ScrubbingBackShowsCachedFramesWithTheirMaps) {
  Open(BuildingSession());
  ReplayToTheEnd();
  // A frame with a pair: its landing map, without running anything again.
  int paired = -1;
  for (int i = 60; i >= 0 && paired < 0; --i) {
    if (auto r = window_->frame_cache().Find(i); r && r->has_pair) paired = i;
  }
  ASSERT_GE(paired, 0);
  window_->timeline()->SetCurrentFrame(paired);
  EXPECT_FALSE(window_->replay_running());
  ASSERT_NE(window_->image_view()->record(), nullptr);
  EXPECT_EQ(window_->image_view()->record()->index, paired);
  EXPECT_TRUE(window_->image_view()->record()->has_pair);
  // The pixel inspector reads the cached maps, with the reason a pixel was refused.
  const FrameRecord& r = *window_->image_view()->record();
  const QString text = window_->image_view()->InspectPixel(r.reasons.cols / 2, r.reasons.rows / 2);
  EXPECT_FALSE(text.isEmpty());
  // The first frame never has a pair: the image alone, and the record says why.
  window_->timeline()->SetCurrentFrame(0);
  ASSERT_NE(window_->image_view()->record(), nullptr);
  EXPECT_FALSE(window_->image_view()->record()->has_pair);
  EXPECT_FALSE(window_->image_view()->record()->reject_reason.empty());
  EXPECT_TRUE(window_->image_view()->has_image());
  EXPECT_EQ(CountColouredPixels(window_->image_view()->displayed_image()), 0);  // grey: no map
  window_->timeline()->SetCurrentFrame(paired);
  EXPECT_GT(CountColouredPixels(window_->image_view()->displayed_image()), 1000);  // the labels
}

TEST_F(ReplayWindowTest, StepsAndOverlaysFollowTheTimeline) {
  Open(BuildingSession());
  ReplayToTheEnd();
  Timeline* t = window_->timeline();
  t->SetCurrentFrame(50);
  t->StepForward();
  EXPECT_EQ(t->current_frame(), 51);
  t->StepBack();
  t->StepBack();
  EXPECT_EQ(t->current_frame(), 49);
  t->JumpToTime(window_->session()->frames[80].timestamp_s);
  EXPECT_EQ(t->current_frame(), 80);
  EXPECT_EQ(window_->image_view()->record()->index, 80);
  for (auto overlay : {ImageView::Overlay::kConfidence, ImageView::Overlay::kDisparity, ImageView::Overlay::kNone,
                       ImageView::Overlay::kLanding}) {
    window_->image_view()->SetOverlay(overlay);
    EXPECT_TRUE(window_->image_view()->has_image());
    EXPECT_FALSE(window_->image_view()->LegendHtml().isEmpty());
  }
}

TEST_F(ReplayWindowTest, PlaybackWaitsAtTheProcessedFrontier) {
  Timeline timeline;
  std::vector<double> times;
  for (int i = 0; i < 100; ++i) times.push_back(i / 30.0);  // 30 Hz
  timeline.SetFrameTimes(times);
  timeline.SetProcessedFrames(10);
  timeline.SetSpeed(8);
  timeline.Play();
  // 8x a 30 Hz flight: 240 frames a second, so the 10 processed ones are behind it at once.
  ASSERT_TRUE(QTest::qWaitFor([&] { return timeline.current_frame() == 9; }, 5000));
  QTest::qWait(200);
  EXPECT_EQ(timeline.current_frame(), 9);  // waits for results, not past them
  EXPECT_TRUE(timeline.playing());
  timeline.SetProcessedFrames(100);
  ASSERT_TRUE(QTest::qWaitFor([&] { return !timeline.playing(); }, 5000));
  EXPECT_EQ(timeline.current_frame(), 99);  // and stops at the session's end
  timeline.SetSpeed(100);
  EXPECT_EQ(timeline.speed(), 8.0);
  timeline.SetSpeed(0.1);
  EXPECT_EQ(timeline.speed(), 0.25);
}

TEST_F(ReplayWindowTest, AClickPlacesTheInterestPointAndTheSiteFollows) {
  // It edits the workspace: a session folder of its own, so its autosave stays in the test's folder.
  testing::TempDir dir;
  Open(PrivateSession(dir));
  ReplayToTheEnd();
  VtkView* view = window_->scene_view();
  view->TopView();
  const int frames = view->frames_rendered();
  ASSERT_TRUE(QTest::qWaitFor([&] { return view->frames_rendered() > frames; }, 30000));
  QApplication::processEvents();
  const std::vector<LandingCandidate> candidates = window_->last_result()->report.field.candidates;
  ASSERT_FALSE(candidates.empty());
  // Click (press and release, no drag) where the least confident candidate appears.
  const LandingCandidate target = candidates.back();
  QPoint at;
  ASSERT_TRUE(view->ProjectToView(target.position_m, &at));
  const int edits = window_->undo_stack()->count();
  // On the native window the scene draws in, where a real click arrives.
  QTest::mouseClick(view->surface_window(), Qt::LeftButton, Qt::NoModifier, at);
  ASSERT_EQ(window_->undo_stack()->count(), edits + 1);
  ASSERT_TRUE(window_->interest_point().has_value());
  const Eigen::Vector3d picked = *window_->interest_point();
  EXPECT_LT((picked.head<2>() - target.position_m.head<2>()).norm(), 0.5) << picked.transpose();
  // The site is chosen again at once, as the engine chooses it.
  ASSERT_TRUE(window_->site().has_value());
  const std::optional<LandingSite> expected =
      ChooseSite(candidates, picked, window_->last_result()->report.field.cell_m);
  ASSERT_TRUE(expected.has_value());
  EXPECT_EQ(window_->site()->cell.position_m, expected->cell.position_m);
}

TEST_F(ReplayWindowTest, InterestPointEditsUndoAndRedo) {
  // It edits the workspace: a session folder of its own, so its autosave stays in the test's folder.
  testing::TempDir dir;
  Open(PrivateSession(dir));
  ReplayToTheEnd();
  const std::optional<Eigen::Vector3d> suggested = window_->interest_point();
  ASSERT_TRUE(suggested.has_value());
  // Two interest points 8.5 m apart. The 120-frame flight's candidates cover the roof's west
  // end only, so the sites are the candidates nearest each, wherever the engine puts them.
  const Eigen::Vector3d a(-4, -2, 3.5), b(4, 1, 3.5);
  const auto& report = window_->last_result()->report;
  const std::optional<LandingSite> nearest_a = ChooseSite(report.field.candidates, a, report.field.cell_m);
  const std::optional<LandingSite> nearest_b = ChooseSite(report.field.candidates, b, report.field.cell_m);
  ASSERT_TRUE(nearest_a.has_value() && nearest_b.has_value());
  window_->PlaceInterestPoint(a);
  const Eigen::Vector3d site_a = window_->site()->cell.position_m;
  window_->PlaceInterestPoint(b);
  const Eigen::Vector3d site_b = window_->site()->cell.position_m;
  EXPECT_EQ(site_a, nearest_a->cell.position_m);
  EXPECT_EQ(site_b, nearest_b->cell.position_m);
  EXPECT_GT((site_a - site_b).norm(), 1.0) << site_a.transpose() << " / " << site_b.transpose();
  window_->undo_stack()->undo();
  EXPECT_EQ(*window_->interest_point(), a);
  EXPECT_EQ(window_->site()->cell.position_m, site_a);
  window_->undo_stack()->undo();
  EXPECT_EQ(*window_->interest_point(), *suggested);
  window_->undo_stack()->redo();
  window_->undo_stack()->redo();
  EXPECT_EQ(*window_->interest_point(), b);
  EXPECT_EQ(window_->site()->cell.position_m, site_b);
}

TEST_F(ReplayWindowTest, CancelStopsTheRunAndKeepsWhatWasProcessed) {
  Open(BuildingSession());
  QSignalSpy finished(window_.get(), &MainWindow::ReplayFinished);
  ASSERT_TRUE(window_->StartReplay());
  ASSERT_TRUE(QTest::qWaitFor([&] { return window_->frame_cache().size() >= 5; }, kReplayTimeoutMs));
  window_->CancelReplay();
  ASSERT_TRUE(finished.wait(60000));
  EXPECT_FALSE(finished.front().front().toBool());
  ASSERT_NE(window_->last_result(), nullptr);
  EXPECT_TRUE(window_->last_result()->cancelled);
  EXPECT_FALSE(window_->replay_running());
  const std::size_t kept = window_->frame_cache().size();
  EXPECT_GE(kept, 5u);
  EXPECT_LT(kept, window_->session()->frames.size());
  // What was processed stays viewable.
  window_->timeline()->SetCurrentFrame(2);
  EXPECT_EQ(window_->image_view()->record()->index, 2);
}

TEST_F(ReplayWindowTest, TheGuiSiteIsTheReplaySite) {
  Open(BuildingSession());
  ReplayToTheEnd();
  // What `perch replay` runs: the same Pipeline, options and session.
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(BuildingSession(), &validation, LoadOptions());
  ASSERT_TRUE(session.has_value());
  Pipeline pipeline(window_->parameters_panel()->applied());
  RunResult result;
  ASSERT_TRUE(pipeline.Replay(*session, nullptr, CancelToken(), &result).ok());
  const RunReport& report = result.report;
  ASSERT_TRUE(report.field.site.has_value());
  ASSERT_TRUE(window_->site().has_value());
  EXPECT_EQ(window_->site()->cell.position_m, report.field.site->cell.position_m);
  EXPECT_EQ(window_->site()->cell.confidence, report.field.site->cell.confidence);
  EXPECT_EQ(window_->last_result()->report.field.candidates.size(), report.field.candidates.size());
}

// Applying new options (the Parameters panel's Apply) re-runs from the frame the analyst is
// on: the frames before it keep their results, the later ones are processed again, and the
// site is what the engine finds over the same frames (`perch replay --first-frame`).
TEST_F(ReplayWindowTest, ApplyingOptionsReRunsFromTheCurrentFrame) {
  // It edits the workspace: a session folder of its own, so its autosave stays in the test's folder.
  testing::TempDir dir;
  Open(PrivateSession(dir));
  ReplayToTheEnd();
  const int frames = static_cast<int>(window_->session()->frames.size());
  const int from = 70;
  window_->timeline()->SetCurrentFrame(from);
  const std::shared_ptr<const FrameRecord> before = window_->frame_cache().Find(from - 10);
  const std::shared_ptr<const FrameRecord> after = window_->frame_cache().Find(from + 10);
  ASSERT_TRUE(before && after);
  auto* radius = qobject_cast<QDoubleSpinBox*>(window_->parameters_panel()->EditorFor("vehicle.radius_m"));
  ASSERT_NE(radius, nullptr);
  radius->setValue(radius->value() * 1.25);
  QSignalSpy finished(window_.get(), &MainWindow::ReplayFinished);
  ASSERT_TRUE(window_->parameters_panel()->Apply());
  // At once: the later frames' old maps are gone (scrubbing ahead of the run shows none).
  EXPECT_EQ(window_->frame_cache().Find(from + 10), nullptr);
  EXPECT_EQ(window_->frame_cache().Find(from - 10), before);
  ASSERT_TRUE(finished.wait(kReplayTimeoutMs));
  ASSERT_TRUE(finished.front().front().toBool());
  const RunReport& gui = window_->last_result()->report;
  EXPECT_EQ(gui.first_frame, from);
  EXPECT_EQ(gui.stereo.frames, frames - from);
  EXPECT_EQ(window_->frame_cache().Find(from - 10), before);  // kept
  EXPECT_NE(window_->frame_cache().Find(from + 10), after);   // processed again
  EXPECT_EQ(window_->timeline()->current_frame(), frames - 1);  // the views followed the run
  window_->timeline()->SetCurrentFrame(from - 10);
  const auto* inspector = window_->findChild<QLabel*>("inspector");
  ASSERT_NE(inspector, nullptr);
  EXPECT_THAT(inspector->text().toStdString(), ::testing::HasSubstr("earlier parameters"));
  // The engine over the same frames with the same options.
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(BuildingSession(), &validation, LoadOptions());
  ASSERT_TRUE(session.has_value());
  PipelineOptions options = window_->parameters_panel()->applied();
  options.mission.first_frame = from;
  Pipeline pipeline(options);
  RunResult direct_result;
  ASSERT_TRUE(pipeline.Replay(*session, nullptr, CancelToken(), &direct_result).ok());
  const RunReport& direct = direct_result.report;
  EXPECT_EQ(gui.stereo.pairs_used, direct.stereo.pairs_used);
  ASSERT_EQ(gui.field.site.has_value(), direct.field.site.has_value());
  if (direct.field.site) {
    EXPECT_EQ(gui.field.site->cell.position_m, direct.field.site->cell.position_m);
  }
  EXPECT_EQ(gui.field.candidates.size(), direct.field.candidates.size());
}

TEST_F(ReplayWindowTest, TheGuiThreadNeverStallsDuringAReplay) {
  Open(BuildingSession());
  // The window's first frames compile the 3D view's shaders and Qt's compositing pipeline (at
  // start-up, before any replay): let them pass.
  ASSERT_TRUE(QTest::qWaitFor([&] { return window_->scene_view()->frames_rendered() > 0; }, 30000));
  QTest::qWait(1000);
  // A 10 ms timer on the GUI thread: the longest gap between its ticks is the longest stall.
  QElapsedTimer clock;
  qint64 last = 0, longest = 0;
  QTimer ticker;
  ticker.setInterval(10);
  QObject::connect(&ticker, &QTimer::timeout, [&] {
    const qint64 now = clock.elapsed();
    longest = std::max(longest, now - last);
    last = now;
  });
  clock.start();
  ticker.start();
  ReplayToTheEnd();
  const qint64 during = longest;
  // After the replay the view fills the cloud in, a chunk per tick (VtkView's levels of
  // detail), each repaint drawing all the points filled in so far: measured too and reported.
  // On this machine without a GPU such a repaint of 300 k points takes 45-60 ms, and now and
  // then two or three times as long (a busy host), so that figure is guarded at kAfterGuardMs
  // against regressions, not held to the bound the issue sets for the replay itself.
  longest = 0;
  QTest::qWait(3000);
  ticker.stop();
  const qint64 after = longest;
  std::printf("longest GUI-thread stall during the replay: %lld ms, in the 3 s after it: %lld ms (the bound: %lld ms)\n",
              static_cast<long long>(during), static_cast<long long>(after), static_cast<long long>(kStallBoundMs));
  RecordProperty("longest_stall_ms", static_cast<int>(during));
  RecordProperty("longest_stall_after_ms", static_cast<int>(after));
  EXPECT_LT(during, kStallBoundMs);
  EXPECT_LT(after, kAfterGuardMs);
}

TEST_F(ReplayWindowTest, UnsavedWorkIsAutosavedAndRecoveredAfterACrash) {
  testing::TempDir dir;
  const std::string folder = PrivateSession(dir);
  const QString autosave = AutosavePath(QString::fromStdString(folder));
  Open(folder);
  const Eigen::Vector3d placed(1.5, -0.5, 3.5);
  window_->PlaceInterestPoint(placed);
  window_->notes()->setPlainText("skylight glass reads as a hole");
  EXPECT_TRUE(window_->workspace_dirty());
  ASSERT_TRUE(QTest::qWaitFor([&] { return QFile::exists(autosave); }, 15000));  // by the timer
  window_.reset();  // a crash: no close, no prompt, the autosave stays
  ASSERT_TRUE(QFile::exists(autosave));

  SetUp();  // Perch starts again; the recovery prompt answers yes
  QString asked;
  window_->set_recovery_prompt([&](const QString& when) {
    asked = when;
    return true;
  });
  Open(folder);
  EXPECT_FALSE(asked.isEmpty());
  ASSERT_TRUE(window_->interest_point().has_value());
  EXPECT_EQ(*window_->interest_point(), placed);
  EXPECT_EQ(window_->notes()->toPlainText().toStdString(), "skylight glass reads as a hole");
  EXPECT_TRUE(window_->workspace_dirty());  // recovered, not yet saved
  // Saving writes the workspace beside the session and drops the autosave; it reopens as saved.
  ASSERT_TRUE(window_->SaveWorkspaceNow());
  EXPECT_FALSE(QFile::exists(autosave));
  EXPECT_TRUE(QFile::exists(WorkspacePath(QString::fromStdString(folder))));
  EXPECT_FALSE(window_->workspace_dirty());
  window_.reset();
  SetUp();
  window_->set_recovery_prompt([](const QString&) -> bool {
    ADD_FAILURE() << "nothing to recover";
    return false;
  });
  Open(folder);
  EXPECT_EQ(*window_->interest_point(), placed);
}

TEST_F(ReplayWindowTest, DecliningRecoveryDropsTheAutosave) {
  testing::TempDir dir;
  const std::string folder = PrivateSession(dir);
  const QString autosave = AutosavePath(QString::fromStdString(folder));
  Open(folder);
  const std::optional<Eigen::Vector3d> suggested = window_->interest_point();
  window_->PlaceInterestPoint(Eigen::Vector3d(0, 0, 3.5));
  window_->Autosave();
  ASSERT_TRUE(QFile::exists(autosave));
  window_.reset();
  SetUp();
  window_->set_recovery_prompt([](const QString&) { return false; });
  Open(folder);
  EXPECT_FALSE(QFile::exists(autosave));
  EXPECT_EQ(window_->interest_point(), suggested);
  EXPECT_FALSE(window_->workspace_dirty());
}

TEST_F(ReplayWindowTest, ClosingWithUnsavedChangesAsks) {
  testing::TempDir dir;
  const std::string folder = PrivateSession(dir);
  MainWindow window(true);  // a normal window (the screenshot mode never asks)
  int asked = 0;
  window.set_close_prompt([&] {
    ++asked;
    return asked == 1 ? MainWindow::CloseAnswer::kCancel : MainWindow::CloseAnswer::kSave;
  });
  window.show();
  QString problems;
  ASSERT_TRUE(window.OpenSession(QString::fromStdString(folder), &problems));
  window.PlaceInterestPoint(Eigen::Vector3d(2, 2, 3.5));
  EXPECT_FALSE(window.close());  // Cancel: the window stays, the work too
  EXPECT_TRUE(window.isVisible());
  EXPECT_TRUE(window.close());  // Save
  EXPECT_EQ(asked, 2);
  Workspace saved;
  ASSERT_TRUE(LoadWorkspace(WorkspacePath(QString::fromStdString(folder)), &saved).ok());
  ASSERT_TRUE(saved.interest_point_m.has_value());
  EXPECT_EQ(*saved.interest_point_m, Eigen::Vector3d(2, 2, 3.5));
}

TEST(FrameCacheTest, EraseFromDropsTheLaterFramesAndWhatTheyWeighed) {
  FrameCache cache(std::size_t{1} << 30);
  for (int i = 0; i < 6; ++i) {
    auto record = std::make_shared<FrameRecord>();
    record->index = i;
    record->image = cv::Mat(10, 10 + i, CV_8UC1, cv::Scalar(0));
    cache.Insert(record);
  }
  std::size_t kept_bytes = 0;
  for (int i = 0; i < 3; ++i) kept_bytes += cache.Find(i)->bytes();
  cache.EraseFrom(3);
  EXPECT_EQ(cache.size(), 3u);
  EXPECT_EQ(cache.bytes(), kept_bytes);
  EXPECT_EQ(cache.Find(3), nullptr);
  EXPECT_NE(cache.Find(2), nullptr);
  cache.EraseFrom(0);
  EXPECT_EQ(cache.size(), 0u);
  EXPECT_EQ(cache.bytes(), 0u);
}

TEST(WorkspaceFileTest, RejectsDamagedFilesNamingTheFileAndTheField) {
  testing::TempDir dir;
  Workspace good;
  good.interest_point_m = Eigen::Vector3d(1, 2, 3);
  good.notes = "n";
  const QString path = QString::fromStdString(dir.File("w.json"));
  ASSERT_TRUE(SaveWorkspace(path, good).ok());
  Workspace loaded;
  ASSERT_TRUE(LoadWorkspace(path, &loaded).ok());
  EXPECT_EQ(*loaded.interest_point_m, Eigen::Vector3d(1, 2, 3));
  const std::pair<const char*, const char*> damaged[] = {
      {"{\"version\": 1, \"options\": ", "not JSON"},
      {"[1, 2]", "expected a JSON object"},
      {"{\"version\": 9}", "version"},
      {"{\"version\": 1, \"interest_point_m\": [1, \"a\", 3]}", "interest_point_m"},
      {"{\"version\": 1, \"options\": {\"run\": {\"threads\": -4}}, \"window_state\": \"\", \"current_frame\": 0, "
       "\"notes\": \"\"}",
       "run.threads"},
      {"{\"version\": 1, \"options\": {}, \"window_state\": 3, \"current_frame\": 0, \"notes\": \"\"}",
       "window_state"},
  };
  for (const auto& [text, expected] : damaged) {
    const std::string file = dir.Write("bad.json", text);
    Workspace untouched = loaded;
    const Status s = LoadWorkspace(QString::fromStdString(file), &untouched);
    EXPECT_FALSE(s.ok()) << text;
    EXPECT_THAT(s.message(), HasSubstr("bad.json")) << text;
    EXPECT_THAT(s.message(), HasSubstr(expected)) << text;
    EXPECT_EQ(*untouched.interest_point_m, Eigen::Vector3d(1, 2, 3));  // unchanged on failure
  }
  EXPECT_FALSE(LoadWorkspace(QString::fromStdString(dir.File("missing.json")), &loaded).ok());
}

TEST_F(ReplayWindowTest, ADamagedWorkspaceIsLeftAloneAndTheSessionStillOpens) {
  testing::TempDir dir;
  const std::string folder = PrivateSession(dir);
  const QString saved = WorkspacePath(QString::fromStdString(folder));
  {
    std::ofstream(saved.toStdString()) << "{ damaged";
  }
  Open(folder);
  EXPECT_EQ(window_->session_folder().toStdString(), folder);
  EXPECT_EQ(window_->interest_point(), window_->session()->mission.interest_point_m);
  std::ifstream in(saved.toStdString());
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{ damaged");  // nothing lost
}

}  // namespace
}  // namespace perch::ui
