// `quadcopter experiment --shard I/N` and `quadcopter experiment-merge DIR... --out DIR`: the
// experiment's run list flown in N disjoint parts (on N machines or at N times) and combined into
// the summary.json / summary.md one unsharded run writes (docs/tuning.md "Sweeps").
//
// Every experiment run writes OUT/runs.json: its arguments (without --out, --threads, --shard,
// --merge), its shard, the size of the whole run list, and every run's results as exact doubles
// (shortest round-trip form), so that the merge recomputes the aggregates from the same numbers.
// A result field that summary_json()/summary_md() reads must be written and read here too
// (tests/shard/test_shard.sh compares the merged summaries with an unsharded run's).
// Run k of the list belongs to shard (k mod N) + 1, so shards are disjoint and cover the list.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "experiment.hpp"

namespace quadcopter::experiment {

namespace {
using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

bool is_private_flag(const std::string& a) {
  return a == "--out" || a == "--threads" || a == "--shard" || a == "--merge";
}

double number_or_nan(const Json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
}  // namespace

bool parse_shard(const std::string& s, int& index, int& count) {
  const auto slash = s.find('/');
  if (slash == std::string::npos) return false;
  try {
    std::size_t a = 0, b = 0;
    const std::string is = s.substr(0, slash), ns = s.substr(slash + 1);
    const int i = std::stoi(is, &a), n = std::stoi(ns, &b);
    if (a != is.size() || b != ns.size() || n < 1 || i < 1 || i > n) return false;
    index = i;
    count = n;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::vector<std::string> shard_key(const std::vector<std::string>& args) {
  std::vector<std::string> key;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (is_private_flag(a)) {
      ++i;  // and its value
      continue;
    }
    const auto eq = a.find('=');
    if (eq != std::string::npos && is_private_flag(a.substr(0, eq))) continue;  // --out=DIR
    key.push_back(a);
  }
  return key;
}

std::string runs_json(const std::vector<RunRecord>& runs, std::size_t total, const ExperimentOptions& o,
                      const std::vector<std::string>& key) {
  Json doc;
  doc["format"] = "rcac-experiment-runs";
  doc["arguments"] = key;
  doc["shard"] = Json::array({o.shard, o.shards});
  doc["total_runs"] = total;
  Json list = Json::array();
  for (const auto& r : runs) {
    const auto& f = r.result;
    Json j;
    j["index"] = r.index;
    j["config"] = r.config;
    j["alpha"] = r.alpha;
    j["seed"] = r.seed;
    j["J_r"] = f.J_r;
    j["J_omega"] = f.J_omega;
    j["hf_moment_ratio"] = f.hf_moment_ratio;
    j["oscillation"] = Json{{"detected", f.oscillation.detected},
                            {"frequency_hz", f.oscillation.frequency_hz},
                            {"onset_s", f.oscillation.onset_s},
                            {"peak_to_floor", f.oscillation.peak_to_floor}};
    j["pitch_gain_drift"] = f.pitch_gain_drift;
    j["pitch_gain_growth"] = f.pitch_gain_growth;
    j["pitch_theta_final"] = Json::array({f.pitch_theta_final[0], f.pitch_theta_final[1]});
    j["duration"] = f.duration_s;
    j["unplanned_touchdowns"] = f.unplanned_touchdowns;
    j["finite"] = f.finite;
    j["pitch_deadzone_width"] = f.pitch_deadzone_width;  // -1: a fixed width
    list.push_back(j);
  }
  doc["runs"] = list;
  return doc.dump(1) + "\n";
}

namespace {
Json read_runs(const std::string& dir) {
  const std::string path = dir + "/runs.json";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read (not an experiment results folder?)");
  try {
    Json doc = Json::parse(in);
    if (doc.value("format", "") != "rcac-experiment-runs") throw std::runtime_error("not a runs file");
    return doc;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}
}  // namespace

std::vector<RunRecord> load_shards(const std::vector<std::string>& dirs, const std::vector<std::string>& key,
                                   std::vector<RunRecord> list, const std::string& out) {
  std::vector<int> seen_shard;
  std::vector<bool> have(list.size(), false);
  int count = 0;
  for (const auto& dir : dirs) {
    const Json doc = read_runs(dir);
    if (doc["arguments"].get<std::vector<std::string>>() != key)
      throw std::runtime_error(dir + ": flown with other arguments (" + doc["arguments"].dump() + ")");
    const int i = doc["shard"][0].get<int>(), n = doc["shard"][1].get<int>();
    if (count == 0) count = n;
    if (n != count) throw std::runtime_error(dir + ": shard " + std::to_string(i) + "/" + std::to_string(n) +
                                             " of another split than " + std::to_string(count));
    for (int s : seen_shard)
      if (s == i) throw std::runtime_error(dir + ": shard " + std::to_string(i) + " given twice");
    seen_shard.push_back(i);
    if (doc["total_runs"].get<std::size_t>() != list.size())
      throw std::runtime_error(dir + ": a run list of another size");
    for (const auto& j : doc["runs"]) {
      const auto k = j["index"].get<std::size_t>();
      RunRecord& r = list.at(k);
      if (have[k]) throw std::runtime_error(dir + ": run " + std::to_string(k) + " twice");
      if (j["config"].get<int>() != r.config || j["seed"].get<std::uint64_t>() != r.seed ||
          !(number_or_nan(j["alpha"]) <= r.alpha && number_or_nan(j["alpha"]) >= r.alpha))
        throw std::runtime_error(dir + ": run " + std::to_string(k) + " is not the run list's");
      have[k] = true;
      auto& f = r.result;
      f.J_r = number_or_nan(j["J_r"]);
      f.J_omega = number_or_nan(j["J_omega"]);
      f.hf_moment_ratio = number_or_nan(j["hf_moment_ratio"]);
      const Json& osc = j["oscillation"];
      f.oscillation.detected = osc["detected"].get<bool>();
      f.oscillation.frequency_hz = number_or_nan(osc["frequency_hz"]);
      f.oscillation.onset_s = number_or_nan(osc["onset_s"]);
      f.oscillation.peak_to_floor = number_or_nan(osc["peak_to_floor"]);
      f.pitch_gain_drift = number_or_nan(j["pitch_gain_drift"]);
      f.pitch_gain_growth = number_or_nan(j["pitch_gain_growth"]);
      f.pitch_theta_final = {number_or_nan(j["pitch_theta_final"][0]), number_or_nan(j["pitch_theta_final"][1])};
      f.duration_s = number_or_nan(j["duration"]);
      f.unplanned_touchdowns = j.value("unplanned_touchdowns", 0L);
      f.finite = j["finite"].get<bool>();
      f.pitch_deadzone_width = j.value("pitch_deadzone_width", -1.0);
      // The run's log and spectrum, as an unsharded run leaves them in its folder.
      if (!out.empty())
        for (const char* ext : {".csv", ".spectrum.csv"}) {
          const fs::path from = fs::path(dir) / (run_name(r.config, r.alpha, r.seed) + ext);
          std::error_code ec;
          if (fs::exists(from)) fs::copy_file(from, fs::path(out) / from.filename(),
                                              fs::copy_options::overwrite_existing, ec);
          if (ec) throw std::runtime_error(from.string() + ": " + ec.message());
        }
    }
  }
  for (std::size_t k = 0; k < have.size(); ++k)
    if (!have[k])
      throw std::runtime_error("run " + std::to_string(k) + " (" + run_name(list[k].config, list[k].alpha, list[k].seed) +
                               ") is in no shard given: " + std::to_string(seen_shard.size()) + " of " +
                               std::to_string(count) + " shards");
  return list;
}

std::vector<std::string> shard_arguments(const std::string& dir) {
  return read_runs(dir)["arguments"].get<std::vector<std::string>>();
}

}  // namespace quadcopter::experiment
