#include "scenes/recorder.hpp"

#include <cerrno>
#include <cstdio>

#include "io/frame_export.hpp"
#include "io/output_error.hpp"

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

namespace {
XdmfTopology topology_of(const Model& model) {
  XdmfTopology topo;
  topo.vertices = model.vertex_count();
  for (const Body& b : model.bodies()) {
    topo.tets += b.tets.rows();
    topo.triangles += b.triangles.rows();
  }
  return topo;
}

std::string csv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (size_t c = 0; c < cells.size(); ++c) line += (c ? "," : "") + cells[c];
  return line + "\n";
}
}  // namespace

Recorder::Recorder(const std::filesystem::path& directory, const BuiltScene& scene,
                   const std::string& stepper, const nlohmann::json& stepper_options)
    : dir_(directory), scene_(scene), output_(scene.spec.output) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw OutputError(dir_, "creating the output directory", ec.message());
  TrajectoryMetadata meta;
  meta.scene_json = scene.spec.source.dump();
  meta.scene_file = scene.spec.file.string();
  meta.stepper = stepper;
  meta.stepper_options = stepper_options.dump();
  meta.dt = scene.model.dt();
  trajectory_ = std::make_unique<TrajectoryWriter>(trajectory_path(), scene.model, meta, diagnostic_columns());
  sidecar_ = std::make_unique<XdmfSidecar>(dir_ / "trajectory.xdmf", "trajectory.h5", topology_of(scene.model));
  const std::filesystem::path csv = dir_ / "diagnostics.csv";
  csv_ = std::fopen(csv.c_str(), "w");
  if (!csv_) throw OutputError(csv, "creating the diagnostics", system_reason(errno));
  write_all_and_flush(csv_, csv_line(diagnostic_columns()), csv, "writing the column names");
  if (output_.obj || output_.ply) {
    surface_ = model_surface(scene.model);
    std::filesystem::create_directories(dir_ / "frames", ec);
    if (ec) throw OutputError(dir_ / "frames", "creating the surface-frame directory", ec.message());
  }
}

Recorder::~Recorder() {
  try {
    finish();
  } catch (...) {
  }
}

long Recorder::frames() const { return trajectory_ ? trajectory_->frame_count() : 0; }

double Recorder::last_frame_time() const {
  return sidecar_ && !sidecar_->times().empty() ? sidecar_->times().back() : 0.0;
}

bool Recorder::trajectory_needs_recovery() const { return trajectory_ && trajectory_->faulted(); }

void Recorder::record(long step, const State& state, const StepStats& stats) {
  if (faulted_) throw OutputError(dir_, "recording step " + std::to_string(step), "an earlier write failed");
  const Diagnostics d = compute_diagnostics(scene_.model, state);
  const ContactStats contact =
      scene_.model.contact() ? scene_.model.contact()->statistics(state.x, state.t) : ContactStats{};
  const std::vector<double> row = diagnostic_row(step, d, stats, contact);
  try {
    trajectory_->append_diagnostics(row);  // committed with the next frame's flush
    if (step % output_.every == 0) {
      trajectory_->append_frame(step, state);
      sidecar_->append(state.t);
      write_surfaces(state);
    }
    write_csv_row(row);
  } catch (const OutputError&) {
    faulted_ = true;
    throw;
  }
}

void Recorder::write_csv_row(const std::vector<double>& row) {
  std::vector<std::string> cells;
  char buf[32];
  for (double v : row) {
    std::snprintf(buf, sizeof(buf), "%.17g", v);
    cells.emplace_back(buf);
  }
  write_all_and_flush(csv_, csv_line(cells), dir_ / "diagnostics.csv",
                      "writing the diagnostics of step " + std::to_string(long(row[0])));
  last_csv_step_ = long(row[0]);
}

void Recorder::write_surfaces(const State& state) {
  if (!output_.obj && !output_.ply) return;
  char name[64];
  const long frame = long(sidecar_->times().size() - 1);
  if (output_.obj) {
    std::snprintf(name, sizeof(name), "frame_%06ld.obj", frame);
    write_obj(dir_ / "frames" / name, state.x, surface_);
  }
  if (output_.ply) {
    std::snprintf(name, sizeof(name), "frame_%06ld.ply", frame);
    write_ply(dir_ / "frames" / name, state.x, surface_);
  }
}

void Recorder::finish() {
  if (finished_) return;
  finished_ = true;
  std::unique_ptr<OutputError> failure;
  try {
    if (trajectory_) trajectory_->close();
  } catch (const OutputError& e) {
    failure = std::make_unique<OutputError>(e);
  }
  if (csv_ && std::fclose(csv_) != 0 && !failure)
    failure = std::make_unique<OutputError>(dir_ / "diagnostics.csv", "closing", system_reason(errno));
  csv_ = nullptr;
  if (sidecar_ && !faulted_ && !failure) sidecar_->finish();  // else: the appended sidecar is exact
  if (failure) throw *failure;
}

}  // namespace impulse
