// The engine's one logging facade: levels, module tags, one backend (stderr by default) and
// extra sinks (the GUI's log dock adds one). Thread safe; a record below the threshold costs one
// relaxed atomic load and formats nothing.
//
//   PERCH_LOG(kInfo, "stereo") << "pair " << ref << "-" << cur << ", baseline " << b << " m";
//   perch::SinkId id = perch::AddLogSink([](const perch::LogRecord& r) { ... });
//   perch::RemoveLogSink(id);
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace perch {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kOff = 4 };

const char* LogLevelName(LogLevel level);  // "debug", "info", "warning", "error", "off"
std::optional<LogLevel> ParseLogLevel(std::string_view name);

struct LogRecord {
  LogLevel level = LogLevel::kInfo;
  std::string module;   // the engine module or app part that wrote it: "core", "stereo", "gui"
  std::string message;
  std::chrono::system_clock::time_point time;
};

using LogSink = std::function<void(const LogRecord&)>;
using SinkId = int;

// Records below `level` are dropped before they are formatted. Default: kInfo.
void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();
bool LogEnabled(LogLevel level);

// The default sink writes "HH:MM:SS.mmm level [module] message" to stderr; the CLI's --quiet and
// the tests switch it off. Extra sinks are called on the logging thread, under the facade's lock:
// they must be quick and must not log themselves.
void SetStderrSinkEnabled(bool enabled);
SinkId AddLogSink(LogSink sink);
void RemoveLogSink(SinkId id);

void Log(LogLevel level, std::string_view module, std::string message);

// "12:04:31.250 warning [stereo] message"
std::string FormatLogRecord(const LogRecord& record);

// Collects one streamed record and hands it to Log() when it goes out of scope.
class LogLine {
 public:
  LogLine(LogLevel level, std::string_view module) : level_(level), module_(module) {}
  ~LogLine() { Log(level_, module_, stream_.str()); }
  LogLine(const LogLine&) = delete;
  LogLine& operator=(const LogLine&) = delete;
  std::ostream& stream() { return stream_; }

 private:
  LogLevel level_;
  std::string_view module_;
  std::ostringstream stream_;
};

}  // namespace perch

#define PERCH_LOG(level, module)                           \
  if (!::perch::LogEnabled(::perch::LogLevel::level)) {    \
  } else                                                   \
    ::perch::LogLine(::perch::LogLevel::level, module).stream()
