// The flags several subcommands share, declared once: the front end's, the estimator's (one flag per row of the
// option table), and the seed's validator. Each command file declares its own subcommand with these
// (tools/command_registry.h).
#pragma once

#include <CLI/CLI.hpp>
#include <deque>
#include <string>
#include <vector>

#include "tools/estimator_flags.h"
#include "tools/frontend/stereo_frontend.h"

namespace noisevo::cli {

// A --seed: digits that fit in 64 bits (CLI11 alone reads "-1" as 2^64 - 1).
extern const CLI::Validator kUint64Text;

// The front end's flags on `cmd`; returns them, so that a command can refuse them where no front end runs.
std::vector<CLI::Option*> AddFrontendFlags(CLI::App* cmd, frontend::FrontendOptions* o);

// The estimator options shared by every estimating subcommand: one flag per row of the library's option table
// (estimators/options/estimator_options.h), read as text and set through the table after parsing, so that the
// parsing and the messages are the table's (and a sweep's and Python's).
struct EstimatorFlagBinding {
  struct Bound {
    const OptionDescriptor* option;
    CLI::Option* flag;
    std::string text;  // what CLI11 read
  };
  EstimatorFlags* flags = nullptr;
  std::deque<Bound> bound;  // a deque: CLI11 keeps the texts' addresses
  CLI::Option* protocol_flag = nullptr;
  std::string protocol_text;

  // After parsing: every flag given, through the table (InputError naming the flag).
  void Apply() const;
};

// Every estimator option as a flag of `cmd`, bound to `f` through `binding` (applied after parsing), with
// --protocol, --seed and --image-size.
void AddEstimatorFlags(CLI::App* cmd, EstimatorFlags* f, EstimatorFlagBinding* binding);

}  // namespace noisevo::cli
