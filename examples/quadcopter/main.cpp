// quadcopter: flies the reference quadcopter (docs/quadcopter.md) through the order-n Hilbert
// mission, or a step response, with the cascaded PX4-style autopilot, and reports J_r and J_omega
// (docs/algorithm.md §10).
//
//   quadcopter [fly] [options]      fly one flight (the default subcommand)
//   quadcopter experiment --out DIR [...]   the paper's experiment (experiment_cli.cpp;
//                                   docs/results.md; --shard I/N flies a part)
//   quadcopter experiment-merge DIR... --out DIR   combines the shards (experiment_cli.cpp)
//   quadcopter margin [...]         the rate loop's stability margins (margin.cpp)
//   quadcopter schema [--out FILE]  the hyperparameter file's schema as JSON (rcac_config.hpp)
//
// Every subcommand is a CLI11 subcommand (commands.hpp); the flags of a flight are registered in
// flight_options.cpp. Errors: one line `quadcopter: --flag: what is wrong` on stderr, exit
// status 2.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "../common/output_file.hpp"
#include "commands.hpp"
#include "flight.hpp"
#include "flight_options.hpp"
#include "margin.hpp"
#include "rcac_config.hpp"

namespace quadcopter {

namespace {

[[noreturn]] void usage(const std::string& msg) { throw UsageError(msg); }

class FlyCommand final : public Command {
 public:
  explicit FlyCommand(CLI::App& sub) { add_flight_options(sub, c_); }
  int run() override;

 private:
  FlightFlags c_;
};

int FlyCommand::run() {
  FlightFlags& c = c_;
  finish_flight_options(c);
  if (write_config_files(c)) return 0;

  // Outputs go to temporary files renamed onto their paths once written (output_file.hpp): a
  // flight that is refused, fails or is interrupted leaves the user's files as they were.
  // Created here, before flying, so that an unwritable path fails at once.
  std::unique_ptr<CsvWriter> log;
  std::unique_ptr<rcac_examples::OutputFile> summary_file;
  try {
    if (!c.log_path.empty()) log = std::make_unique<CsvWriter>(c.log_path);
  } catch (const std::exception& e) {
    usage(std::string("--log: ") + e.what());
  }
  try {
    if (!c.summary_path.empty() && c.summary_path != "-")
      summary_file = std::make_unique<rcac_examples::OutputFile>(c.summary_path);
  } catch (const std::exception& e) {
    usage(std::string("--summary: ") + e.what());
  }
  FlightSummary s;
  try {
    s = fly(c.o, log.get());
  } catch (const FlightError& e) {
    const std::string& p = e.parameter;
    if (p != "step_rate_hz" && p.size() > 8 && p.compare(p.size() - 8, 8, "_rate_hz") == 0)
      usage("--rate: must be a multiple of the loops' rates (100 Hz for G_r and G_v)");
    usage(flag_for(p, c) + ": " + e.what());
  } catch (const std::exception& e) {
    usage(std::string(c.log_path.empty() ? "" : "--log: ") + e.what());
  }
  if (log) {
    try {
      log->close();
    } catch (const std::exception& e) {
      usage("--log: " + c.log_path + ": " + e.what());
    }
  }
  const FlightOutcome outcome = flight_outcome(s);
  if (!c.summary_path.empty()) {
    const std::string text = summary_json(c.o, s, outcome);
    try {
      if (summary_file) {
        if (std::fputs(text.c_str(), summary_file->get()) < 0)
          throw std::runtime_error("write error on " + c.summary_path);
        summary_file->commit();
      } else if (std::fputs(text.c_str(), stdout) < 0 || std::fflush(stdout) != 0) {
        throw std::runtime_error("write error on stdout");
      }
    } catch (const std::exception& e) {
      usage(std::string("--summary: ") + e.what());
    }
  }
  if (!c.quiet) print_summary(c.o, s, outcome, c.summary_path == "-" ? stderr : stdout);
  if (outcome.failed && !c.allow_incomplete) {
    std::fprintf(stderr,
                 "quadcopter: the mission failed: %s (exit status 3; --allow-incomplete exits 0)\n",
                 outcome.reason.c_str());
    return 3;
  }
  return 0;
}

class MarginCommand final : public Command {
 public:
  explicit MarginCommand(CLI::App& sub) { add_margin_options(sub, a_); }
  int run() override { return run_margin(a_); }

 private:
  MarginArgs a_;
};

/// `schema`: every field of the hyperparameter file (path, type, unit, bounds, documentation,
/// default) as JSON, from the library's description of the parameters.
class SchemaCommand final : public Command {
 public:
  explicit SchemaCommand(CLI::App& sub) {
    sub.add_option("--out", out_, "where to write the schema (-: stdout)")->capture_default_str();
  }
  int run() override {
    try {
      write_text_file(out_, rcac_config_schema_text());
    } catch (const std::exception& e) {
      usage(std::string("--out: ") + e.what());
    }
    return 0;
  }

 private:
  std::string out_ = "-";
};

}  // namespace

std::unique_ptr<Command> fly_command(CLI::App& sub) { return std::make_unique<FlyCommand>(sub); }
std::unique_ptr<Command> margin_command(CLI::App& sub) { return std::make_unique<MarginCommand>(sub); }
std::unique_ptr<Command> schema_command(CLI::App& sub) { return std::make_unique<SchemaCommand>(sub); }

}  // namespace quadcopter

namespace {

/// One line on stderr, exit status 2.
int usage_error(const std::string& prefix, const std::string& msg) {
  std::string line = msg;
  for (char& ch : line)
    if (ch == '\n') ch = ' ';
  while (!line.empty() && line.back() == ' ') line.pop_back();
  std::fprintf(stderr, "%s: %s\n", prefix.c_str(), line.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace quadcopter;
  const std::vector<std::string> names = {"fly", "experiment", "experiment-merge", "margin", "schema"};
  std::vector<std::string> args(argv + 1, argv + argc);
  // `fly` is the default: `quadcopter --seed 2` is `quadcopter fly --seed 2`.
  const bool top_help = !args.empty() && (args[0] == "-h" || args[0] == "--help");
  if (!top_help && (args.empty() || std::find(names.begin(), names.end(), args[0]) == names.end()))
    args.insert(args.begin(), "fly");
  CLI::App app{
      "Flies the reference quadcopter with the cascaded PX4-style autopilot through the Hilbert "
      "mission (or a step response) and prints J_r and J_omega; runs the paper's experiment; "
      "computes the rate loop's stability margins; prints the hyperparameter file's schema."};
  app.name("quadcopter");
  app.require_subcommand(1, 1);
  CLI::App* fly = app.add_subcommand("fly", "fly one flight (the default subcommand)");
  CLI::App* experiment =
      app.add_subcommand("experiment", "the paper's configurations over alphas and seeds (docs/results.md)");
  CLI::App* merge =
      app.add_subcommand("experiment-merge",
                         "combine the folders of `quadcopter experiment --shard I/N` into the summary: "
                         "experiment-merge SHARD_DIR... --out DIR");
  CLI::App* margin = app.add_subcommand(
      "margin", "the linearised body-rate loop's stability margins over proportional gains");
  CLI::App* schema = app.add_subcommand(
      "schema", "the hyperparameter file's schema as JSON: every field's path, type, unit, bounds, doc, default");
  std::unique_ptr<Command> commands[] = {
      fly_command(*fly),
      experiment_command(*experiment,
                         std::vector<std::string>(args.begin() + (top_help ? 0 : 1), args.end())),
      experiment_merge_command(*merge), margin_command(*margin), schema_command(*schema)};
  CLI::App* subs[] = {fly, experiment, merge, margin, schema};
  std::string prefix = "quadcopter";
  if (!top_help && args[0] != "fly") prefix += " " + args[0];
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    // `quadcopter --help`: the subcommands, then the options of `fly`, the default.
    if (top_help) {
      std::fputs(app.help().c_str(), stdout);
      std::fputs("\nOptions of `quadcopter fly` (the default subcommand):\n", stdout);
      std::fputs(fly->help("quadcopter").c_str(), stdout);
    } else {
      for (CLI::App* s : subs)
        if (s->parsed()) std::fputs(s->help("quadcopter").c_str(), stdout);
    }
    return 0;
  } catch (const CLI::ParseError& e) {
    return usage_error(prefix, e.what());
  }
  try {
    for (std::size_t i = 0; i < std::size(subs); ++i)
      if (subs[i]->parsed()) return commands[i]->run();
  } catch (const UsageError& e) {
    return usage_error(prefix, e.what());
  }
  return usage_error(prefix, "no subcommand");
}
