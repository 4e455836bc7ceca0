// quadcopter program: the PX4-style flight log (px4_log.hpp).
#include "px4_log.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

#include "../common/output_file.hpp"

namespace quadcopter {

namespace {
enum TopicIndex { kGyro, kRatesSp, kTorque, kThrust, kStatus, kLand, kRcac, kTopics };
const char* const kHeaders[kTopics] = {
    "timestamp,timestamp_sample,xyz[0],xyz[1],xyz[2]",
    "timestamp,roll,pitch,yaw",
    "timestamp,timestamp_sample,xyz[0],xyz[1],xyz[2]",
    "timestamp,timestamp_sample,xyz[0],xyz[1],xyz[2]",
    "timestamp,arming_state",
    "timestamp,landed",
    ("timestamp,u[0],u[1],u[2],u_applied[0],u_applied[1],u_applied[2],theta[0],theta[1],theta[2],"
     "theta[3],theta[4],theta[5]")};
}  // namespace

const std::vector<std::string>& px4_log_topics() {
  static const std::vector<std::string> names = {
      "vehicle_angular_velocity", "vehicle_rates_setpoint", "vehicle_torque_setpoint",
      "vehicle_thrust_setpoint",  "vehicle_status",         "vehicle_land_detected",
      "rcac_rate_adaptive"};
  return names;
}

struct Px4LogWriter::Topic {
  std::unique_ptr<rcac_examples::OutputFile> file;
  std::string buf;
  void flush() {
    if (std::fwrite(buf.data(), 1, buf.size(), file->get()) != buf.size())
      throw std::runtime_error(file->path() + ": write error");
    buf.clear();
  }
  void number(double v) {
    char tmp[32];
    buf += ',';
    buf.append(tmp, std::to_chars(tmp, tmp + sizeof tmp, v).ptr);
  }
  void begin_row(std::int64_t t) {
    char tmp[24];
    buf.append(tmp, std::to_chars(tmp, tmp + sizeof tmp, t).ptr);
  }
  void end_row() {
    buf += '\n';
    if (buf.size() > (1u << 16)) flush();
  }
};

Px4LogWriter::Px4LogWriter(const std::string& dir) {
  if (!rcac_examples::is_directory(dir) && ::mkdir(dir.c_str(), 0777) != 0)
    throw std::runtime_error(dir + ": cannot create the folder: " + std::strerror(errno));
  const auto& names = px4_log_topics();
  for (int i = 0; i < kTopics; ++i) {
    auto t = std::make_unique<Topic>();
    t->file = std::make_unique<rcac_examples::OutputFile>(dir + "/quadcopter_" + names[std::size_t(i)] + "_0.csv");
    t->buf = kHeaders[i];
    t->buf += '\n';
    topics_.push_back(std::move(t));
  }
}

Px4LogWriter::~Px4LogWriter() = default;  // not closed: the temporary files are removed

void Px4LogWriter::tick(const Px4LogTick& k) {
  const auto vec3 = [&](Topic& t, const std::array<double, 3>& v, bool sample) {
    t.begin_row(k.timestamp_us);
    if (sample) t.number(double(k.timestamp_us));
    for (double x : v) t.number(x);
    t.end_row();
  };
  vec3(*topics_[kGyro], k.gyro, true);
  vec3(*topics_[kRatesSp], k.rates_sp, false);
  vec3(*topics_[kTorque], k.torque_sp, true);
  vec3(*topics_[kThrust], {0.0, 0.0, k.thrust_z}, true);
  if (ticks_ == 0) {
    Topic& s = *topics_[kStatus];
    s.begin_row(k.timestamp_us);
    s.number(2.0);  // ARMING_STATE_ARMED
    s.end_row();
  }
  if (!have_landed_ || k.landed != last_landed_) {
    Topic& l = *topics_[kLand];
    l.begin_row(k.timestamp_us);
    l.number(k.landed ? 1.0 : 0.0);
    l.end_row();
    have_landed_ = true;
    last_landed_ = k.landed;
  }
  Topic& r = *topics_[kRcac];
  r.begin_row(k.timestamp_us);
  for (double x : k.u) r.number(x);
  for (double x : k.u_applied) r.number(x);
  for (double x : k.theta) r.number(x);
  r.end_row();
  ++ticks_;
}

void Px4LogWriter::close() {
  for (auto& t : topics_) {
    t->flush();
    t->file->commit();
  }
  topics_.clear();
}

}  // namespace quadcopter
