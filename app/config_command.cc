// perch config --dump-defaults FILE | --check FILE
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "engine/core/file_util.h"
#include "engine/core/options.h"
#include "engine/pipeline/pipeline_options.h"

namespace perch::cli {
namespace {

struct ConfigArgs {
  std::string dump_path;
  std::string check_path;
};

int DumpDefaults(const std::string& path) {
  const std::string json = OptionsToJson(PipelineOptions{});
  if (path == "-") {
    std::cout << json;
    return kExitOk;
  }
  const Status s = WriteFileAtomically(path, json);
  if (!s.ok()) {
    std::cerr << "perch config: " << s.message() << "\n";
    return kExitFailure;
  }
  std::cout << "wrote the default options to " << path << "\n";
  return kExitOk;
}

int Check(const std::string& path) {
  PipelineOptions options;
  const Status s = ReadPipelineOptionsFile(path, &options);
  if (!s.ok()) {
    std::cerr << s.message() << "\n";  // every line already starts with the file name
    return kExitFailure;
  }
  std::cout << path << ": ok\n";
  return kExitOk;
}

}  // namespace

Command AddConfigCommand(CLI::App& app) {
  auto args = std::make_shared<ConfigArgs>();
  CLI::App* cmd = app.add_subcommand("config", "Write the default options or check an options file");
  auto* dump = cmd->add_option("--dump-defaults", args->dump_path,
                               "Write every option with its default value as JSON to FILE ('-': stdout)")
                   ->option_text("FILE");
  auto* check = cmd->add_option("--check", args->check_path,
                                "Validate an options file: unknown keys, wrong types and bad values")
                    ->option_text("FILE");
  dump->excludes(check);
  cmd->require_option(1);
  cmd->footer("Exit codes: 0 ok, 1 the file has problems (each printed as FILE: key: problem), 2 usage.");
  return {cmd, [args]() {
            if (!args->dump_path.empty()) return DumpDefaults(args->dump_path);
            return Check(args->check_path);
          }};
}

}  // namespace perch::cli
