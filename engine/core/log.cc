#include "engine/core/log.h"

#include <atomic>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <utility>
#include <vector>

namespace perch {
namespace {

struct LogState {
  std::mutex mutex;
  std::vector<std::pair<SinkId, LogSink>> sinks;
  SinkId next_id = 1;
  bool stderr_enabled = true;
};

LogState& State() {
  static LogState* state = new LogState();  // never destroyed: logging works during shutdown
  return *state;
}

std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};

}  // namespace

const char* LogLevelName(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug: return "debug";
    case LogLevel::kInfo: return "info";
    case LogLevel::kWarning: return "warning";
    case LogLevel::kError: return "error";
    case LogLevel::kOff: return "off";
  }
  return "unknown";
}

std::optional<LogLevel> ParseLogLevel(std::string_view name) {
  for (LogLevel level : {LogLevel::kDebug, LogLevel::kInfo, LogLevel::kWarning, LogLevel::kError,
                         LogLevel::kOff}) {
    if (name == LogLevelName(level)) return level;
  }
  return std::nullopt;
}

void SetLogLevel(LogLevel level) { g_level.store(static_cast<int>(level), std::memory_order_relaxed); }

LogLevel GetLogLevel() { return static_cast<LogLevel>(g_level.load(std::memory_order_relaxed)); }

bool LogEnabled(LogLevel level) {
  return level != LogLevel::kOff &&
         static_cast<int>(level) >= g_level.load(std::memory_order_relaxed);
}

void SetStderrSinkEnabled(bool enabled) {
  std::lock_guard<std::mutex> lock(State().mutex);
  State().stderr_enabled = enabled;
}

SinkId AddLogSink(LogSink sink) {
  std::lock_guard<std::mutex> lock(State().mutex);
  SinkId id = State().next_id++;
  State().sinks.emplace_back(id, std::move(sink));
  return id;
}

void RemoveLogSink(SinkId id) {
  std::lock_guard<std::mutex> lock(State().mutex);
  auto& sinks = State().sinks;
  for (auto it = sinks.begin(); it != sinks.end(); ++it) {
    if (it->first == id) {
      sinks.erase(it);
      return;
    }
  }
}

std::string FormatLogRecord(const LogRecord& record) {
  using std::chrono::duration_cast;
  using std::chrono::milliseconds;
  const std::time_t seconds = std::chrono::system_clock::to_time_t(record.time);
  const long millis =
      static_cast<long>(duration_cast<milliseconds>(record.time.time_since_epoch()).count() % 1000);
  std::tm local{};
  localtime_r(&seconds, &local);
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "%02d:%02d:%02d.%03ld", local.tm_hour, local.tm_min,
                local.tm_sec, millis);
  std::string out = stamp;
  out += ' ';
  out += LogLevelName(record.level);
  out += " [";
  out += record.module;
  out += "] ";
  out += record.message;
  return out;
}

void Log(LogLevel level, std::string_view module, std::string message) {
  if (!LogEnabled(level)) return;
  LogRecord record{level, std::string(module), std::move(message),
                   std::chrono::system_clock::now()};
  LogState& state = State();
  std::lock_guard<std::mutex> lock(state.mutex);
  if (state.stderr_enabled) {
    const std::string line = FormatLogRecord(record);
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  for (const auto& [id, sink] : state.sinks) sink(record);
}

}  // namespace perch
