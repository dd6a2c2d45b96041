#include "app/cli_support.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <nlohmann/json.hpp>

namespace perch::cli {

MeanSd Summarise(const std::vector<double>& values) {
  MeanSd m{std::nan(""), std::nan("")};
  std::vector<double> v;
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  if (v.empty()) return m;
  double sum = 0;
  for (double x : v) sum += x;
  m.mean = sum / v.size();
  double sq = 0;
  for (double x : v) sq += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(sq / (v.size() - 1)) : 0.0;
  return m;
}

nlohmann::ordered_json MeanSdJson(const MeanSd& m) {
  const auto number = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); };
  return {{"mean", number(m.mean)}, {"sd", number(m.sd)}};
}

TerminalProgress::TerminalProgress() : tty_(::isatty(STDERR_FILENO)) {}

TerminalProgress::~TerminalProgress() {
  if (tty_ && last_permille_ >= 0) std::fputc('\n', stderr);
}

void TerminalProgress::OnProgress(double fraction, std::string_view stage) {
  const int permille = static_cast<int>(fraction * 1000);
  if (permille == last_permille_) return;
  last_permille_ = permille;
  const double elapsed = clock_.elapsed_s();
  const double eta = std::max(0.0, clock_.SecondsLeft(fraction));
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

namespace {
// What the handler may touch: a token (its flag is a lock-free atomic, so setting it is
// async-signal-safe) and a flag of its own.
const CancelToken* g_interrupt_token = nullptr;
volatile std::sig_atomic_t g_interrupted = 0;
struct sigaction g_previous_int, g_previous_term;

void OnInterrupt(int signal) {
  if (g_interrupted) {  // a second one: the user means it
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_interrupted = 1;
  if (g_interrupt_token) g_interrupt_token->Cancel();
}
}  // namespace

InterruptCancels::InterruptCancels(CancelToken token) {
  static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler sets an atomic flag");
  g_interrupt_token = new CancelToken(std::move(token));
  g_interrupted = 0;
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptCancels::~InterruptCancels() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  delete g_interrupt_token;
  g_interrupt_token = nullptr;
}

bool InterruptCancels::interrupted() const { return g_interrupted != 0; }

bool ParsePoint(const std::string& text, Eigen::Vector3d* point) {
  std::vector<double> v;
  if (!ParseNumbers(text, 3, &v)) return false;
  *point = Eigen::Vector3d(v[0], v[1], v[2]);
  return true;
}

bool ParseNumbers(const std::string& text, std::size_t count, std::vector<double>* numbers) {
  numbers->clear();
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v)) return false;
    numbers->push_back(v);
    at = comma + 1;
  }
  return numbers->size() == count;
}

bool ApplyWeights(const std::string& command, const std::string& text, PlanningOptions* planning) {
  std::vector<double> w;
  if (!ParseNumbers(text, 3, &w) || w[0] < 0 || w[1] < 0 || w[2] < 0) {
    std::cerr << command << ": --weights " << text << ": expected three non-negative numbers a1,a2,a3\n";
    return false;
  }
  planning->alpha1 = w[0];
  planning->alpha2 = w[1];
  planning->alpha3 = w[2];
  return true;
}

bool ApplyObjective(const std::string& command, const std::string& name, PlanningOptions* planning) {
  ObjectiveTerms terms;
  if (!ParseObjective(name, &terms)) {
    std::cerr << command << ": --objective " << name << ": expected one of";
    for (const std::string& n : ObjectiveNames()) std::cerr << " " << n;
    std::cerr << "\n";
    return false;
  }
  planning->objective = name;
  return true;
}

}  // namespace perch::cli
