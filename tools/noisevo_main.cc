// The noisevo program: one binary, one subcommand per task (CONVENTIONS.md).
// Exit status: 0 done; 2 bad input or usage (one line on stderr naming the file, line or option); 1 internal
// failure.
#include <glog/logging.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <string>

#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/io/input_error.h"
#include "tools/sweep.h"

namespace noisevo::cli {
namespace {

// CLI11 says "Could not convert: --iterations = 1e3"; the user is told the option, the value and the type
// expected.
std::string ConversionMessage(const CLI::App& app, const std::string& what) {
  const std::string prefix = "Could not convert: ";
  const auto eq = what.find(" = ");
  if (what.rfind(prefix, 0) != 0 || eq == std::string::npos) return what;
  const std::string name = what.substr(prefix.size(), eq - prefix.size());
  const std::string value = what.substr(eq + 3);
  std::string expected = "a value of another type";
  for (const CLI::App* sub : app.get_subcommands()) {
    const CLI::Option* opt = sub->get_option_no_throw(name);
    if (!opt) continue;
    const std::string type = opt->get_type_name();
    const bool digits = !value.empty() && value.find_first_not_of("0123456789", value[0] == '-') == std::string::npos &&
                        value.size() > (value[0] == '-' ? 1u : 0u);
    if (digits && type.find("INT") != std::string::npos && type.find("UINT") == std::string::npos)
      expected = "in range (a whole number from -2147483648 to 2147483647)";
    else if (type.find("UINT") != std::string::npos)
      expected = "a whole number >= 0, in digits";
    else if (type.find("INT") != std::string::npos)
      expected = "a whole number, in digits";
    else if (type.find("FLOAT") != std::string::npos)
      expected = "a number";
  }
  return name + ": '" + value + "' is not " + expected;
}

}  // namespace
}  // namespace noisevo::cli

int main(int argc, char** argv) {
  using namespace noisevo;
  using namespace noisevo::cli;
  // Ceres logs through glog: nothing below FATAL reaches the terminal (a command prints its own one line).
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_stderrthreshold = google::GLOG_FATAL;
  frontend::SilenceOpenCvLog();
  CLI::App app{
      "noisevo: simulation and test bench for the noise models of feature-based stereo visual odometry"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every subcommand");
  app.set_version_flag("--version", "noisevo " NOISEVO_VERSION);

  std::string command_line;  // for fit-noise's scenario header
  for (int i = 0; i < argc; ++i) {
    const std::string arg = i ? argv[i] : "noisevo";
    command_line += (i ? " " : "") + (arg.find(' ') == std::string::npos ? arg : "\"" + arg + "\"");
  }
  // Each command declares its flags in its own file (tools/command_registry.h), in the order --help lists them.
  const std::vector<Command> commands = {
      AddSimulateCommand(&app),     AddDemoCommand(&app),          AddEstimateCommand(&app),
      AddOptionsCommand(&app),      AddVoCommand(&app),            AddMatchesCommand(&app),
      AddTwinCommand(&app),         AddStereoStatsCommand(&app),   AddRenderCommand(&app),
      AddFrontendNoiseCommand(&app), AddEurocStatsCommand(&app),   AddFitNoiseCommand(&app, command_line),
      AddTemporalStatsCommand(&app), AddEvaluateCommand(&app),     AddSweepCommand(&app),
      AddMergeCommand(&app)};

  // "--lo=" (an option with an empty value) is no value: CLI11 reads it as the bare flag (true for a bool).
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (arg.size() > 3 && arg.rfind("--", 0) == 0 && arg.back() == '=' && arg.find('=') == arg.size() - 1) {
      std::fprintf(stderr, "noisevo: %s: an empty value after '=' (give %sVALUE, or a bool flag alone)\n",
                   arg.substr(0, arg.size() - 1).c_str(), arg.c_str());
      return 2;
    }
  }
  // An unknown first word is named (CLI11 would say only that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : " ") + sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "noisevo: '%s' is not a subcommand (one of: %s; noisevo --help)\n", argv[1], names.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ConversionError& e) {
    std::fprintf(stderr, "noisevo: %s\n", ConversionMessage(app, e.what()).c_str());
    return 2;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);   // --help, --help-all, --version
    std::fprintf(stderr, "noisevo: %s\n", e.what());  // one line naming the option (CONVENTIONS.md)
    return 2;
  }
  try {
    for (const Command& c : commands)
      if (*c.app) return c.run();
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "noisevo: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "noisevo: invalid scenario: %s\n", e.what());
    return 2;
  } catch (const SweepInterrupted& e) {
    std::fprintf(stderr, "noisevo: %s\n", e.what());
    return 128 + e.signal;  // the shell's convention for a process stopped by a signal: 130, 143
  } catch (const std::exception& e) {
    std::fprintf(stderr, "noisevo: internal failure: %s\n", e.what());
    return 1;
  }
  return 2;
}
