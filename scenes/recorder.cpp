#include "scenes/recorder.hpp"

#include <cstdio>

#include "scenes/frame_export.hpp"
#include "scenes/xdmf_writer.hpp"

namespace impulse {

const std::vector<std::string>& diagnostic_columns() {
  static const std::vector<std::string> columns{
      "step",  "t",     "px",    "py",      "pz",      "Lx",      "Ly",
      "Lz",    "com_x", "com_y", "com_z",   "kinetic", "elastic", "gravity",
      "iterations", "residual", "converged", "ms",
      "max_penetration", "mean_penetration", "penetrating_fraction", "contact_impulse"};
  return columns;
}

std::vector<double> diagnostic_row(long step, const Diagnostics& d, const StepStats& s,
                                   const ContactStats& c) {
  return {double(step),          d.t,
          d.linear_momentum.x(), d.linear_momentum.y(), d.linear_momentum.z(),
          d.angular_momentum.x(), d.angular_momentum.y(), d.angular_momentum.z(),
          d.center_of_mass.x(),  d.center_of_mass.y(),  d.center_of_mass.z(),
          d.kinetic,             d.elastic,             d.gravitational,
          double(s.iterations),  s.residual,            s.converged ? 1.0 : 0.0,
          s.total_ms,            c.max_penetration,     c.mean_penetration,
          c.penetrating_fraction, s.contact_impulse};
}

Recorder::Recorder(const std::filesystem::path& directory, const BuiltScene& scene,
                   const std::string& stepper, const nlohmann::json& stepper_options)
    : dir_(directory), scene_(scene), output_(scene.spec.output) {
  std::filesystem::create_directories(dir_);
  TrajectoryMetadata meta;
  meta.scene_json = scene.spec.source.dump();
  meta.scene_file = scene.spec.file.string();
  meta.stepper = stepper;
  meta.stepper_options = stepper_options.dump();
  meta.dt = scene.model.dt();
  trajectory_ = std::make_unique<TrajectoryWriter>(dir_ / "trajectory.h5", scene.model, meta,
                                                   diagnostic_columns());
  csv_ = std::fopen((dir_ / "diagnostics.csv").string().c_str(), "w");
  if (!csv_) throw TrajectoryError((dir_ / "diagnostics.csv").string() + ": cannot write");
  const auto& cols = diagnostic_columns();
  for (size_t c = 0; c < cols.size(); ++c) std::fprintf(csv_, "%s%s", c ? "," : "", cols[c].c_str());
  std::fprintf(csv_, "\n");
  if (output_.obj || output_.ply) {
    surface_ = model_surface(scene.model);
    std::filesystem::create_directories(dir_ / "frames");
  }
}

Recorder::~Recorder() {
  try {
    finish();
  } catch (...) {
  }
}

long Recorder::frames() const { return trajectory_ ? trajectory_->frame_count() : 0; }

void Recorder::record(long step, const State& state, const StepStats& stats) {
  const Diagnostics d = compute_diagnostics(scene_.model, state);
  const ContactStats contact =
      scene_.model.contact() ? scene_.model.contact()->statistics(state.x, state.t) : ContactStats{};
  const std::vector<double> row = diagnostic_row(step, d, stats, contact);
  trajectory_->append_diagnostics(row);
  for (size_t c = 0; c < row.size(); ++c) std::fprintf(csv_, "%s%.17g", c ? "," : "", row[c]);
  std::fprintf(csv_, "\n");
  std::fflush(csv_);
  if (step % output_.every != 0) return;
  trajectory_->append_frame(step, state);
  times_.push_back(state.t);
  char name[64];
  if (output_.obj) {
    std::snprintf(name, sizeof(name), "frame_%06ld.obj", long(times_.size() - 1));
    write_obj(dir_ / "frames" / name, state.x, surface_);
  }
  if (output_.ply) {
    std::snprintf(name, sizeof(name), "frame_%06ld.ply", long(times_.size() - 1));
    write_ply(dir_ / "frames" / name, state.x, surface_);
  }
  if (times_.size() % 50 == 1) write_sidecar();  // keep the sidecar usable during long runs
}

void Recorder::write_sidecar() {
  XdmfTopology topo;
  topo.vertices = scene_.model.vertex_count();
  for (const Body& b : scene_.model.bodies()) {
    topo.tets += b.tets.rows();
    topo.triangles += b.triangles.rows();
  }
  write_xdmf(dir_ / "trajectory.xdmf", "trajectory.h5", topo, times_);
}

void Recorder::finish() {
  if (finished_) return;
  finished_ = true;
  if (trajectory_) trajectory_->close();
  if (csv_) std::fclose(csv_);
  csv_ = nullptr;
  write_sidecar();
}

}  // namespace impulse
