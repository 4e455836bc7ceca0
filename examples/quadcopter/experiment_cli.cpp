// quadcopter program: the flags of `quadcopter experiment` and `quadcopter experiment-merge`
// (CLI11 subcommands, commands.hpp). The flags the experiment shares with `fly` are registered by
// flight_options.cpp's functions, so that they have one name, help text and validator.
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "experiment.hpp"
#include "flight_options.hpp"

namespace quadcopter::experiment {

namespace {

/// A validator of a seed list (parse_seeds()).
CLI::Validator seed_list() {
  return CLI::Validator(
      [](const std::string& text) {
        std::vector<std::uint64_t> seeds;
        std::string why;
        return parse_seeds(text, seeds, why) ? std::string() : why;
      },
      "", "LIST");
}

std::string num_text(double x) { return CLI::detail::to_string(x); }

/// The experiment's flags, registered on `app`, and their raw values.
struct ExperimentFlags {
  ExperimentOptions o;
  std::string seeds = "1,2,3", log_seeds, shard = "1/1";
  std::string gain_compression = "off";
  std::string dz_width = "auto";
  CLI::Option* dz_width_option = nullptr;
  double n1_s = 0, n2_s1 = 0, n2_a = 0, n3_s1 = 0, n3_s2 = 0;  // from o.deadzone (the rule's), below
  std::vector<double> notch;
  std::vector<CLI::Option*> widths;
  std::map<std::string, CLI::Option*> signal_flags;  // the signal-path flags, by name

  explicit ExperimentFlags(CLI::App& app) {
    o.progress = true;
    const auto& dz = o.deadzone.dz;
    n1_s = shortest_double(dz.hard.s);
    n2_s1 = shortest_double(dz.cubic.s1);
    n2_a = shortest_double(dz.cubic.a);
    n3_s1 = shortest_double(dz.smooth.s1);
    n3_s2 = shortest_double(dz.smooth.s2);
    app.add_option("--out", o.out,
                   "results folder, created if missing (must not be a file): one CSV log and one "
                   "spectrum per run, summary.json, summary.md, runs.json")
        ->required()
        ->type_name("DIR");
    app.add_option("--alpha", o.alphas, "alphas, scale of every loop's fixed-gain output, each >= 0")
        ->delimiter(',')
        ->check(check::non_negative())
        ->type_name("A,B,...")
        ->default_str("1,0.5");
    app.add_option("--seeds", seeds, "seeds of the sensor noise and gust, e.g. 1,2,3 or 4-9 or 1-3,7")
        ->check(seed_list())
        ->type_name("LIST")
        ->capture_default_str();
    app.add_option("--log-seeds", log_seeds,
                   "only these seeds' runs write their CSV logs (default: every seed)")
        ->check(seed_list())
        ->type_name("LIST");
    add_duration_option(app, o.duration, "the mission + 5 s");
    add_gyro_noise_option(app, o.gyro_noise);
    add_hf_cutoff_option(app, o.hf_cutoff_hz);
    app.add_option("--threads", o.threads, "flights in parallel, 1 to 256")
        ->check(check::range(1, 256))
        ->capture_default_str();
    add_log_every_option(app, o.log_every);
    add_protection_options(app, o.rate_p0, o.protection.sigma, o.protection.e_sigma, o.protection.box,
                           o.protection.cov_max);
    const auto width = [&](const char* flag, double& v, const std::string& help) {
      widths.push_back(
          app.add_option(flag, v, help + ", >= 0")->check(check::non_negative())->default_str(num_text(v)));
    };
    width("--n1-s", n1_s, "N1 (hard deadzone) half-width s, rad/s");
    width("--n2-s1", n2_s1, "N2 (cubic deadzone) half-width s1, rad/s");
    width("--n2-a", n2_a, "N2 curvature a, 1/(rad/s)^2");
    width("--n3-s1", n3_s1, "N3 (smooth deadzone) half-width s1, rad/s");
    width("--n3-s2", n3_s2, "N3 end of the transition s2 (> s1), rad/s");
    dz_width_option =
        app.add_option("--dz-width", dz_width,
                       "the deadzones' widths: auto (set on line from the noise floor of the "
                       "pitch-rate error, 3 sigma-hat, starting from --n1-s ... --n3-s2; "
                       "docs/algorithm.md 6.7), fixed (--n1-s ... --n3-s2, whose defaults are the "
                       "width rule's, docs/results.md \"The deadzone width\") or paper (the paper's "
                       "0.02 rad/s, N2 a 1000, N3 s2 0.05, fixed); default auto, fixed with "
                       "--rcac-config")
            ->check(CLI::IsMember({"auto", "fixed", "paper"}))
            ->capture_default_str();
    add_signal_path_options(app, o.signal.gyro_cutoff_hz, notch, o.signal.latency, &signal_flags);
    signal_flags["--rate-control"] = add_rate_control_option(
        app, o.signal.rate_control,
        "rate controller and gyro path, as quadcopter fly --rate-control: px4 (--gyro-cutoff "
        "default 40 Hz) or paper (30 Hz); default: --loop's");
    signal_flags["--loop"] = add_loop_option(app, o.signal.loop);
    signal_flags["--preset"] = add_preset_option(app, o.signal.preset);
    signal_flags["--rate"] = add_rate_option(
        app, o.signal.rate_hz, "autopilot step rate, Hz, as quadcopter fly --rate (default: --loop's)");
    app.add_option("--gain-compression", gain_compression,
                   "PX4's gain compression on G_omega's moment in every run, as quadcopter fly "
                   "--gain-compression: on, off")
        ->check(CLI::IsMember({"on", "off"}))
        ->capture_default_str();
    add_rcac_config_option(
        app, o.rcac_config,
        "; each configuration still sets the pitch-rate deadzone kind, whose widths then come "
        "from the file (not with --n1-s ... --n3-s2)");
    app.add_option("--shard", shard,
                   "fly only the I-th of N disjoint parts of the run list and write runs.json (no "
                   "summary); 1 <= I <= N")
        ->check(CLI::Validator(
            [](const std::string& s) {
              int i = 0, n = 0;
              return parse_shard(s, i, n) ? std::string() : "bad value '" + s + "' (I/N with 1 <= I <= N)";
            },
            "", "I/N"))
        ->type_name("I/N")
        ->capture_default_str();
    app.add_option("--merge", o.merge,
                   "(repeated, one per shard) fly nothing: combine the shards' runs.json into the "
                   "summary, as `quadcopter experiment-merge DIR... --out DIR`")
        ->check(check::existing_folder())
        ->type_name("DIR");
    app.footer(
        "Progress goes to stderr (a live line on a terminal, one line per run otherwise). Exit "
        "status: 0 done, 1 a run could not be configured or an output not written, 2 a usage "
        "error, 3 a run produced a non-finite value.");
  }

  /// The parsed flags as ExperimentOptions; throws UsageError.
  void finish() {
    std::string why;
    parse_seeds(seeds, o.seeds, why);
    if (!log_seeds.empty()) parse_seeds(log_seeds, o.log_seeds, why);
    parse_shard(shard, o.shard, o.shards);
    o.signal.gain_compression = gain_compression == "on";
    auto& dz = o.deadzone.dz;
    dz.hard.s = Scalar(n1_s);
    dz.cubic.s1 = Scalar(n2_s1);
    dz.cubic.a = Scalar(n2_a);
    dz.smooth.s1 = Scalar(n3_s1);
    dz.smooth.s2 = Scalar(n3_s2);
    notch_values(notch, o.signal.notch_hz, o.signal.notch_bw_hz);
    apply_loop(
        o.signal.loop, [this](const char* flag) { return signal_flags.at(flag)->count() > 0; },
        o.signal.preset, o.signal.rate_hz, o.signal.rate_control, o.signal.gyro_cutoff_hz);
    std::string width_flag;
    for (const CLI::Option* w : widths)
      if (w->count() > 0 && width_flag.empty()) width_flag = w->get_name();
    o.dz_width = dz_width_option->count() > 0 ? dz_width : o.rcac_config.empty() ? "auto" : "fixed";
    if (o.dz_width == "paper") {
      if (!width_flag.empty()) throw UsageError(width_flag + ": not with --dz-width paper (the paper's widths)");
      if (!o.rcac_config.empty()) throw UsageError("--dz-width paper: not with --rcac-config (the file gives the widths)");
      o.deadzone = DeadzoneParams::paper();
    }
    const std::string error = finish_options(o, width_flag);
    if (!error.empty()) throw UsageError(error);
  }
};

class ExperimentCommand final : public Command {
 public:
  ExperimentCommand(CLI::App& sub, std::vector<std::string> args) : flags_(sub), key_(shard_key(args)) {
    sub.footer("Flies every configuration (" + std::to_string(kNumConfigs) +
               ": fixed, adaptive, adaptive-n1/-n2/-n3 with the paper's deadzones on G_omega's pitch "
               "axis, and adaptive without deadzone plus one drift protection on G_omega: -sigma, "
               "-emod, -projection, -covbound) on the same order-2 Hilbert mission, noise and seeds, "
               "for each alpha and seed, and prints the table of J_r, J_omega, hf_moment_ratio, "
               "pitch_gain_drift, pitch_gain_growth and the oscillation measure (docs/quadcopter.md "
               "\"Experiment\", docs/results.md).\n\n" +
               sub.get_footer());
  }
  int run() override {
    flags_.finish();
    return run_and_write(flags_.o, key_);
  }

 private:
  ExperimentFlags flags_;
  std::vector<std::string> key_;
};

class MergeCommand final : public Command {
 public:
  explicit MergeCommand(CLI::App& sub) {
    sub.add_option("dirs", dirs_, "the folders of `quadcopter experiment --shard I/N`, all N of them")
        ->required()
        ->check(check::existing_folder())
        ->type_name("SHARD_DIR...");
    sub.add_option("--out", out_, "results folder of the merged summary.json, summary.md, runs.json")
        ->required()
        ->type_name("DIR");
  }
  int run() override {
    std::vector<std::string> args;
    try {
      args = shard_arguments(dirs_[0]);
    } catch (const std::exception& e) {
      throw UsageError(e.what());
    }
    // The shards' own arguments, read by the experiment's parser, plus the folders to merge.
    CLI::App app;
    ExperimentFlags flags(app);
    std::vector<std::string> all = args;
    all.insert(all.end(), {"--out", out_});
    for (const auto& d : dirs_) all.insert(all.end(), {"--merge", d});
    std::vector<std::string> reversed(all.rbegin(), all.rend());
    try {
      app.parse(reversed);
    } catch (const CLI::ParseError& e) {
      throw UsageError(dirs_[0] + "/runs.json: its arguments: " + e.what());
    }
    flags.finish();
    return run_and_write(flags.o, shard_key(all));
  }

 private:
  std::vector<std::string> dirs_;
  std::string out_;
};

}  // namespace

}  // namespace quadcopter::experiment

namespace quadcopter {

std::unique_ptr<Command> experiment_command(CLI::App& sub, std::vector<std::string> args) {
  return std::make_unique<experiment::ExperimentCommand>(sub, std::move(args));
}

std::unique_ptr<Command> experiment_merge_command(CLI::App& sub) {
  return std::make_unique<experiment::MergeCommand>(sub);
}

}  // namespace quadcopter
