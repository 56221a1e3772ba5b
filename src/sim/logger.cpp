#include "poise/sim/logger.hpp"

#include <charconv>
#include <stdexcept>

namespace poise::sim {

namespace {
constexpr std::size_t kBufferBytes = 1 << 20;  // rows are written in ~1 MB chunks
}

TickLog::TickLog(const std::string& path, const robot::Model& model,
                 std::vector<std::string> extra_columns)
    : path_(path), out_(path, std::ios::out | std::ios::trunc), num_extra_(extra_columns.size()) {
  if (!out_)
    throw std::runtime_error("tick log: cannot open '" + path + "' for writing");
  columns_.push_back("t");
  for (int i = 0; i < model.nq(); ++i)
    columns_.push_back("q_" + std::to_string(i));
  for (int i = 0; i < model.nv(); ++i)
    columns_.push_back("v_" + std::to_string(i));
  for (const char* axis : {"x", "y", "z"})
    columns_.push_back(std::string("com_") + axis);
  for (robot::Site site : robot::kAllSites) {
    for (const char* axis : {"x", "y", "z"}) {
      columns_.push_back(std::string(robot::site_role_name(site)) + "_" + axis);
    }
  }
  for (const char* sole : {"left", "right"}) {
    for (const char* field : {"fx", "fy", "fz", "copx", "copy"}) {
      columns_.push_back(std::string(sole) + "_" + field);
    }
  }
  for (std::string& name : extra_columns) {
    if (name.empty() || name.find_first_of(",\n\"") != std::string::npos) {
      throw std::invalid_argument("tick log '" + path +
                                  "': extra column names must be non-empty, without commas, "
                                  "quotes or newlines; got '" +
                                  name + "'");
    }
    columns_.push_back(std::move(name));
  }
  buffer_.reserve(kBufferBytes + 64 * 1024);
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i > 0)
      buffer_ += ',';
    buffer_ += columns_[i];
  }
  buffer_ += '\n';
}

TickLog::~TickLog() {
  try {
    flush();
  } catch (...) {
    // destructor: nothing sensible left to do
  }
}

void TickLog::append(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof(text), value);  // shortest round-trip
  buffer_.append(text, result.ptr);
  buffer_ += ',';
}

void TickLog::record(const Simulator& sim, const Eigen::VectorXd& extra) {
  if (static_cast<std::size_t>(extra.size()) != num_extra_) {
    throw std::invalid_argument("tick log '" + path_ + "': expected " + std::to_string(num_extra_) +
                                " extra values, got " + std::to_string(extra.size()));
  }
  append(sim.time());
  for (double x : sim.q())
    append(x);
  for (double x : sim.v())
    append(x);
  const Eigen::Vector3d c = sim.com();
  for (int k = 0; k < 3; ++k)
    append(c[k]);
  for (robot::Site site : robot::kAllSites) {
    const Eigen::Vector3d p = sim.site_position(site);
    for (int k = 0; k < 3; ++k)
      append(p[k]);
  }
  for (robot::Site sole : {robot::Site::kLeftSole, robot::Site::kRightSole}) {
    const SoleContact& s = sim.sole_contact(sole);
    for (int k = 0; k < 3; ++k)
      append(s.force_world[k]);
    append(s.cop_world.x());
    append(s.cop_world.y());
  }
  for (double x : extra)
    append(x);
  buffer_.back() = '\n';  // replace the trailing comma
  ++rows_;
  if (buffer_.size() >= kBufferBytes)
    flush();
}

void TickLog::flush() {
  if (buffer_.empty())
    return;
  out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  out_.flush();
  buffer_.clear();  // keeps the capacity
  if (!out_)
    throw std::runtime_error("tick log: write to '" + path_ + "' failed");
}

}  // namespace poise::sim
