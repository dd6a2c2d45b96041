#include "app/cli_support.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace perch::cli {

std::vector<std::string> ScenarioSearchDirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("PERCH_SCENARIO_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back((exe.parent_path().parent_path() / "share/perch/scenarios").string());
  return dirs;
}

TerminalProgress::TerminalProgress()
    : tty_(::isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()) {}

TerminalProgress::~TerminalProgress() {
  if (tty_ && last_permille_ >= 0) std::fputc('\n', stderr);
}

void TerminalProgress::OnProgress(double fraction, std::string_view stage) {
  const int permille = static_cast<int>(fraction * 1000);
  if (permille == last_permille_) return;
  last_permille_ = permille;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = fraction > 0.01 ? elapsed * (1 - fraction) / fraction : 0;
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::fprintf(stderr, "\r[%.*s%.*s] %3d%% %.*s  ETA %.0f s  ", filled, "##############################",
                 kWidth - filled, "..............................", permille / 10,
                 static_cast<int>(stage.size()), stage.data(), eta);
    std::fflush(stderr);
  } else if (permille / 100 != last_decile_) {
    last_decile_ = permille / 100;
    std::fprintf(stderr, "%3d%% %.*s (%.1f s)\n", permille / 10, static_cast<int>(stage.size()),
                 stage.data(), elapsed);
  }
}

}  // namespace perch::cli
