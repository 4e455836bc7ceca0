// quadcopter program: the flags of one flight and the flags the subcommands share
// (flight_options.hpp).
#include "flight_options.hpp"

#include <array>
#include <cmath>
#include <cstdlib>

#include "../common/enum_names.hpp"
#include "rcac/core/deadzone.hpp"  // DeadzoneKind and its names

namespace quadcopter {

namespace {
[[noreturn]] void fail(const std::string& msg) { throw UsageError(msg); }
}  // namespace

CLI::Validator check::number(double lo, bool lo_open, double hi) {
  std::string range = std::string(lo_open ? "> " : ">= ") + CLI::detail::to_string(lo);
  if (hi < 1e308) range += " and <= " + CLI::detail::to_string(hi);
  return CLI::Validator(
      [=](const std::string& text) {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(x))
          return "'" + text + "' is not a finite number";
        if (x < lo || (lo_open && !(x > lo)) || x > hi) return "must be " + range + ", got " + text;
        return std::string();
      },
      "", range);
}

CLI::Option* add_duration_option(CLI::App& app, double& seconds, const std::string& default_text) {
  return app
      .add_option("--duration", seconds,
                  "seconds to fly, > 0 and at most " + std::to_string(static_cast<int>(kMaxDurationS)) +
                      " (default: " + default_text + ")")
      ->check(check::positive(kMaxDurationS));
}

CLI::Option* add_gyro_noise_option(CLI::App& app, double& sigma) {
  return app.add_option("--gyro-noise", sigma, "gyro white noise sigma, rad/s, >= 0")
      ->check(check::non_negative())
      ->capture_default_str();
}

CLI::Option* add_hf_cutoff_option(CLI::App& app, double& hz) {
  return app
      .add_option("--hf-cutoff", hz,
                  "cutoff of the summary's hf_moment_ratio (share of the pitching moment's energy "
                  "above it), Hz, >= 0")
      ->check(check::non_negative())
      ->capture_default_str();
}

CLI::Option* add_log_every_option(CLI::App& app, int& n) {
  return app.add_option("--log-every", n, "write every N-th step to the CSV log, 1 to 1000000")
      ->check(check::range(1, 1000000))
      ->capture_default_str();
}

CLI::Option* add_rcac_config_option(CLI::App& app, std::string& file, const std::string& more) {
  return app
      .add_option("--rcac-config", file,
                  "every RCAC hyperparameter from this JSON file (docs/tuning.md)" + more)
      ->check(check::existing_file())
      ->type_name("FILE");
}

CLI::Option* add_preset_option(CLI::App& app, std::string& preset) {
  return app.add_option("--preset", preset, "plant: x500 (Holybro X500, PX4 Gazebo base link only), x500-gz (the X500 as "
                         "PX4 Gazebo flies it: rotor links included, PX4's linear speed command map), "
                         "sih (PX4 SIH), jmavsim")
      ->check(CLI::IsMember({"x500", "x500-gz", "sih", "jmavsim"}))
      ->capture_default_str();
}

CLI::Option* add_rate_option(CLI::App& app, double& hz, const std::string& help) {
  return app.add_option("--rate", hz, help + ", > 0")->check(check::positive())->capture_default_str();
}

CLI::Option* add_rate_control_option(CLI::App& app, std::string& rate_control, const std::string& help) {
  return app.add_option("--rate-control", rate_control, help)
      ->check(CLI::IsMember({"paper", "px4"}))
      ->capture_default_str();
}

CLI::Option* add_loop_option(CLI::App& app, std::string& loop) {
  return app
      .add_option("--loop", loop,
                  "reference loop: px4 (PX4 v1.15 on a multicopter: its rate controller, gyro at 800 "
                  "Hz, IMU_GYRO_CUTOFF 40 Hz, plant x500-gz) or paper (the paper's era: rate "
                  "controller paper, 400 Hz, 30 Hz, plant x500); --preset, --rate, --rate-control, "
                  "--gyro-cutoff given override it")
      ->check(CLI::IsMember({kPx4Loop.name, kPaperLoop.name}))
      ->capture_default_str();
}

void apply_loop(const std::string& loop, const std::function<bool(const char* flag)>& given, std::string& preset,
                double& rate_hz, std::string& rate_control, double& gyro_cutoff_hz) {
  const LoopDefaults* d = loop_defaults(loop);
  if (d == nullptr) throw UsageError("--loop: must be px4 or paper, got '" + loop + "'");
  if (!given("--preset")) preset = d->preset;
  if (!given("--rate")) rate_hz = d->rate_hz;
  if (!given("--rate-control")) rate_control = d->rate_control;
  if (!given("--gyro-cutoff"))
    gyro_cutoff_hz = given("--rate-control") ? default_gyro_cutoff_hz(rate_control) : d->gyro_cutoff_hz;
}

void add_signal_path_options(CLI::App& app, double& cutoff_hz, std::vector<double>& notch, int& latency,
                             std::map<std::string, CLI::Option*>* opt) {
  CLI::Option* c =
      app.add_option("--gyro-cutoff", cutoff_hz,
                     "Butterworth low-pass on the rate loop's gyro (PX4 IMU_GYRO_CUTOFF), Hz; 0: off")
          ->check(check::non_negative())
          ->capture_default_str();
  CLI::Option* n =
      app.add_option("--gyro-notch", notch,
                     "notch on the rate loop's gyro (PX4 IMU_GYRO_NF0_FRQ, IMU_GYRO_NF0_BW), Hz; "
                     "HZ 0: off (default 0,20)")
          ->delimiter(',')
          ->check(check::non_negative())
          ->type_name("HZ,BW");
  CLI::Option* l =
      app.add_option("--latency", latency,
                     "command latency, whole autopilot periods (sensor -> controller -> mixer -> "
                     "ESC), 0 to " +
                         std::to_string(kMaxLatency))
          ->check(check::range(0, kMaxLatency))
          ->capture_default_str();
  if (opt != nullptr) {
    (*opt)["--gyro-cutoff"] = c;
    (*opt)["--gyro-notch"] = n;
    (*opt)["--latency"] = l;
  }
}

void notch_values(const std::vector<double>& v, double& hz, double& bw) {
  if (v.empty()) return;
  if (v.size() != 2) fail("--gyro-notch: expected HZ,BW, got " + std::to_string(v.size()) + " values");
  if (v[0] > 0.0 && !(v[1] > 0.0)) fail("--gyro-notch: BW must be > 0 when HZ > 0");
  hz = v[0];
  bw = v[1];
}

void add_protection_options(CLI::App& app, double& rate_p0, double& sigma, double& e_mod, double& box,
                            double& cov_max, std::map<std::string, CLI::Option*>* opt) {
  CLI::Option* o[5] = {
      app.add_option("--rate-p0", rate_p0,
                     "P0 of G_omega's augmentations (every axis), >= 0; 0: as configured")
          ->check(check::non_negative())
          ->capture_default_str(),
      app.add_option("--sigma-mod", sigma,
                     "sigma-modification (protection sigma): leakage per update, in (0, 1]")
          ->check(check::positive(1.0))
          ->capture_default_str(),
      app.add_option("--e-mod", e_mod, "e-modification (protection emod): per unit |z|, > 0")
          ->check(check::positive())
          ->capture_default_str(),
      app.add_option("--box", box, "box projection (protection projection): |K_p|, |K_i| <= B, > 0")
          ->check(check::positive())
          ->capture_default_str(),
      app.add_option("--cov-max", cov_max, "covariance bound (protection covbound): tr P <= F tr P0, > 0")
          ->check(check::positive())
          ->capture_default_str()};
  if (opt != nullptr) {
    const char* names[5] = {"--rate-p0", "--sigma-mod", "--e-mod", "--box", "--cov-max"};
    for (int i = 0; i < 5; ++i) (*opt)[names[i]] = o[i];
  }
}

void add_flight_options(CLI::App& app, FlightFlags& c) {
  FlightOptions& o = c.o;
  const auto add = [&](const std::string& flag, auto& value, const std::string& help) {
    CLI::Option* op = app.add_option(flag, value, help);
    c.opt[flag] = op;
    return op;
  };
  add("--controller", o.controller, "fixed (PX4 gains) or adaptive (RCAC on every loop)")
      ->check(CLI::IsMember({"fixed", "adaptive"}))
      ->capture_default_str();
  add("--deadzone", o.deadzone, "deadzone on the pitch-rate adaptive part: none, n1, n2, n3")
      ->check(CLI::IsMember(rcac_examples::enum_spellings<rcac::DeadzoneKind>(rcac_examples::Spellings::aliases)))
      ->capture_default_str();
  add("--dz-s", o.dz_s, "n1 half-width s, rad/s")->capture_default_str();
  add("--dz-s1", o.dz_s1, "n2/n3 half-width s1, rad/s")->capture_default_str();
  add("--dz-a", o.dz_a, "n2 curvature a")->capture_default_str();
  add("--dz-s2", o.dz_s2, "n3 end of the transition s2, rad/s")->capture_default_str();
  c.opt["--gate"] =
      app.add_option("--gate", c.gate, "plausibility gate on the rate loop's adaptation (adaptive): on, off")
          ->check(CLI::IsMember({"on", "off"}))
          ->capture_default_str();
  c.opt["--cascade-hold"] =
      app.add_option("--cascade-hold", c.cascade_hold,
                     "hold the outer loops' adaptation while an inner loop distrusts its "
                     "measurement (non-finite or gated), and 0.1 s after (adaptive): on, off")
          ->check(CLI::IsMember({"on", "off"}))
          ->capture_default_str();
  c.opt["--supervisor"] =
      app.add_option("--supervisor", c.supervisor,
                     "supervise the adaptation (adaptive): on an alarm (a gyro inconsistent with "
                     "itself or with the attitude, a loop without a finite measurement for 1 s) "
                     "restore the gains learned before it and fly the fixed gains until it "
                     "clears: on, off")
          ->check(CLI::IsMember({"on", "off"}))
          ->capture_default_str();
  c.opt["--gyro-check"] =
      app.add_option("--gyro-check", c.consistency,
                     "the gyro consistency check with its substitute rate (a stale, non-finite or "
                     "attitude-inconsistent axis is flown on the rate observed from the attitude) "
                     "for any controller; the adaptive default has it through --supervisor: on, off")
          ->check(CLI::IsMember({"on", "off"}))
          ->capture_default_str();
  c.opt["--gain-compression"] =
      app.add_option("--gain-compression", c.gain_compression,
                     "multiply G_omega's moment (fixed and adaptive) by PX4's gain compression, per "
                     "axis a gain in [0.3, 1] that falls while the moment oscillates above 10 Hz and "
                     "returns to 1 with a 10 s time constant (docs/algorithm.md 6.6): on, off "
                     "(default: on for the adaptive controller, one of its default protections; off "
                     "for fixed and with --rcac-config)")
          ->check(CLI::IsMember({"on", "off"}));
  c.opt["--dz-width"] =
      app.add_option("--dz-width", c.dz_width,
                     "the pitch-rate deadzone's width: auto (3 times the standard deviation of its "
                     "error, estimated while flying over quiet stretches, from --dz-s or --dz-s1 "
                     "on; docs/algorithm.md 6.7), fixed (--dz-s, --dz-s1, --dz-a, --dz-s2, whose "
                     "defaults are the width rule's, docs/results.md \"The deadzone width\") or "
                     "paper (the paper's 0.02 rad/s, n2 a 1000, n3 s2 0.05, fixed) (default: auto "
                     "with --deadzone n1, n2 or n3; fixed with --rcac-config)")
          ->check(CLI::IsMember({"auto", "fixed", "paper"}));
  add("--rate-protection", o.rate_protection,
      "one more drift protection on G_omega, every axis (adaptive): none, sigma "
      "(sigma-modification), emod (e-modification), projection (box), covbound (covariance bound)")
      ->check(CLI::IsMember({"none", "sigma", "emod", "projection", "covbound"}))
      ->capture_default_str();
  add_protection_options(app, o.rate_p0, o.sigma_mod, o.e_mod, o.box, o.cov_max, &c.opt);
  add("--dz-att", o.dz_att,
      "hard deadzone on G_q's adaptive part (every axis), rad; 0: none (default: the library's)");
  add("--att-box", o.att_box,
      "box projection |theta| <= B on G_q's adaptive gain (every axis); 0: none (default: the "
      "library's kAttitudeBox, 0.5)");
  add("--rate-box", o.rate_box,
      "box projection |K_p|, |K_i| <= B on G_omega's adaptive gains (every axis); 0: none "
      "(default: the library's kRateBox, 0.2)");
  add("--vel-leak", o.vel_leak,
      "sigma-modification (leakage toward theta0) on G_v's adaptive gains (every axis), per "
      "100 Hz step; 0: none (default: the library's kVelocityLeakage, 3e-5)");
  c.opt["--loop"] = add_loop_option(app, c.loop);
  c.opt["--preset"] = add_preset_option(app, o.preset);
  c.opt["--duration"] = add_duration_option(
      app, o.duration, "the whole mission and its touchdown (at most 2 s after the mission); shorter truncates it, longer hovers at the end");
  add("--seed", o.seed, "seed of the sensor noise (and, derived from it, of the gust), >= 0")
      ->check(CLI::Validator(
          [](const std::string& v) {
            return v.find('-') == std::string::npos ? std::string() : std::string("must be >= 0, got " + v);
          },
          // No description: CLI11 would append it to the type name ("UINT:UINT").
          "", "non-negative"))
      ->capture_default_str();
  c.opt["--float"] =
      app.add_flag("--float", o.single_precision, "run the autopilot in single precision (default double)");
  c.opt["--rate"] = add_rate_option(
      app, o.rate_hz, "autopilot step rate, Hz (rate and attitude loops; G_r, G_v at min(100, rate) Hz)");
  // The gyro path G_omega sees and the command latency (docs/signal_path.md).
  add_signal_path_options(app, o.gyro_cutoff_hz, c.gyro_notch, o.latency, &c.opt);
  c.opt["--rate-control"] = add_rate_control_option(
      app, o.rate_control,
      "rate controller and gyro path: px4 (PX4 v1.15: D from the filtered gyro, "
      "i_factor, anti-windup from the mixer's saturation, no clamp; G_omega at --rate; "
      "--gyro-cutoff default 40 Hz) or paper (the paper's era: D from the notched gyro, "
      "clamp and anti-windup in the loop; --gyro-cutoff default 30 Hz); default: --loop's");
  add("--rate-p", c.rate_p,
      "G_omega's proportional gains (PX4 MC_ROLLRATE_P, MC_PITCHRATE_P, MC_YAWRATE_P): one value "
      "(roll and pitch) or ROLL,PITCH,YAW (default 0.15,0.15,0.2)")
      ->delimiter(',')
      ->type_name("P|R,P,Y");
  // Sensor noise.
  c.opt["--gyro-noise"] = add_gyro_noise_option(app, o.gyro_noise);
  add("--gyro-bias", c.gyro_bias, "constant gyro bias P,Q,R, rad/s (body FRD)")
      ->delimiter(',')
      ->type_name("P,Q,R");
  add("--attitude-noise", o.attitude_noise, "attitude noise sigma, rad")->capture_default_str();
  add("--position-noise", o.position_noise, "position noise sigma, m")->capture_default_str();
  add("--velocity-noise", o.velocity_noise, "velocity noise sigma, m/s")->capture_default_str();
  add("--accel-noise", o.acceleration_noise, "acceleration noise sigma, m/s^2")->capture_default_str();
  c.opt["--no-noise"] =
      app.add_flag("--no-noise", c.no_noise, "perfect sensors (noise flags given still apply)");
  // alpha.
  add("--alpha", c.alpha, "alpha of all four loops (scale of the fixed-gain output)")->capture_default_str();
  add("--alpha-r", o.alpha_r, "alpha of G_r (position), overrides --alpha");
  add("--alpha-v", o.alpha_v, "alpha of G_v (velocity), overrides --alpha");
  add("--alpha-q", o.alpha_q, "alpha of G_q (attitude), overrides --alpha");
  add("--alpha-w", o.alpha_w, "alpha of G_omega (body rate), overrides --alpha");
  // Wind and faults.
  add("--wind", c.wind, "constant wind N,E,D, m/s (velocity of the air, world NED)")
      ->delimiter(',')
      ->type_name("N,E,D");
  add("--gust", c.gust, "gust sigma, m/s: one value (all axes) or N,E,D")
      ->delimiter(',')
      ->type_name("S|N,E,D");
  add("--gust-tau", o.gust_time_constant, "gust correlation time, s")->capture_default_str();
  add("--rotor-fault", c.rotor_fault,
      "from T (s) on, rotor ROTOR (0..3, PX4 quad-X order) is capped at BETA * max thrust")
      ->delimiter(',')
      ->type_name("ROTOR,BETA,T");
  add("--dropout", c.dropout, "every estimate is NaN during [T0, T1) s")->delimiter(',')->type_name("T0,T1");
  add("--gyro-burst", c.gyro_burst, "extra gyro white noise of SIGMA rad/s (per axis) during [T0, T1) s")
      ->delimiter(',')
      ->type_name("SIGMA,T0,T1");
  add("--gyro-spike", c.gyro_spike,
      "N (default 1) gyro samples of AXIS (roll|pitch|yaw) read VALUE rad/s, from T s on")
      ->delimiter(',')
      ->type_name("AXIS,VALUE,T[,N]");
  add("--sensor-stuck", c.sensor_stuck,
      "CHANNEL repeats its value of T0 during [T0, T1) s; CHANNEL: gyro-p|gyro-q|gyro-r, "
      "pos-x|y|z, vel-x|y|z, acc-x|y|z, attitude")
      ->delimiter(',')
      ->type_name("CHANNEL,T0,T1");
  add("--sensor-nan", c.sensor_nan, "CHANNEL (as --sensor-stuck) is NaN during [T0, T1) s")
      ->delimiter(',')
      ->type_name("CHANNEL,T0,T1");
  add("--gyro-bias-step", c.bias_step, "from T s on, gyro bias P,Q,R rad/s is added")
      ->delimiter(',')
      ->type_name("P,Q,R,T");
  add("--gyro-scale", c.gyro_scale,
      "from T s on, gyro axis i reads (1 + E_i) times the rate (scale-factor error)")
      ->delimiter(',')
      ->type_name("EP,EQ,ER,T");
  add("--gyro-lag", c.gyro_lag,
      "during [T0, T1) s, gyro AXIS (roll|pitch|yaw|all) reads its value of N autopilot periods "
      "earlier (N 1..64)")
      ->delimiter(',')
      ->type_name("AXIS,N,T0,T1");
  add("--attitude-bias", c.attitude_bias,
      "from T s on, the attitude estimate is off by the body rotation ROLL,PITCH,YAW (rad)")
      ->delimiter(',')
      ->type_name("ROLL,PITCH,YAW,T");
  // Vehicle changes: the autopilot keeps the preset's gains, geometry and hover thrust.
  add("--payload", c.payload, "extra mass as a fraction of the preset's (0.25: 25 % heavier), > -1");
  add("--com-offset", c.com_offset, "centre of mass moved by X,Y m (body FRD) from the rotors' centre")
      ->delimiter(',')
      ->type_name("X,Y");
  add("--inertia-scale", c.inertia_scale,
      "principal moments of inertia times S: one value (all axes) or X,Y,Z")
      ->delimiter(',')
      ->type_name("S|X,Y,Z");
  add("--motor-tau-scale", o.motor_tau_scale, "both motor time constants times S, > 0")
      ->capture_default_str();
  add("--rotor-loss", c.rotor_loss,
      "from T s on, rotor ROTOR (0..3) gives (1 - LOSS) of the thrust every command asks for "
      "(loss of effectiveness, LOSS in [0, 1))")
      ->delimiter(',')
      ->type_name("ROTOR,LOSS,T");
  add("--battery-sag", c.battery_sag,
      "thrust per command falls linearly from 1 at T0 to (1 - LOSS) at T1 s, then stays")
      ->delimiter(',')
      ->type_name("LOSS,T0,T1");
  // Mission.
  add("--order", o.order, "Hilbert curve order (1..6; 2: 16 waypoints)")->capture_default_str();
  add("--spacing", o.spacing, "Hilbert grid spacing, m")->capture_default_str();
  add("--altitude", o.altitude, "mission (and step) altitude, m")->capture_default_str();
  add("--speed", o.speed, "cruise speed along the legs, m/s")->capture_default_str();
  add("--step", c.step,
      "fly a step response instead of the mission, AXIS:SIZE, from hover: x|y|z:m (hover step), "
      "yaw:rad, roll|pitch:rad (attitude step, outer loops open)")
      ->type_name("AXIS:SIZE");
  add("--step-time", o.step.time, "when the step happens, s")->capture_default_str();
  // Output.
  c.opt["--hf-cutoff"] = add_hf_cutoff_option(app, o.hf_cutoff_hz);
  add("--log", c.log_path, "write the per-step CSV log to FILE")->type_name("FILE");
  c.opt["--log-every"] = add_log_every_option(app, o.log_every);
  add("--px4-log", o.px4_log,
      "write the flight as PX4's ulog2csv would (one quadcopter_<topic>_0.csv per topic, every rate-loop "
      "tick) into folder DIR, for rcac-replay (docs/replay.md)")
      ->type_name("DIR");
  // Processor in the loop (pil_link.hpp, docs/benchmarks.md "Processor in the loop").
  add("--pil", o.pil.elf,
      "fly the autopilot's commands from the PIL image ELF (benchmarks/embedded/pil) under QEMU, which gets "
      "every tick's sensor sample; the host's float autopilot runs alongside and the commands are compared "
      "bit for bit (needs --float)")
      ->type_name("ELF")
      ->check(check::existing_file());
  add("--pil-machine", o.pil.machine, "QEMU -machine of the PIL image")->capture_default_str();
  add("--pil-cpu", o.pil.cpu, "QEMU -cpu of the PIL image")->capture_default_str();
  add("--pil-qemu", o.pil.qemu, "the emulator")->capture_default_str();
  add("--pil-ticks", o.pil.ticks,
      "write every tick's instruction count, what the tick did and both commands to FILE (CSV)")
      ->type_name("FILE");
  add("--pil-replay-tick", o.pil.replay_tick,
      "write the input stream that replays tick N (from 0) alone on the image (configuration, the image's "
      "state before the tick, its sample) to --pil-replay's file")
      ->type_name("N")
      ->check(check::range(0, 1 << 30));
  add("--pil-replay", o.pil.replay, "the file of --pil-replay-tick's stream")->type_name("FILE");
  add("--summary", c.summary_path, "write the JSON summary to FILE (- for stdout)")->type_name("FILE");
  c.opt["--quiet"] = app.add_flag("-q,--quiet", c.quiet, "do not print the human summary");
  c.opt["--allow-incomplete"] =
      app.add_flag("--allow-incomplete", c.allow_incomplete,
                   "exit 0 when the flight does not complete the mission (default: exit 3, after writing the "
                   "log and the summary)");
  // RCAC hyperparameters (rcac_config.hpp, docs/tuning.md).
  c.opt["--rcac-config"] = add_rcac_config_option(
      app, c.rcac_config,
      " (implies --controller adaptive; --deadzone then sets the pitch rate deadzone's kind only, "
      "the --dz-* widths and the other protections come from the file)");
  add("--write-rcac-config", c.write_rcac_config,
      "write the hyperparameters (the defaults, or --rcac-config's; with --dz-width paper the "
      "defaults with the paper's pitch-rate deadzone widths) as a JSON file and exit")
      ->type_name("FILE");
  add("--write-px4-params", c.write_px4_params,
      "write the hyperparameters as a PX4 parameter file (MPC_RCAC_*) and exit")
      ->type_name("FILE");
}

bool write_config_files(const FlightFlags& c) {
  if (c.write_rcac_config.empty() && c.write_px4_params.empty()) return false;
  auto h = c.o.rcac ? c.o.rcac : default_rcac_config();
  // The paper's widths one flag away from the file's defaults, the width rule's (a file read with
  // --rcac-config keeps its own: --dz-width paper is refused with it).
  if (c.given("--dz-width") && c.dz_width == "paper" && !c.o.rcac) h = with_paper_widths(*h);
  if (!c.write_rcac_config.empty()) {
    try {
      write_text_file(c.write_rcac_config, rcac_config_text(*h));
    } catch (const std::exception& e) {
      fail(std::string("--write-rcac-config: ") + e.what());
    }
  }
  if (!c.write_px4_params.empty()) {
    std::string text;
    try {
      text = px4_params_text(*h);
    } catch (const RcacConfigError& e) {
      fail(std::string("--write-px4-params: ") + e.what());
    }
    try {
      write_text_file(c.write_px4_params, text);
    } catch (const std::exception& e) {
      fail(std::string("--write-px4-params: ") + e.what());
    }
  }
  return true;
}

/// The flag for a library parameter name (FlightError / ConfigError::parameter).
std::string flag_for(const std::string& p, const FlightFlags& c) {
  static const std::map<std::string, std::string> table = {
      {"preset", "--preset"},
      {"controller", "--controller"},
      {"deadzone", "--deadzone"},
      {"s", "--dz-s"},
      {"s1", "--dz-s1"},
      {"a", "--dz-a"},
      {"s2", "--dz-s2"},
      {"duration", "--duration"},
      {"gyro_noise", "--gyro-noise"},
      {"gyro_bias", "--gyro-bias"},
      {"attitude_noise", "--attitude-noise"},
      {"position_noise", "--position-noise"},
      {"velocity_noise", "--velocity-noise"},
      {"acceleration_noise", "--accel-noise"},
      {"mean", "--wind"},
      {"gust_std", "--gust"},
      {"gust_time_constant", "--gust-tau"},
      {"rotor_fault.rotor", "--rotor-fault"},
      {"rotor_fault.beta", "--rotor-fault"},
      {"rotor_fault.start_time", "--rotor-fault"},
      {"dropout.start_time", "--dropout"},
      {"dropout.end_time", "--dropout"},
      {"gyro_burst.sigma", "--gyro-burst"},
      {"gyro_burst.start_time", "--gyro-burst"},
      {"gyro_burst.end_time", "--gyro-burst"},
      {"gyro_spike.axis", "--gyro-spike"},
      {"gyro_spike.value", "--gyro-spike"},
      {"gyro_spike.time", "--gyro-spike"},
      {"gyro_spike.samples", "--gyro-spike"},
      {"stuck.channel", "--sensor-stuck"},
      {"stuck.start_time", "--sensor-stuck"},
      {"stuck.end_time", "--sensor-stuck"},
      {"nan.channel", "--sensor-nan"},
      {"nan.start_time", "--sensor-nan"},
      {"nan.end_time", "--sensor-nan"},
      {"bias_step.bias", "--gyro-bias-step"},
      {"bias_step.time", "--gyro-bias-step"},
      {"gyro_scale.error", "--gyro-scale"},
      {"gyro_scale.time", "--gyro-scale"},
      {"gyro_lag.axis", "--gyro-lag"},
      {"gyro_lag.samples", "--gyro-lag"},
      {"gyro_lag.start_time", "--gyro-lag"},
      {"gyro_lag.end_time", "--gyro-lag"},
      {"attitude_bias.angle", "--attitude-bias"},
      {"attitude_bias.time", "--attitude-bias"},
      {"change.mass_scale", "--payload"},
      {"change.inertia_scale", "--inertia-scale"},
      {"change.com_offset", "--com-offset"},
      {"change.motor_time_constant_scale", "--motor-tau-scale"},
      {"change.rotor_loss.rotor", "--rotor-loss"},
      {"change.rotor_loss.loss", "--rotor-loss"},
      {"change.rotor_loss.time", "--rotor-loss"},
      {"change.battery_sag.loss", "--battery-sag"},
      {"change.battery_sag.start_time", "--battery-sag"},
      {"change.battery_sag.end_time", "--battery-sag"},
      {"inertia", "--inertia-scale"},
      {"rotor_x", "--com-offset"},
      {"order", "--order"},
      {"spacing", "--spacing"},
      {"altitude", "--altitude"},
      {"cruise_speed", "--speed"},
      {"step", "--step"},
      {"step_time", "--step-time"},
      {"step_rate_hz", "--rate"},
      {"log_every", "--log-every"},
      {"px4_log", "--px4-log"},
      {"pil", "--pil"},
      {"position_rate_hz", "--rate"},
      {"velocity_rate_hz", "--rate"},
      {"attitude_rate_hz", "--rate"},
      {"rate_rate_hz", "--rate"},
      {"gyro_cutoff_hz", "--gyro-cutoff"},
      {"gyro_notch_hz", "--gyro-notch"},
      {"gyro_notch_bandwidth_hz", "--gyro-notch"},
      {"command_latency", "--latency"},
      {"supervisor.checkpoint_s", "--supervisor"},
      {"consistency.threshold", "--supervisor"},
      {"rate_p", "--rate-p"},
  };
  const auto it = table.find(p);
  if (it != table.end()) return it->second;
  static const std::map<std::string, std::string> alphas = {{"alpha_position", "--alpha-r"},
                                                            {"alpha_velocity", "--alpha-v"},
                                                            {"alpha_attitude", "--alpha-q"},
                                                            {"alpha_rate", "--alpha-w"}};
  const auto a = alphas.find(p);
  if (a != alphas.end()) return c.given(a->second) ? a->second : std::string("--alpha");
  return p;
}

std::array<double, 3> three(const std::vector<double>& v, const char* flag, bool allow_one) {
  if (allow_one && v.size() == 1) return {{v[0], v[0], v[0]}};
  if (v.size() != 3)
    fail(std::string(flag) + ": expected " + (allow_one ? "1 or 3" : "3") + " comma-separated values, got " +
         std::to_string(v.size()));
  return {{v[0], v[1], v[2]}};
}

/// A finite number from a flag's field (`what` names the field in the message).
double number(const std::string& text, const char* flag, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    fail(std::string(flag) + ": " + what + " '" + text + "' is not a finite number");
  return v;
}

/// CHANNEL,T0,T1 of --sensor-stuck / --sensor-nan (nothing when the flag is empty).
void channel_window(const std::vector<std::string>& v, const char* flag, int& channel, double& t0,
                    double& t1) {
  if (v.empty()) return;
  if (v.size() != 3)
    fail(std::string(flag) + ": expected CHANNEL,T0,T1, got " + std::to_string(v.size()) + " values");
  const std::vector<std::string>& names = sensor_channel_names();
  channel = -1;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (v[0] == names[i]) channel = static_cast<int>(i);
  if (channel < 0) {
    std::string all;
    for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
    fail(std::string(flag) + ": unknown CHANNEL '" + v[0] + "' (" + all + ")");
  }
  t0 = number(v[1], flag, "T0");
  t1 = number(v[2], flag, "T1");
}

namespace {

/// Exactly `n` values of a comma-separated flag (`form` is its TYPE_NAME for the message).
void count(const std::vector<double>& v, std::size_t n, const char* flag, const char* form) {
  if (v.size() != n)
    fail(std::string(flag) + ": expected " + form + ", got " + std::to_string(v.size()) + " values");
}

/// The sensor faults beyond the first ones and the vehicle changes (the library validates the
/// values; here only their form).
void finish_scenarios(FlightFlags& c) {
  FlightOptions& o = c.o;
  if (c.given("--gyro-scale")) {
    count(c.gyro_scale, 4, "--gyro-scale", "EP,EQ,ER,T");
    o.gyro_scale = {{c.gyro_scale[0], c.gyro_scale[1], c.gyro_scale[2]}};
    o.gyro_scale_time = c.gyro_scale[3];
  }
  if (c.given("--gyro-lag")) {
    const auto& k = c.gyro_lag;
    if (k.size() != 4) fail("--gyro-lag: expected AXIS,N,T0,T1, got " + std::to_string(k.size()) + " values");
    static const char* const axes[] = {"roll", "pitch", "yaw", "all"};
    o.lag_axis = -1;
    for (int i = 0; i < 4; ++i)
      if (k[0] == axes[i]) o.lag_axis = i;
    if (o.lag_axis < 0) fail("--gyro-lag: AXIS must be roll, pitch, yaw or all, not '" + k[0] + "'");
    const double n = number(k[1], "--gyro-lag", "N");
    if (!(n >= 1.0 && n <= 64.0) || std::floor(n) < n)
      fail("--gyro-lag: N must be a whole number from 1 to 64");
    o.lag_samples = static_cast<int>(n);
    o.lag_start = number(k[2], "--gyro-lag", "T0");
    o.lag_end = number(k[3], "--gyro-lag", "T1");
  }
  if (c.given("--attitude-bias")) {
    count(c.attitude_bias, 4, "--attitude-bias", "ROLL,PITCH,YAW,T");
    o.attitude_bias = {{c.attitude_bias[0], c.attitude_bias[1], c.attitude_bias[2]}};
    o.attitude_bias_time = c.attitude_bias[3];
  }
  if (c.given("--payload")) {
    if (!(c.payload > -1.0 && std::isfinite(c.payload))) fail("--payload: must be finite and > -1");
    o.mass_scale = 1.0 + c.payload;
  }
  if (c.given("--com-offset")) {
    count(c.com_offset, 2, "--com-offset", "X,Y");
    o.com_offset = {{c.com_offset[0], c.com_offset[1]}};
  }
  if (c.given("--inertia-scale")) o.inertia_scale = three(c.inertia_scale, "--inertia-scale", true);
  if (c.given("--rotor-loss")) {
    const auto& f = c.rotor_loss;
    count(f, 3, "--rotor-loss", "ROTOR,LOSS,T");
    if (!(f[0] >= 0.0 && f[0] <= 3.0) || std::floor(f[0]) < f[0])
      fail("--rotor-loss: ROTOR must be 0, 1, 2 or 3");
    o.loss_rotor = static_cast<int>(f[0]);
    o.loss_fraction = f[1];
    o.loss_time = f[2];
  }
  if (c.given("--battery-sag")) {
    count(c.battery_sag, 3, "--battery-sag", "LOSS,T0,T1");
    o.sag_loss = c.battery_sag[0];
    o.sag_start = c.battery_sag[1];
    o.sag_end = c.battery_sag[2];
  }
}

}  // namespace

void finish_flight_options(FlightFlags& c) {
  FlightOptions& o = c.o;
  if (!c.given("--alpha-r")) o.alpha_r = c.alpha;
  if (!c.given("--alpha-v")) o.alpha_v = c.alpha;
  if (!c.given("--alpha-q")) o.alpha_q = c.alpha;
  if (!c.given("--alpha-w")) o.alpha_w = c.alpha;
  if (c.no_noise) {
    if (!c.given("--gyro-noise")) o.gyro_noise = 0.0;
    if (!c.given("--attitude-noise")) o.attitude_noise = 0.0;
    if (!c.given("--position-noise")) o.position_noise = 0.0;
    if (!c.given("--velocity-noise")) o.velocity_noise = 0.0;
    if (!c.given("--accel-noise")) o.acceleration_noise = 0.0;
  }
  if (c.given("--gyro-bias")) o.gyro_bias = three(c.gyro_bias, "--gyro-bias", false);
  if (c.given("--wind")) o.wind = three(c.wind, "--wind", false);
  if (c.given("--gust")) o.gust = three(c.gust, "--gust", true);
  notch_values(c.gyro_notch, o.gyro_notch_hz, o.gyro_notch_bw_hz);
  apply_loop(c.loop, [&c](const char* flag) { return c.given(flag); }, o.preset, o.rate_hz, o.rate_control,
             o.gyro_cutoff_hz);
  if (c.given("--rate-p")) {
    if (c.rate_p.size() == 1) c.rate_p = {c.rate_p[0], c.rate_p[0], o.rate_p[2]};
    o.rate_p = three(c.rate_p, "--rate-p", false);
  }
  if (c.given("--rotor-fault")) {
    const auto& f = c.rotor_fault;
    if (f.size() != 3)
      fail("--rotor-fault: expected ROTOR,BETA,T, got " + std::to_string(f.size()) + " values");
    if (!(f[0] >= 0.0 && f[0] <= 3.0) || std::floor(f[0]) < f[0])
      fail("--rotor-fault: ROTOR must be 0, 1, 2 or 3");
    o.fault_rotor = static_cast<int>(f[0]);
    o.fault_beta = f[1];
    o.fault_time = f[2];
  }
  if (c.given("--dropout")) {
    if (c.dropout.size() != 2)
      fail("--dropout: expected T0,T1, got " + std::to_string(c.dropout.size()) + " values");
    o.dropout_start = c.dropout[0];
    o.dropout_end = c.dropout[1];
  }
  o.gate = c.gate == "on";
  o.cascade_hold = c.cascade_hold == "on";
  o.supervisor = c.supervisor == "on";
  o.consistency = c.consistency == "on";
  // On by default for the adaptive controller (docs/robustness.md "Gain compression"); the file's
  // flight (--rcac-config, below) adds nothing of the program's.
  o.gain_compression = c.given("--gain-compression") ? c.gain_compression == "on" : o.controller == "adaptive";
  {
    // The width: auto unless asked otherwise (a flight without a pitch-rate deadzone has none to
    // set), fixed for the file's flight, which adds nothing of the program's.
    const bool given = c.given("--dz-width");
    const std::string width = given ? c.dz_width : c.given("--rcac-config") ? "fixed" : "auto";
    o.dz_width_auto = width == "auto" && (given || o.deadzone != "none");
    if (width == "paper") {
      for (const char* flag : {"--dz-s", "--dz-s1", "--dz-a", "--dz-s2"})
        if (c.given(flag)) fail(std::string(flag) + ": not with --dz-width paper (the paper's widths)");
      if (c.given("--rcac-config")) fail("--dz-width paper: not with --rcac-config (the file gives the widths)");
      const rcac::Deadzone<double>::Params paper{};
      o.dz_s = paper.hard.s;
      o.dz_s1 = paper.cubic.s1;
      o.dz_a = paper.cubic.a;
      o.dz_s2 = paper.smooth.s2;
    }
  }
  for (const char* f : {"--pil-machine", "--pil-cpu", "--pil-qemu", "--pil-ticks", "--pil-replay-tick", "--pil-replay"})
    if (c.given(f) && !c.given("--pil")) fail(std::string(f) + ": needs --pil");
  if (c.given("--pil-replay-tick") != c.given("--pil-replay"))
    fail("--pil-replay-tick: goes with --pil-replay FILE");
  if (c.given("--dz-att") && !(o.dz_att >= 0.0 && std::isfinite(o.dz_att)))
    fail("--dz-att: must be finite and >= 0");
  if (c.given("--att-box") && !(o.att_box >= 0.0 && std::isfinite(o.att_box)))
    fail("--att-box: must be finite and >= 0");
  if (c.given("--rate-box") && !(o.rate_box >= 0.0 && std::isfinite(o.rate_box)))
    fail("--rate-box: must be finite and >= 0");
  if (c.given("--vel-leak") && !(o.vel_leak >= 0.0 && std::isfinite(o.vel_leak)))
    fail("--vel-leak: must be finite and >= 0");
  if (c.given("--gyro-burst")) {
    const auto& b = c.gyro_burst;
    if (b.size() != 3)
      fail("--gyro-burst: expected SIGMA,T0,T1, got " + std::to_string(b.size()) + " values");
    o.burst_sigma = b[0];
    o.burst_start = b[1];
    o.burst_end = b[2];
  }
  if (c.given("--gyro-spike")) {
    const auto& k = c.gyro_spike;
    if (k.size() != 3 && k.size() != 4)
      fail("--gyro-spike: expected AXIS,VALUE,T[,N], got " + std::to_string(k.size()) + " values");
    static const char* const axes[] = {"roll", "pitch", "yaw"};
    o.spike_axis = -1;
    for (int i = 0; i < 3; ++i)
      if (k[0] == axes[i]) o.spike_axis = i;
    if (o.spike_axis < 0) fail("--gyro-spike: AXIS must be roll, pitch or yaw, not '" + k[0] + "'");
    o.spike_value = number(k[1], "--gyro-spike", "VALUE");
    o.spike_time = number(k[2], "--gyro-spike", "T");
    if (k.size() == 4) {
      const double n = number(k[3], "--gyro-spike", "N");
      if (!(n >= 1.0 && n <= 1e9) || std::floor(n) < n) fail("--gyro-spike: N must be a whole number >= 1");
      o.spike_samples = static_cast<int>(n);
    }
  }
  channel_window(c.sensor_stuck, "--sensor-stuck", o.stuck_channel, o.stuck_start, o.stuck_end);
  channel_window(c.sensor_nan, "--sensor-nan", o.nan_channel, o.nan_start, o.nan_end);
  if (c.given("--gyro-bias-step")) {
    const auto& b = c.bias_step;
    if (b.size() != 4)
      fail("--gyro-bias-step: expected P,Q,R,T, got " + std::to_string(b.size()) + " values");
    o.bias_step = {{b[0], b[1], b[2]}};
    o.bias_step_time = b[3];
  }
  finish_scenarios(c);
  if (c.given("--step")) {
    const auto colon = c.step.find(':');
    if (colon == std::string::npos) fail("--step: expected AXIS:SIZE, e.g. pitch:0.2");
    const std::string axis = c.step.substr(0, colon), size = c.step.substr(colon + 1);
    static const char* const axes[] = {"x", "y", "z", "yaw", "roll", "pitch"};
    bool known = false;
    for (const char* a : axes) known = known || axis == a;
    if (!known) fail("--step: unknown axis '" + axis + "' (x, y, z, yaw, roll, pitch)");
    char* end = nullptr;
    const double v = std::strtod(size.c_str(), &end);
    if (size.empty() || end != size.c_str() + size.size() || !std::isfinite(v))
      fail("--step: '" + size + "' is not a number");
    o.step.axis = axis;
    o.step.size = v;
  }
  if (c.given("--rcac-config")) {
    for (const char* flag : {"--dz-s", "--dz-s1", "--dz-a", "--dz-s2"})
      if (c.given(flag))
        fail(std::string(flag) + ": not with --rcac-config (the file gives the deadzone widths)");
    for (const char* flag : {"--dz-att", "--att-box", "--rate-box", "--vel-leak", "--gate", "--supervisor"})
      if (c.given(flag))
        fail(std::string(flag) +
             ": not with --rcac-config (the file gives the deadzones and "
             "protections)");
    if (c.given("--controller") && c.o.controller != "adaptive")
      fail("--rcac-config: needs --controller adaptive");
    c.o.controller = "adaptive";
    // The file's flight is its hyperparameters with nothing of the program's added (as the gate).
    c.o.supervisor = false;
    if (!c.given("--gain-compression")) c.o.gain_compression = false;
    c.o.deadzone_over_file = c.given("--deadzone");
    try {
      c.o.rcac = read_rcac_config(c.rcac_config);
    } catch (const RcacConfigError& e) {
      fail("--rcac-config: " + c.rcac_config + ": " + e.what());
    }
  }
}

}  // namespace quadcopter
