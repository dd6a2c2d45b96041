// perch stereo LEFT RIGHT --out DISP.pfm [--max-disparity N] [--window W]: the disparity of an
// already rectified pair (left view, x_right = x_left - d), as Middlebury's 32-bit float PFM
// with invalid pixels 0 — for diagnosing the matcher on standard stereo benchmarks.
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "engine/session/image_io.h"
#include "engine/stereo/block_matcher.h"

namespace perch::cli {
namespace {

struct StereoArgs {
  std::string left, right, out;
  BlockMatcherOptions options;
};

int RunStereo(const StereoArgs& args) {
  cv::Mat left, right;
  for (const auto& [path, image] : {std::pair<const std::string&, cv::Mat*>{args.left, &left}, {args.right, &right}}) {
    const Status s = DecodeImage(path, /*grayscale=*/true, image);
    if (!s.ok()) {
      std::cerr << "perch stereo: " << s.message() << "\n";
      return kExitFailure;
    }
  }
  if (left.size() != right.size()) {
    std::cerr << "perch stereo: " << args.right << ": " << right.cols << "x" << right.rows
              << " differs from " << args.left << " (" << left.cols << "x" << left.rows << ")\n";
    return kExitFailure;
  }
  cv::Mat disparity;
  BlockMatcher(args.options).Compute(left, right, &disparity);
  // Written beside the target and renamed: a failed run never leaves half a PFM.
  const std::string partial = args.out + ".partial";
  Status s = WritePfm(partial, disparity);
  std::error_code ec;
  if (s.ok()) std::filesystem::rename(partial, args.out, ec);
  if (!s.ok() || ec) {
    std::filesystem::remove(partial, ec);
    std::cerr << "perch stereo: " << (s.ok() ? args.out + ": cannot write" : s.message()) << "\n";
    return kExitFailure;
  }
  const int valid = cv::countNonZero(disparity > 0);
  std::cout << "wrote " << args.out << ": " << valid << " of " << disparity.total() << " pixels valid\n";
  return kExitOk;
}

}  // namespace

Command AddStereoCommand(CLI::App& app) {
  auto args = std::make_shared<StereoArgs>();
  CLI::App* cmd = app.add_subcommand("stereo", "Disparity of a rectified image pair (SAD block matching) as PFM");
  cmd->add_option("left", args->left, "Left image (PNG or JPEG; read as grey)")->required();
  cmd->add_option("right", args->right, "Right image, rectified with the left")->required();
  cmd->add_option("--out", args->out, "Disparity PFM to write (left view, invalid = 0)")->required();
  cmd->add_option("--max-disparity", args->options.num_disparities, "Disparities searched: 0 .. N-1")->capture_default_str();
  cmd->add_option("--window", args->options.window, "Odd SAD window width")->capture_default_str();
  cmd->add_option("--prefilter", args->options.prefilter, "xsobel | none")->capture_default_str();
  return {cmd, [args]() {
            std::string error;
            if (!args->options.Check(&error)) {
              std::cerr << "perch stereo: " << error << "\n";
              return kExitUsage;
            }
            return RunStereo(*args);
          }};
}

}  // namespace perch::cli
