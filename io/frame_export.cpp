#include "io/frame_export.hpp"

#include "io/output_error.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <stdexcept>

namespace impulse {

TriList model_surface(const Model& model) {
  std::vector<TriList> parts;
  long total = 0;
  for (const Body& b : model.bodies()) {
    parts.push_back(b.kind == BodyKind::Solid ? tet_boundary_faces(b.tets) : b.triangles);
    total += parts.back().rows();
  }
  TriList out(total, 3);
  long row = 0;
  for (const TriList& p : parts) {
    out.middleRows(row, p.rows()) = p;
    row += p.rows();
  }
  return out;
}

namespace {
FILE* open_for_writing(const std::filesystem::path& path) {
  FILE* f = std::fopen(path.string().c_str(), "w");
  if (!f) throw OutputError(path, "creating the surface frame", system_reason(errno));
  return f;
}

/// Closes `f`, throwing OutputError if any of its writes or the close failed.
void close_written(FILE* f, const std::filesystem::path& path) {
  const bool failed = std::ferror(f) != 0 || std::fflush(f) != 0;
  const int e = errno ? errno : EIO;
  if (std::fclose(f) != 0 || failed) throw OutputError(path, "writing the surface frame", system_reason(e));
}
}  // namespace

void write_obj(const std::filesystem::path& path, const Positions& x, const TriList& faces) {
  FILE* f = open_for_writing(path);
  for (int i = 0; i < x.rows(); ++i) std::fprintf(f, "v %.9g %.9g %.9g\n", x(i, 0), x(i, 1), x(i, 2));
  for (int t = 0; t < faces.rows(); ++t)
    std::fprintf(f, "f %d %d %d\n", faces(t, 0) + 1, faces(t, 1) + 1, faces(t, 2) + 1);
  close_written(f, path);
}

void write_ply(const std::filesystem::path& path, const Positions& x, const TriList& faces) {
  FILE* f = open_for_writing(path);
  std::fprintf(f,
               "ply\nformat ascii 1.0\nelement vertex %ld\nproperty double x\nproperty double y\n"
               "property double z\nelement face %ld\nproperty list uchar int vertex_indices\n"
               "end_header\n",
               long(x.rows()), long(faces.rows()));
  for (int i = 0; i < x.rows(); ++i) std::fprintf(f, "%.9g %.9g %.9g\n", x(i, 0), x(i, 1), x(i, 2));
  for (int t = 0; t < faces.rows(); ++t)
    std::fprintf(f, "3 %d %d %d\n", faces(t, 0), faces(t, 1), faces(t, 2));
  close_written(f, path);
}

}  // namespace impulse
