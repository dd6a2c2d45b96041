#include "engine/core/log.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace perch {
namespace {

// Captures records for the test's lifetime and restores the facade's state afterwards.
class LogCapture {
 public:
  LogCapture() : previous_level_(GetLogLevel()) {
    SetStderrSinkEnabled(false);
    id_ = AddLogSink([this](const LogRecord& r) { records.push_back(r); });
  }
  ~LogCapture() {
    RemoveLogSink(id_);
    SetStderrSinkEnabled(true);
    SetLogLevel(previous_level_);
  }
  std::vector<LogRecord> records;

 private:
  SinkId id_;
  LogLevel previous_level_;
};

TEST(LogTest, SinkReceivesLevelModuleAndMessage) {
  LogCapture capture;
  SetLogLevel(LogLevel::kInfo);
  PERCH_LOG(kWarning, "stereo") << "pair " << 3 << " rejected";
  ASSERT_EQ(capture.records.size(), 1u);
  EXPECT_EQ(capture.records[0].level, LogLevel::kWarning);
  EXPECT_EQ(capture.records[0].module, "stereo");
  EXPECT_EQ(capture.records[0].message, "pair 3 rejected");
}

TEST(LogTest, RecordsBelowThresholdAreNotFormatted) {
  LogCapture capture;
  SetLogLevel(LogLevel::kWarning);
  int evaluated = 0;
  auto expensive = [&] { ++evaluated; return 1; };
  PERCH_LOG(kInfo, "core") << expensive();
  PERCH_LOG(kDebug, "core") << expensive();
  EXPECT_EQ(evaluated, 0);
  EXPECT_TRUE(capture.records.empty());
  SetLogLevel(LogLevel::kOff);
  PERCH_LOG(kError, "core") << "dropped";
  EXPECT_TRUE(capture.records.empty());
}

TEST(LogTest, RemovedSinkGetsNothing) {
  SetStderrSinkEnabled(false);
  int calls = 0;
  SinkId id = AddLogSink([&](const LogRecord&) { ++calls; });
  Log(LogLevel::kError, "core", "one");
  RemoveLogSink(id);
  Log(LogLevel::kError, "core", "two");
  SetStderrSinkEnabled(true);
  EXPECT_EQ(calls, 1);
}

TEST(LogTest, ConcurrentWritersLoseNoRecord) {
  LogCapture capture;
  SetLogLevel(LogLevel::kInfo);
  constexpr int kThreads = 4, kEach = 500;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([] { for (int i = 0; i < kEach; ++i) PERCH_LOG(kInfo, "t") << i; });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(capture.records.size(), static_cast<size_t>(kThreads * kEach));
}

TEST(LogTest, LevelNamesRoundTrip) {
  for (LogLevel l : {LogLevel::kDebug, LogLevel::kInfo, LogLevel::kWarning, LogLevel::kError,
                     LogLevel::kOff}) {
    EXPECT_EQ(ParseLogLevel(LogLevelName(l)), l);
  }
  EXPECT_FALSE(ParseLogLevel("verbose").has_value());
}

TEST(LogTest, FormatShowsLevelAndModule) {
  LogRecord r{LogLevel::kError, "field", "diverged", std::chrono::system_clock::now()};
  const std::string line = FormatLogRecord(r);
  EXPECT_NE(line.find("error [field] diverged"), std::string::npos) << line;
  EXPECT_EQ(line[2], ':');  // HH:MM:SS.mmm first
}

}  // namespace
}  // namespace perch
