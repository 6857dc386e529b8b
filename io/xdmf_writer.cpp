#include "io/xdmf_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <sstream>

#include "io/output_error.hpp"

namespace impulse {
namespace {

constexpr const char* kHeader =
    "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
    "    <Grid Name=\"trajectory\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
constexpr const char* kTail = "    </Grid>\n  </Domain>\n</Xdmf>\n";

void hyperslab(std::ostream& os, const std::string& h5, const std::string& dataset, size_t frame,
               size_t rows, long vertices, const char* indent) {
  os << indent << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << vertices << " 3\">\n"
     << indent << "  <DataItem Dimensions=\"3 3\" Format=\"XML\">" << frame << " 0 0 1 1 1 1 "
     << vertices << " 3</DataItem>\n"
     << indent << "  <DataItem Dimensions=\"" << rows << " " << vertices
     << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << dataset
     << "</DataItem>\n"
     << indent << "</DataItem>\n";
}

void grid(std::ostream& os, const std::string& h5, const char* name, const char* type,
          const char* dataset, long elements, int nodes_per, const XdmfTopology& topo, size_t frame,
          size_t rows) {
  os << "        <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
     << "          <Topology TopologyType=\"" << type << "\" NumberOfElements=\"" << elements
     << "\">\n"
     << "            <DataItem Dimensions=\"" << elements << " " << nodes_per
     << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":" << dataset
     << "</DataItem>\n"
     << "          </Topology>\n"
     << "          <Geometry GeometryType=\"XYZ\">\n";
  hyperslab(os, h5, "/frames/positions", frame, rows, topo.vertices, "            ");
  os << "          </Geometry>\n"
     << "          <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
  hyperslab(os, h5, "/frames/velocities", frame, rows, topo.vertices, "            ");
  os << "          </Attribute>\n"
     << "        </Grid>\n";
}

/// One frame's spatial collection; its hyperslabs index datasets of `rows` rows.
std::string frame_grid(const std::string& h5, const XdmfTopology& topo, size_t frame, double time, size_t rows) {
  std::ostringstream os;
  os.precision(17);
  os << "      <Grid Name=\"frame_" << frame << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
     << "        <Time Value=\"" << time << "\"/>\n";
  if (topo.tets > 0) grid(os, h5, "solids", "Tetrahedron", "/topology/tets", topo.tets, 4, topo, frame, rows);
  if (topo.triangles > 0)
    grid(os, h5, "shells", "Triangle", "/topology/triangles", topo.triangles, 3, topo, frame, rows);
  os << "      </Grid>\n";
  return os.str();
}

}  // namespace

void write_xdmf(const std::filesystem::path& xdmf_path, const std::string& h5_name,
                const XdmfTopology& topo, const std::vector<double>& times) {
  std::string text = kHeader;
  for (size_t f = 0; f < times.size(); ++f) text += frame_grid(h5_name, topo, f, times[f], times.size());
  text += kTail;
  write_text_atomically(xdmf_path, text, "writing the XDMF sidecar");
}

XdmfSidecar::XdmfSidecar(const std::filesystem::path& xdmf_path, const std::string& h5_name,
                         const XdmfTopology& topology)
    : path_(xdmf_path), h5_name_(h5_name), topology_(topology) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError(path_, "creating the XDMF sidecar", system_reason(errno));
  write_at(0, std::string(kHeader) + kTail, "writing the XDMF sidecar");
  size_ = long(std::string(kHeader).size() + std::string(kTail).size());
}

XdmfSidecar::~XdmfSidecar() {
  if (fd_ >= 0) ::close(fd_);
}

void XdmfSidecar::write_at(long offset, const std::string& text, const std::string& what) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::pwrite(fd_, text.data() + done, text.size() - done, offset + long(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw OutputError(path_, what, system_reason(n < 0 ? errno : EIO));
    done += size_t(n);
  }
}

void XdmfSidecar::append(double time) {
  const size_t frame = times_.size();
  const std::string tail = kTail;
  const long body_end = size_ - long(tail.size());
  const std::string text = frame_grid(h5_name_, topology_, frame, time, frame + 1) + tail;
  const std::string what = "adding frame " + std::to_string(frame) + " to the XDMF sidecar";
  try {
    write_at(body_end, text, what);
  } catch (const OutputError&) {
    try {  // back to the previous content: its tail's bytes are allocated already
      write_at(body_end, tail, what);
    } catch (const OutputError&) {
    }
    if (::ftruncate(fd_, size_) != 0) {
    }
    throw;
  }
  size_ = body_end + long(text.size());
  times_.push_back(time);
}

bool XdmfSidecar::finish() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  try {
    write_xdmf(path_, h5_name_, topology_, times_);
    return true;
  } catch (const OutputError&) {
    return false;
  }
}

}  // namespace impulse
