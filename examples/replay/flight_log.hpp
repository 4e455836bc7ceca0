// rcac-replay: a flight log as PX4's ulog2csv (pyulog) writes it, read onto the rate loop's time
// grid (docs/replay.md). The folder holds one CSV per logged topic, <log>_<topic>_<instance>.csv,
// each with the column `timestamp` (µs since boot) first and the topic's fields under their PX4
// names (arrays as name[i]). `quadcopter fly --px4-log DIR` writes the same layout.
//
// The pieces:
//   find_topic()   the file of a topic (instance 0) in the folder, or "" when it is not there;
//   read_topic()   its timestamps and the named fields, whole (a flight log's topics fit in
//                  memory; the CSV format of replay_core.hpp is the streamed one);
//   Hold           the zero-order hold of a topic at a grid time: the last sample at or before it,
//                  and how old that sample is (what a controller sampling the topic would see);
//   FlightGrid     the grid t0 + k T at the rate loop's period T, each point's held values and
//                  whether the vehicle flew there (armed, not landed, thrusting) with every
//                  continuous topic fresh (a sample no older than its gap bound); the flying, fresh
//                  points form segments, split at gaps and at landings.
#pragma once

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "replay_core.hpp"

namespace rcac_replay {

/// The file of `topic` (instance 0) in `dir`: the one name ending in "_<topic>_0.csv"; "" when
/// there is none; several (two logs in one folder) are refused by name.
inline std::string find_topic(const std::string& dir, const std::string& topic) {
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) fail(dir + ": cannot open the folder: " + std::strerror(errno));
  const std::string suffix = "_" + topic + "_0.csv";
  std::vector<std::string> found;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      found.push_back(name);
  }
  ::closedir(d);
  if (found.size() > 1) {
    std::sort(found.begin(), found.end());
    std::string list;
    for (const auto& f : found) list += (list.empty() ? "" : ", ") + f;
    fail(dir + ": several files of topic " + topic + " (" + list +
         "): the folder must hold one log's topics (ulog2csv's output for one .ulg)");
  }
  return found.empty() ? std::string() : dir + "/" + found[0];
}

/// A topic's samples: timestamps (µs, increasing) and the fields asked for, column by column.
struct TopicSeries {
  std::string topic, file;
  std::vector<std::string> names;
  std::vector<std::int64_t> t;
  std::vector<std::vector<double>> columns;  // columns[f][i]: field names[f] at sample i
  /// The median interval between samples, µs (0 with fewer than two samples).
  std::int64_t median_interval() const {
    if (t.size() < 2) return 0;
    std::vector<std::int64_t> d(t.size() - 1);
    for (std::size_t i = 1; i < t.size(); ++i) d[i - 1] = t[i] - t[i - 1];
    std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
    return d[d.size() / 2];
  }
};

/// Reads `fields` of the topic's file (other columns are ignored: a PX4 topic has many). A field
/// missing from the header, a row that cannot be read or a timestamp that goes backwards is
/// refused with file:line (or, with --bad-rows skip, an unreadable row is skipped).
inline TopicSeries read_topic(const std::string& file, const std::string& topic,
                              const std::vector<std::string>& fields, BadRows policy) {
  TopicSeries s;
  s.topic = topic;
  s.file = file;
  s.names = fields;
  s.columns.resize(fields.size());
  LineReader in(file);
  std::string_view line;
  if (!in.next(line)) fail(file + ": empty file (expected ulog2csv's header line)");
  const std::vector<std::string> header = header_fields(line);
  const auto index_of = [&](const std::string& name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      fail(file + ":1: no column '" + name + "' (topic " + topic + "; its columns: " + join(header) + ")");
    return int(it - header.begin());
  };
  const int ts = index_of("timestamp");
  std::vector<int> at;
  for (const auto& f : fields) at.push_back(index_of(f));
  std::vector<std::string_view> parts;
  long skipped = 0;
  while (in.next(line)) {
    if (trim(line).empty()) continue;
    split(line, parts);
    std::string why;
    double v = 0.0;
    if (!in.terminated()) why = "the file ends inside this line (it was cut)";
    else if (parts.size() != header.size())
      why = std::to_string(parts.size()) + " fields, expected " + std::to_string(header.size());
    else if (!parse_number(parts[std::size_t(ts)], v) || !std::isfinite(v) || v < 0 || v > std::floor(v))
      why = "timestamp is not a whole number of microseconds: '" + std::string(trim(parts[std::size_t(ts)])) + "'";
    else if (!s.t.empty() && std::int64_t(v) <= s.t.back())
      why = "timestamp " + std::string(trim(parts[std::size_t(ts)])) + " does not increase (the previous row's is " +
            std::to_string(s.t.back()) + ")";
    std::vector<double> row(fields.size());
    for (std::size_t f = 0; why.empty() && f < fields.size(); ++f)
      if (!parse_number(parts[std::size_t(at[f])], row[f]))
        why = "column " + fields[f] + " is not a number: '" + std::string(trim(parts[std::size_t(at[f])])) + "'";
    if (!why.empty()) {
      const std::string msg = file + ":" + std::to_string(in.line_no()) + ": " + why;
      if (policy == BadRows::refuse) fail(msg + " (--bad-rows skip skips such rows)");
      if (++skipped <= 10) std::cerr << "rcac-replay: skipped " << msg << "\n";
      continue;
    }
    s.t.push_back(std::int64_t(v));
    for (std::size_t f = 0; f < fields.size(); ++f) s.columns[f].push_back(row[f]);
  }
  if (s.t.empty()) fail(file + ": no data rows after the header");
  return s;
}

/// Zero-order hold of a topic on an increasing sequence of times: at(t) moves forward only.
class Hold {
 public:
  explicit Hold(const TopicSeries& s) : s_(&s) {}
  /// False before the topic's first sample; else i() is the last sample at or before t.
  bool at(std::int64_t t) {
    while (next_ < s_->t.size() && s_->t[next_] <= t) ++next_;
    return next_ > 0;
  }
  std::size_t i() const { return next_ - 1; }
  std::int64_t age(std::int64_t t) const { return t - s_->t[i()]; }
  double value(std::size_t field) const { return s_->columns[field][i()]; }

 private:
  const TopicSeries* s_;
  std::size_t next_ = 0;
};

}  // namespace rcac_replay
