// quadcopter program: its subcommands (`quadcopter fly|experiment|experiment-merge|margin|schema`), each
// registering its flags on its own CLI::App and run after a successful parse (main.cpp).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

namespace quadcopter {

class Command {
 public:
  virtual ~Command() = default;
  /// Runs the parsed command; returns the exit status. Throws UsageError (flight_options.hpp)
  /// on a usage error CLI11 could not see.
  virtual int run() = 0;
};

/// `fly` (main.cpp).
std::unique_ptr<Command> fly_command(CLI::App& sub);
/// `margin` (margin.cpp's options).
std::unique_ptr<Command> margin_command(CLI::App& sub);
/// `experiment` (experiment_cli.cpp); `args` are the arguments after "experiment" (the shards'
/// key).
std::unique_ptr<Command> experiment_command(CLI::App& sub, std::vector<std::string> args);
/// `schema` (main.cpp): the hyperparameter file's schema.
std::unique_ptr<Command> schema_command(CLI::App& sub);
/// `experiment-merge` (experiment_cli.cpp).
std::unique_ptr<Command> experiment_merge_command(CLI::App& sub);

}  // namespace quadcopter
