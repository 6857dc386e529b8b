// `impulse info FILE`: summarize a trajectory file.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "io/dataset_file.hpp"
#include "io/trajectory_file.hpp"
#include "io/trajectory_recovery.hpp"

namespace impulse::app {

void add_info_command(CLI::App& app, std::string* file) {
  CLI::App* i = app.add_subcommand("info", "Summarize a trajectory or dataset file");
  i->add_option("file", *file, "trajectory.h5")->required();
}

namespace {

int dataset_info(const std::string& file) {
  Dataset d;
  try {
    d = read_dataset(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "impulse info: %s\n", e.what());
    return kInvalidInput;
  }
  long frames = 0, vmin = std::numeric_limits<long>::max(), vmax = 0;
  double emin = 1e300, emax = 0;
  for (const auto& t : d.trajectories) {
    frames += long(t.times.size());
    vmin = std::min<long>(vmin, t.rest.rows());
    vmax = std::max<long>(vmax, t.rest.rows());
    emin = std::min(emin, t.youngs_modulus);
    emax = std::max(emax, t.youngs_modulus);
  }
  std::printf("%s: impulse dataset (%s), generator %s, seed %lu, shard %s\n", file.c_str(), d.header.kind.c_str(),
              d.header.generator.c_str(), d.header.seed, d.header.shard.c_str());
  std::printf("trajectories %zu of %d in the config, %ld frames, %ld to %ld vertices, E %g to %g Pa\n",
              d.trajectories.size(), d.header.total, frames, vmin, vmax, emin, emax);
  return kOk;
}

}  // namespace

int info_command(const std::string& file) {
  if (is_dataset_file(file)) return dataset_info(file);
  Trajectory t;
  try {
    t = read_trajectory(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "impulse info: %s\n", e.what());
    return kInvalidInput;
  }
  std::printf("%s: impulse trajectory (format version %s)\n", file.c_str(),
              t.attributes["format_version"].c_str());
  std::printf("scene      %s\n", t.attributes["scene_file"].c_str());
  std::printf("stepper    %s %s\n", t.attributes["stepper"].c_str(),
              t.attributes["stepper_options"].c_str());
  std::printf("dt         %s s\n", t.attributes["dt"].c_str());
  std::printf("vertices   %ld, tets %ld, triangles %ld\n", long(t.rest_positions.rows()),
              long(t.tets.rows()), long(t.triangles.rows()));
  for (const auto& b : nlohmann::json::parse(t.bodies_json))
    std::printf("  body '%s': %s, %d vertices\n", b["name"].get<std::string>().c_str(),
                b["kind"].get<std::string>().c_str(), b["vertex_count"].get<int>());
  std::printf("frames     %zu", t.times.size());
  if (!t.times.empty()) std::printf(" (t = %g .. %g s)", t.times.front(), t.times.back());
  std::printf("\nsteps      %zu diagnostics rows\n",
              t.diagnostics.empty() ? size_t(0) : t.diagnostics.begin()->second.size());
  bool finite = true;
  for (const auto& x : t.positions) finite = finite && x.allFinite();
  std::printf("finite     %s\n", finite ? "yes" : "NO");
  const TrajectoryOpenState open = trajectory_open_state(file);
  if (open == TrajectoryOpenState::BeingWritten)
    std::printf("state      being written by a running process (the frames above are those flushed so far)\n");
  if (open == TrajectoryOpenState::LeftOpen)
    std::printf("state      left open by a run that did not finish (killed, crashed or an output fault): impulse "
                "reads every frame above, other HDF5 readers (h5py, h5dump, ParaView) refuse the file until "
                "`impulse recover %s`\n", file.c_str());
  return kOk;
}

}  // namespace impulse::app
