// quadcopter program: the RCAC hyperparameter file (`--rcac-config FILE`, `--write-rcac-config
// FILE`, `--write-px4-params FILE`; docs/tuning.md "The hyperparameter file").
//
// Every hyperparameter of the twelve augmentations (four loops x three axes) of the adaptive
// autopilot, as one JSON document:
//
//   {"format": "rcac-hyperparameters", "version": 1,
//    "position": {"x": AXIS, "y": AXIS, "z": AXIS}, "velocity": {"x", "y", "z"},
//    "attitude": {"roll": AXIS, "pitch": AXIS, "yaw": AXIS}, "rate": {"roll", "pitch", "yaw"}}
//   AXIS = {"enabled": bool,
//           "updater": {"p0": number (P0 = p0 I) | lθ x lθ array, "theta0": [lθ], "rz", "ru",
//                       "lambda", "filter": [n_f], "warmup": integer},
//           "regressor": {"dt": "loop" (the loop's own period) | seconds, "integrator_limit"},
//           "deadzone": {"kind": "none"|"n1"|"n2"|"n3", "in_cost": bool, "in_regressor": bool,
//                        "n1": {"s"}, "n2": {"s1", "a"}, "n3": {"s1", "s2"}},
//           "normalization": {"kind": "none"|"rational"|"arctangent"|"algebraic"|"tanh"|"erf",
//                             "mu", "nu"},
//           "protection": {"sigma_mod": {"on", "sigma"}, "e_mod": {"on", "sigma"},
//                          "projection": {"on", "lower": [lθ], "upper": [lθ]},
//                          "covariance_bound": {"on", "max", "min",
//                                               "measure": "trace"|"max_diagonal",
//                                               "action": "rescale"|"reset"}}}
//   (null for an infinite bound: projection.lower/upper entries, covariance_bound.max)
//
// Every key is required and no other key is allowed, so a file says everything it flies. The keys,
// their types and bounds come from the library's description of AdaptiveParams
// (rcac/autopilot/params_schema.hpp): the reader and the writer walk it, enumerations go through
// the library's name tables (the deadzone kinds n1, n2, n3 are the aliases of hard, cubic,
// smooth, which are read too), and `quadcopter schema` prints it (rcac_config_schema_text). Values
// are checked against each field's bounds (rcac::schema::validate), then by the library's own
// configure() (in double and in float, each protection's and deadzone's whether switched on or
// not, the two precisions the program flies), and every error names its place:
// "rate.pitch.updater.p0: must be > 0".
//
// This header is light (no Eigen, no JSON): main.cpp holds the parsed file through a pointer.
// The parsed form and its conversion to the library's parameters are in rcac_config_impl.hpp.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

namespace quadcopter {

struct RcacHyperparameters;  // rcac_config_impl.hpp

/// A rejected hyperparameter file. `path` is the place in the document ("rate.pitch.updater.p0",
/// "" for the document itself); what() is "path: message".
struct RcacConfigError : std::runtime_error {
  RcacConfigError(std::string where, const std::string& message)
      : std::runtime_error(where.empty() ? message : where + ": " + message),
        path(std::move(where)) {}
  std::string path;
};

/// The library's defaults (default_adaptive_params, every regressor dt "loop"): G_omega's deadzone
/// widths are the width rule's (rcac::vehicle::rate_deadzone_widths()).
std::shared_ptr<const RcacHyperparameters> default_rcac_config();
/// `h` with G_omega's deadzone widths set to the paper's (the library's Deadzone defaults: N1 s
/// 0.02, N2 s1 0.02 a 1000, N3 s1 0.02 s2 0.05 rad/s), each axis keeping its kind
/// (`--write-rcac-config FILE --dz-width paper`).
std::shared_ptr<const RcacHyperparameters> with_paper_widths(const RcacHyperparameters& h);
/// Parses and validates a document; throws RcacConfigError.
std::shared_ptr<const RcacHyperparameters> parse_rcac_config(const std::string& text);
/// Reads and validates FILE; throws RcacConfigError (a file that cannot be read: path "").
std::shared_ptr<const RcacHyperparameters> read_rcac_config(const std::string& file);
/// The canonical text of a document (fixed key order, shortest round-trip numbers, trailing
/// newline): writing what was read gives the same bytes.
std::string rcac_config_text(const RcacHyperparameters& h);
/// The PX4 parameter file (QGroundControl .params format) of the MPC_RCAC_* parameters
/// (docs/tuning.md "PX4 parameters"). Throws RcacConfigError naming the field when the document
/// holds something the PX4 set cannot express (per-axis values, a deadzone off the pitch rate
/// axis, a non-scalar P0, a fixed regressor dt).
std::string px4_params_text(const RcacHyperparameters& h);
/// The schema of the document as JSON: every field's path, type, unit, bounds, documentation and
/// default, from the library's description of the parameters (`quadcopter schema`; scripts/tune.py
/// reads its search space's paths and bounds from it).
std::string rcac_config_schema_text();
/// Writes `text` to FILE ("-": stdout); throws std::runtime_error.
void write_text_file(const std::string& file, const std::string& text);

}  // namespace quadcopter
