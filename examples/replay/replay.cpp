// rcac-replay: command line of the log-replay tool (replay_core.hpp holds the replay itself).
#include <CLI/CLI.hpp>

#include "../common/enum_names.hpp"
#include "flown.hpp"
#include "mimo_format.hpp"
#include "replay_core.hpp"

using namespace rcac_replay;

int main(int argc, char** argv) {
  Options o;
  MimoOptions m;
  FlownOptions fo;
  std::pair<std::string, std::string> rcac_config;
  CLI::App app{"Replays the RCAC updater over a CSV log of steps (z, phi_0..phi_{n-1}, u_prev) and prints u, "
               "theta and the step's status after every step. The log is streamed (constant memory)."};
  app.name("rcac-replay");
  app.footer(
      "INPUT columns: a header line naming the columns, matched by name in any order, then one row per "
      "step: z (the performance variable), phi_0 .. phi_{n-1} (the regressor; n = 1 to 12, the number of "
      "phi_<i> columns), u_prev (the adaptive share of the control applied at the previous step: what "
      "the flown loop feeds back to the updater and the retrospective cost uses, not the total "
      "control). Other columns are refused unless named by --pass. nan/inf are a sensor dropout (the "
      "gains are held). A row that cannot be read (ragged, an empty or non-numeric field, or a last "
      "line without an end of line: a cut log) is named by file:line and refused (exit 2, nothing "
      "written) or, with --bad-rows skip, skipped and counted (the updater is told of the gap as of a "
      "dropout: its history restarts there).\n"
      "OUTPUT columns: the --pass columns, u (the control phi_k theta), theta_0 .. theta_{n-1} (the "
      "gains after the step), status (updated, warming_up, frozen, non_finite_input, "
      "numerical_guard). Written only when the whole replay succeeds.\n"
      "MIMO (--lz, --lu): z_0.., phi_<row>_<col>.. (LU x ltheta), u_prev_0.. in, u_0.., theta_0.., "
      "status out; any sizes (" +
      mimo_sizes_text() + " with up to 4 taps are compiled, others run on a run-time-size updater).\n"
      "stderr: one line with the number of rows and of rejected rows (non_finite_input, "
      "numerical_guard), the rows per status and, with --bad-rows skip, the rows skipped. Exit status "
      "2 on bad input or options.\n"
      "FLIGHT LOGS (--rcac-config FILE LOOP.AXIS, docs/replay.md): the input is a folder of PX4 ulog2csv "
      "CSV files (<log>_<topic>_0.csv; quadcopter fly --px4-log DIR writes one). FILE (the quadcopter "
      "program's hyperparameter file, docs/tuning.md) gives every setting of the axis's augmentation; z and "
      "phi are built from the logged rate set-point and gyro by the library's RcacAugmentation (gate, "
      "deadzone, normalisation, regressor, updater, protections), on the armed-and-flying segments of the "
      "log resampled to the rate loop's period. u_prev (--u-prev) is by default the flown meaning, the "
      "adaptive share of the applied moment (rcac's topic rcac_rate_adaptive). Output columns: timestamp, "
      "segment, e, z, u_prev, u, theta_0, theta_1, status; stderr: what was used, the final gains and the "
      "caveat that a replay is open loop.");
  app.add_option("input", o.input,
                 "CSV log (- for stdin): header naming z, phi_0 .. phi_{n-1}, u_prev (any order), then one row "
                 "per step")
      ->required();
  app.add_option("--pass", o.pass,
                 "an input column to pass through (e.g. a time stamp): copied, as text, to the front of each "
                 "output row; repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--bad-rows", o.bad_rows,
                 "a row that cannot be read: refuse (exit 2 naming file:line, nothing written) or skip (skip "
                 "and count it; a gap restarts the updater's history, as a dropout does)")
      ->check(CLI::IsMember({"refuse", "skip"}))
      ->capture_default_str();
  app.add_option("-o,--output", o.output,
                 "write the output CSV here instead of stdout (replaced only when the replay succeeds)");
  app.add_option("--p0", o.p0, "P0: one value (p0*I), n values (diagonal) or n*n (row-major), comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--theta0", o.theta0, "initial gains theta0, n comma-separated values (default 0)")->delimiter(',');
  app.add_option("--rz", m.rz,
                 "R_z > 0, weight of the retrospective performance (with --lz/--lu: one value times I, or the "
                 "LZ*LZ matrix row-major)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--ru", m.ru,
                 "R_u >= 0, weight of the control (0: one-row form; with --lz/--lu: one value times I, or the "
                 "LU*LU matrix row-major)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--lz", m.lz,
                 "MIMO format: number of performance variables; the log is z_0.., phi_<row>_<col>.. (row-major, "
                 "LU x ltheta), u_prev_0..; output u_0.., theta_0.., status")
      ->check(CLI::Range(1, 1000));
  app.add_option("--lu", m.lu, "MIMO format: number of controls (with --lz)")->check(CLI::Range(1, 1000));
  app.add_option("--lambda", o.lambda, "forgetting factor in (0, 1]")->capture_default_str();
  app.add_option("--filter", o.filter,
                 "target filter N_1,...,N_nf (1 to 4 taps), e.g. 0,-10; with --lz/--lu n_f*LZ*LU values (any n_f), "
                 "tap by tap, each row-major")
      ->delimiter(',');
  app.add_option("--warmup", o.warmup, "steps without update after start, >= 0 (default: n_f)")
      ->check(CLI::Range(0, 1000000000));
  app.add_flag("--float", o.single, "run in single precision (as on a flight controller)");
  app.add_option("--deadzone", o.deadzone,
                 "deadzone on z: none, hard or n1 (N1), cubic or n2 (N2), smooth or n3 (N3); n1..n3 are "
                 "the quadcopter program's names")
      ->check(CLI::IsMember(rcac_examples::enum_spellings<rcac::DeadzoneKind>(
          rcac_examples::Spellings::names_then_aliases)))
      ->capture_default_str();
  app.add_option("--dz-s", o.dz_s, "hard deadzone half-width s")->capture_default_str();
  app.add_option("--dz-s1", o.dz_s1, "cubic/smooth deadzone s1")->capture_default_str();
  app.add_option("--dz-s2", o.dz_s2, "smooth deadzone s2 (> s1)")->capture_default_str();
  app.add_option("--dz-a", o.dz_a, "cubic deadzone curvature a")->capture_default_str();
  app.add_option("--normalize", o.normalize,
                 "saturating map of z after the deadzone: none, rational, arctangent, algebraic, tanh, erf")
      ->check(CLI::IsMember(rcac_examples::enum_spellings<rcac::NormalizationKind>(rcac_examples::Spellings::names)))
      ->capture_default_str();
  app.add_option("--mu", o.mu, "normalisation bound mu")->capture_default_str();
  app.add_option("--nu", o.nu, "normalisation slope at 0, nu")->capture_default_str();
  app.add_option("--rcac-config", rcac_config,
                 "replay a flight log (a folder of ulog2csv CSV files) with the flown configuration: the "
                 "hyperparameter FILE and the augmentation LOOP.AXIS in it (rate.roll, rate.pitch, rate.yaw); "
                 "not with the updater, deadzone or normalisation flags")
      ->type_name("FILE LOOP.AXIS");
  app.add_option("--u-prev", fo.u_prev,
                 "with --rcac-config, the u_prev fed back: adaptive (the flown meaning: the adaptive share of "
                 "the applied moment, rcac's topic rcac_rate_adaptive u_applied[i]), total (the torque "
                 "set-point, vehicle_torque_setpoint or actuator_controls_0), zero, or column (--u-prev-column)")
      ->check(CLI::IsMember({"adaptive", "total", "zero", "column"}))
      ->capture_default_str();
  app.add_option("--u-prev-column", fo.u_prev_column, "with --u-prev column: the TOPIC:FIELD to feed back")
      ->type_name("TOPIC:FIELD");
  app.add_option("--rate-hz", fo.rate_hz,
                 "with --rcac-config, the rate loop's rate (the grid the log is resampled onto and the "
                 "regressor's dt); default: from the gyro topic's median sample interval")
      ->check(CLI::Range(1.0, 1e6));
  app.add_option("--max-gap", fo.max_gap_s,
                 "with --rcac-config, a topic sample older than S seconds is a gap, which ends a segment; "
                 "default: 3 of the topic's median sample intervals")
      ->check(CLI::Range(1e-6, 1e6))
      ->type_name("S");
  app.add_option("--fixed-kp", fo.fixed_kp,
                 "with --rcac-config, the loop's fixed proportional gain (e.g. PX4 MC_PITCHRATE_P), for the "
                 "summary's total K_p");
  app.add_option("--margin", fo.margin_preset,
                 "with --rcac-config, compare the total K_p with the rate loop's stability limit of this plant "
                 "preset (x500, x500-gz, sih, jmavsim; quadcopter margin's model on PX4's rate controller at "
                 "the replay's rate and final theta_1)")
      ->check(CLI::IsMember({"x500", "x500-gz", "sih", "jmavsim"}))
      ->type_name("PRESET");
  app.add_option("--gyro-cutoff", fo.margin_cutoff_hz,
                 "with --margin, the log's gyro low-pass (PX4 IMU_GYRO_CUTOFF), Hz, 0 (off) to below half the rate")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app.add_option("--latency", fo.margin_latency,
                 "with --margin, the command latency in rate-loop periods, 0 to 16")
      ->check(CLI::Range(0, 16))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (char& ch : what)
      if (ch == '\n') ch = ' ';
    fail(what);
  }
  if (app.count("--rcac-config") > 0) {
    // The file gives every setting: a flag that sets one too would be silently overridden.
    for (const char* flag : {"--p0", "--theta0", "--rz", "--ru", "--lz", "--lu", "--lambda", "--filter", "--warmup",
                             "--deadzone", "--dz-s", "--dz-s1", "--dz-s2", "--dz-a", "--normalize", "--mu", "--nu",
                             "--pass"})
      if (app.count(flag) > 0)
        fail(std::string(flag) + ": not with --rcac-config (the file gives every setting of the replayed axis)");
    if (fo.u_prev == "column" && fo.u_prev_column.empty()) fail("--u-prev column: needs --u-prev-column TOPIC:FIELD");
    if (fo.u_prev != "column" && app.count("--u-prev-column") > 0) fail("--u-prev-column: needs --u-prev column");
    for (const char* flag : {"--gyro-cutoff", "--latency"})
      if (app.count(flag) > 0 && fo.margin_preset.empty()) fail(std::string(flag) + ": needs --margin PRESET");
    fo.config_file = rcac_config.first;
    fo.target = rcac_config.second;
    return replay_flown(o, fo);
  }
  for (const char* flag : {"--u-prev", "--u-prev-column", "--rate-hz", "--max-gap", "--fixed-kp", "--margin",
                           "--gyro-cutoff", "--latency"})
    if (app.count(flag) > 0)
      fail(std::string(flag) + ": only with --rcac-config (a CSV log's u_prev is its u_prev column)");
  if (o.filter.empty()) fail("--filter: required (or --rcac-config FILE LOOP.AXIS for a flight log)");
  const bool mimo = m.lz > 0 || m.lu > 0;
  if (mimo && (m.lz == 0 || m.lu == 0)) fail(m.lz == 0 ? "--lz: needed with --lu" : "--lu: needed with --lz");
  if (!mimo) {
    if (o.filter.empty() || static_cast<int>(o.filter.size()) > kMaxFilter)
      fail("--filter: expected 1 to 4 taps, got " + std::to_string(o.filter.size()));
    if (m.rz.size() != 1) fail("--rz: expected one value (a matrix needs --lz/--lu)");
    if (m.ru.size() != 1) fail("--ru: expected one value (a matrix needs --lz/--lu)");
    o.rz = m.rz[0];
    o.ru = m.ru[0];
  }

  LineReader in(o.input);
  Counts counts;
  if (mimo) {
    const MimoFormat format = MimoFormat::from_header(in, m.lz, m.lu, o.pass);
    RowWriter out(o.output);
    counts = o.single ? replay_mimo_float(o, m, format, in, out) : replay_mimo_double(o, m, format, in, out);
    out.finish();
  } else {
    const SisoFormat format = SisoFormat::from_header(in, o.pass);
    RowWriter out(o.output);
    counts = o.single ? replay_float(o, format, in, out) : replay_double(o, format, in, out);
    out.finish();
  }
  std::cerr << "rcac-replay: " << counts.text() << "\n";
  return 0;
}
