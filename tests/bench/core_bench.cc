// Costs of the core facilities that sit on every run's path: reading and checking the options
// (every run and every GUI Apply) and log statements in per-frame code (filtered out and kept).
#include <benchmark/benchmark.h>

#include <string>

#include "engine/core/log.h"
#include "engine/core/options.h"
#include "engine/pipeline/pipeline_options.h"

namespace perch {
namespace {

void BM_OptionsParseAndCheck(benchmark::State& state) {
  const std::string json = OptionsToJson(PipelineOptions{});
  for (auto _ : state) {
    PipelineOptions options;
    Status s = OptionsFromJson(json, &options);
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(json.size()));
}
BENCHMARK(BM_OptionsParseAndCheck);

void BM_OptionsWrite(benchmark::State& state) {
  PipelineOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(OptionsToJson(options));
}
BENCHMARK(BM_OptionsWrite);

// A debug statement in a per-pixel or per-frame loop while the level is info: must cost ~nothing.
void BM_LogFilteredOut(benchmark::State& state) {
  SetLogLevel(LogLevel::kInfo);
  int frame = 0;
  for (auto _ : state) {
    PERCH_LOG(kDebug, "stereo") << "frame " << frame++ << " matched";
  }
}
BENCHMARK(BM_LogFilteredOut);

// A kept record delivered to one in-memory sink (the GUI's case), stderr off.
void BM_LogToSink(benchmark::State& state) {
  SetLogLevel(LogLevel::kInfo);
  SetStderrSinkEnabled(false);
  size_t bytes = 0;
  SinkId id = AddLogSink([&bytes](const LogRecord& r) { bytes += r.message.size(); });
  int frame = 0;
  for (auto _ : state) {
    PERCH_LOG(kInfo, "stereo") << "frame " << frame++ << " matched";
  }
  RemoveLogSink(id);
  SetStderrSinkEnabled(true);
  benchmark::DoNotOptimize(bytes);
}
BENCHMARK(BM_LogToSink);

}  // namespace
}  // namespace perch
