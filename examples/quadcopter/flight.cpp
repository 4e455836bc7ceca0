// quadcopter program: the flight's instantiations (the only translation unit with the autopilot
// templates), the controller dispatch and the CSV writer.
#include "flight.hpp"

#include <charconv>
#include <system_error>

#include "flight_impl.hpp"

namespace quadcopter {

using FixedDouble = rcac::vehicle::Autopilot<double>;
using FixedFloat = rcac::vehicle::Autopilot<float>;

template FlightSummary fly<FixedDouble>(const FlightOptions&, RowSink*,
                                        void (*)(FixedDouble&, const FlightOptions&));
template FlightSummary fly<FixedFloat>(const FlightOptions&, RowSink*,
                                       void (*)(FixedFloat&, const FlightOptions&));

FlightSummary fly(const FlightOptions& options, RowSink* sink) {
  if (options.controller == "fixed") {
    return options.single_precision ? fly<FixedFloat>(options, sink)
                                    : fly<FixedDouble>(options, sink);
  }
  throw FlightError("controller", "unknown controller '" + options.controller + "' (fixed)");
}

std::vector<std::string> log_columns() {
  std::vector<std::string> names;
  detail::visit_row(rcac::vehicle::SimulationRecord<double>{}, 1.0,
                    [&](const char* name, double) { names.emplace_back(name); });
  return names;
}

CsvWriter::CsvWriter(const std::string& path) : f_(std::fopen(path.c_str(), "wb")) {
  if (f_ == nullptr) throw std::runtime_error("cannot write " + path);
  buffer_.reserve(1 << 16);
}

CsvWriter::~CsvWriter() {
  if (f_ != nullptr) std::fclose(f_);
}

void CsvWriter::begin(const std::vector<std::string>& columns) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) buffer_ += ',';
    buffer_ += columns[i];
  }
  buffer_ += '\n';
}

void CsvWriter::row(const std::vector<double>& values) {
  char tmp[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) buffer_ += ',';
    // Shortest representation that reads back to the same double ("nan", "inf" as such).
    const std::to_chars_result r = std::to_chars(tmp, tmp + sizeof tmp, values[i]);
    buffer_.append(tmp, r.ptr);
  }
  buffer_ += '\n';
  if (buffer_.size() > (1u << 16) - 4096) {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), f_) != buffer_.size())
      throw std::runtime_error("write error");
    buffer_.clear();
  }
}

void CsvWriter::close() {
  if (f_ == nullptr) return;
  const bool ok = std::fwrite(buffer_.data(), 1, buffer_.size(), f_) == buffer_.size();
  buffer_.clear();
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) throw std::runtime_error("write error");
}

}  // namespace quadcopter
