// Per-tick CSV log of a simulation. Columns (see docs/sim.md):
//   t, q_0..q_{nq-1}, v_0..v_{nv-1}, com_x, com_y, com_z,
//   <site>_x, <site>_y, <site>_z for the 6 roles (left_sole, right_sole, right_hand, left_hand,
//   torso, head), then for each sole (left, right): <sole>_fx, _fy, _fz, _copx, _copy, then the
//   caller's extra columns in the order given at construction.
// Rows are formatted into a large in-memory buffer and written in big chunks.
#pragma once

#include <Eigen/Core>
#include <fstream>
#include <string>
#include <vector>

#include "poise/sim/simulator.hpp"

namespace poise::sim {

class TickLog {
 public:
  // Opens `path` (throws std::runtime_error naming it) and writes the header row.
  TickLog(const std::string& path, const robot::Model& model,
          std::vector<std::string> extra_columns = {});
  ~TickLog();  // flushes
  TickLog(const TickLog&) = delete;
  TickLog& operator=(const TickLog&) = delete;

  // One row at the simulator's current state; extra.size() must equal the extra column count.
  void record(const Simulator& sim, const Eigen::VectorXd& extra = Eigen::VectorXd());
  void flush();

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return rows_; }

 private:
  void append(double value);
  std::string path_;
  std::ofstream out_;
  std::vector<std::string> columns_;
  std::size_t num_extra_ = 0;
  std::size_t rows_ = 0;
  std::string buffer_;  // reserved once; flushed when nearly full
};

}  // namespace poise::sim
