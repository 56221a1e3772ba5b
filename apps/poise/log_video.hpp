// Video and PNG frames of a finished run, replayed from its log.csv (docs/experiment.md): the
// logged q of each tick is put into a private mjData and drawn with the overlay the log holds
// (held soles, the next two planned steps, CoP, capture point, hand target). Replaying after the
// run keeps rendering out of the control loop, so the run's timings are not disturbed.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/render/video.hpp"
#include "poise/robot/model.hpp"

namespace poise::app {

class LogColumns {
 public:
  LogColumns(const std::string& header, const std::filesystem::path& file) : file_(file) {
    std::stringstream stream(header);
    std::string name;
    for (int i = 0; std::getline(stream, name, ','); ++i)
      index_[name] = i;
  }
  int required(const std::string& name) const {
    const auto it = index_.find(name);
    if (it == index_.end()) {
      throw std::runtime_error(file_.string() + ": header: expected a column '" + name + "'");
    }
    return it->second;
  }
  int optional(const std::string& name) const {
    const auto it = index_.find(name);
    return it == index_.end() ? -1 : it->second;
  }

 private:
  std::filesystem::path file_;
  std::map<std::string, int> index_;
};

inline render::Rect sole_rect(const mjData* d, int site_id, const Eigen::Vector2d& half_size,
                              const render::Rgba& color) {
  const double* R = d->site_xmat + 9 * site_id;  // row-major: R[3] = y of the site's x axis
  return render::Rect{
      Eigen::Vector3d(d->site_xpos[3 * site_id], d->site_xpos[3 * site_id + 1], 0.0),
      std::atan2(R[3], R[0]), half_size, color};
}

// Steps through a run's log.csv row by row: the logged q in a private mjData (kinematics
// only) and the overlay the row holds.
class LogReplay {
 public:
  // Throws std::runtime_error naming the file when it cannot be read or lacks t / q_i columns.
  LogReplay(const std::filesystem::path& log_csv, const robot::Model& model)
      : file_(log_csv), in_(log_csv), model_(model), d_(mj_makeData(model.mj()), mj_deleteData) {
    if (!in_)
      throw std::runtime_error("cannot read '" + log_csv.string() + "'");
    std::string header;
    if (!std::getline(in_, header))
      throw std::runtime_error(log_csv.string() + ": empty log");
    const LogColumns columns(header, log_csv);
    t_col_ = columns.required("t");
    for (int i = 0; i < model.nq(); ++i)
      q_cols_.push_back(columns.required("q_" + std::to_string(i)));
    held_cols_ = {columns.optional("left_held"), columns.optional("right_held")};
    target_cols_ = {columns.optional("target_x"), columns.optional("target_y"),
                    columns.optional("target_z")};
    step_cols_ = {columns.optional("step0_x"), columns.optional("step0_y"),
                  columns.optional("step1_x"), columns.optional("step1_y")};
    cop_cols_ = {columns.optional("cop_x"), columns.optional("cop_y")};
    capture_cols_ = {columns.optional("capture_x"), columns.optional("capture_y")};
    solve_col_ = columns.optional("solve_ms");
    iterations_col_ = columns.optional("iterations");
    sole_sites_ = {model.site_id(robot::Site::kLeftSole), model.site_id(robot::Site::kRightSole)};
  }

  // Reads the next row; false at the end of the file.
  bool next() {
    std::string line;
    if (!std::getline(in_, line))
      return false;
    ++row_number_;
    parse(line);
    const mjModel* m = model_.mj();
    for (int i = 0; i < m->nq; ++i)
      d_->qpos[i] = value(q_cols_[static_cast<std::size_t>(i)]);
    d_->time = value(t_col_);
    mj_fwdPosition(m, d_.get());
    build_overlay();
    return true;
  }

  const mjData* data() const { return d_.get(); }
  double time() const { return d_->time; }
  const render::Overlay& overlay() const { return overlay_; }

 private:
  static constexpr double kSupportMargin = 0.015;  // m, support drawn larger than the sole

  void parse(const std::string& line) {
    row_.clear();
    const char* p = line.c_str();
    while (*p != '\0') {
      char* end = nullptr;
      row_.push_back(std::strtod(p, &end));  // "nan" parses as NaN
      if (end == p) {
        throw std::runtime_error(file_.string() + ":" + std::to_string(row_number_) +
                                 ": not a number");
      }
      p = *end == ',' ? end + 1 : end;
    }
    if (static_cast<int>(row_.size()) <= q_cols_.back()) {
      throw std::runtime_error(file_.string() + ":" + std::to_string(row_number_) +
                               ": row too short");
    }
  }

  double value(int col) const {
    return col >= 0 && col < static_cast<int>(row_.size()) ? row_[static_cast<std::size_t>(col)]
                                                           : NAN;
  }

  void build_overlay() {
    const Eigen::Vector2d sole_half = model_.sole_half_size();
    const Eigen::Vector2d support_half = sole_half.array() + kSupportMargin;
    overlay_ = {};
    for (std::size_t foot = 0; foot < 2; ++foot) {
      if (value(held_cols_[foot]) > 0.5) {
        overlay_.footsteps.push_back(
            sole_rect(d_.get(), sole_sites_[foot], support_half, render::palette::kCurrentSupport));
      }
    }
    for (std::size_t k = 0; k < 2; ++k) {
      const double x = value(step_cols_[2 * k]);
      const double y = value(step_cols_[2 * k + 1]);
      if (std::isfinite(x) && std::isfinite(y)) {
        overlay_.footsteps.push_back(render::Rect{Eigen::Vector3d(x, y, 0.0), 0.0, sole_half,
                                                  render::palette::kPlannedFootstep});
      }
    }
    if (std::isfinite(value(cop_cols_[0]))) {
      overlay_.cop_points.emplace_back(value(cop_cols_[0]), value(cop_cols_[1]), 0.0);
    }
    if (std::isfinite(value(capture_cols_[0]))) {
      overlay_.capture_point =
          Eigen::Vector3d(value(capture_cols_[0]), value(capture_cols_[1]), 0.0);
    }
    if (std::isfinite(value(target_cols_[0]))) {
      overlay_.hand_target =
          Eigen::Vector3d(value(target_cols_[0]), value(target_cols_[1]), value(target_cols_[2]));
    }
    const double iterations = value(iterations_col_);
    char status[128];
    std::snprintf(status, sizeof status, "t = %.2f s   solve %.2f ms   %d it", d_->time,
                  value(solve_col_), std::isfinite(iterations) ? static_cast<int>(iterations) : 0);
    overlay_.status_line = status;
  }

  std::filesystem::path file_;
  std::ifstream in_;
  const robot::Model& model_;
  std::unique_ptr<mjData, void (*)(mjData*)> d_;
  int t_col_ = -1, solve_col_ = -1, iterations_col_ = -1;
  std::vector<int> q_cols_;
  std::array<int, 2> held_cols_{}, cop_cols_{}, capture_cols_{}, sole_sites_{};
  std::array<int, 3> target_cols_{};
  std::array<int, 4> step_cols_{};
  std::vector<double> row_;
  long row_number_ = 1;
  render::Overlay overlay_;
};

// Renders log_csv (written by `poise run` for `model`) into options.video_path / frames_dir.
// Returns the number of video frames.
inline int record_from_log(const std::filesystem::path& log_csv, const robot::Model& model,
                           const render::VideoOptions& options) {
  LogReplay replay(log_csv, model);
  render::RunRecorder recorder(model.mj(), options);
  while (replay.next())
    recorder.frame(replay.data(), replay.overlay(), replay.time());
  recorder.finish();
  return recorder.frames_emitted();
}

// One PNG of the first logged tick at or after t_s (the camera follows the robot from the start,
// as in the video). Throws std::runtime_error if the log ends before t_s.
inline void render_log_frame(const std::filesystem::path& log_csv, const robot::Model& model,
                             double t_s, const std::filesystem::path& png,
                             const render::VideoOptions& options) {
  LogReplay replay(log_csv, model);
  render::FollowCamera follow(model.mj(), options.track_body, options.camera);
  while (replay.next()) {
    follow.update(replay.data(), replay.time());
    if (replay.time() + 1e-9 >= t_s) {
      render::OffscreenRenderer renderer(model.mj(), options.width, options.height, options.scene);
      renderer.render(replay.data(), replay.overlay(), follow.camera());
      renderer.write_png(png);
      return;
    }
  }
  throw std::runtime_error(log_csv.string() + ": the log ends before t = " + std::to_string(t_s) +
                           " s");
}

}  // namespace poise::app
