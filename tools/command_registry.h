// Each subcommand declares its flags beside its code: Add<Name>Command (in the command's own cmd_*.cc) adds
// the subcommand and its flags to `app` and returns what runs it once the command line is parsed.
// noisevo_main.cc lists them, in the order `noisevo --help` shows.
#pragma once

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace noisevo::cli {

struct Command {
  CLI::App* app = nullptr;   // the subcommand (selected when *app is true after parsing)
  std::function<int()> run;  // its exit status; bad input throws io::InputError (exit 2)
};

Command AddSimulateCommand(CLI::App* app);       // cmd_simulate.cc
Command AddDemoCommand(CLI::App* app);           // cmd_sweep.cc
Command AddEstimateCommand(CLI::App* app);       // cmd_estimate.cc
Command AddOptionsCommand(CLI::App* app);        // cmd_options.cc
Command AddVoCommand(CLI::App* app);             // cmd_vo.cc
Command AddMatchesCommand(CLI::App* app);        // cmd_frontend.cc
Command AddTwinCommand(CLI::App* app);           // cmd_twin.cc
Command AddStereoStatsCommand(CLI::App* app);    // cmd_image_stats.cc
Command AddRenderCommand(CLI::App* app);         // cmd_render.cc
Command AddFrontendNoiseCommand(CLI::App* app);  // cmd_render.cc
Command AddEurocStatsCommand(CLI::App* app);     // cmd_euroc_stats.cc
// `command_line`: the program's arguments, for the written scenario's header.
Command AddFitNoiseCommand(CLI::App* app, std::string command_line);  // cmd_fit_noise.cc
Command AddTemporalStatsCommand(CLI::App* app);  // cmd_image_stats.cc
Command AddEvaluateCommand(CLI::App* app);       // cmd_evaluate.cc
Command AddSweepCommand(CLI::App* app);          // cmd_sweep.cc
Command AddMergeCommand(CLI::App* app);          // cmd_sweep.cc

}  // namespace noisevo::cli
