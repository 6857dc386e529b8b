#include "scenes/xdmf_writer.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace impulse {
namespace {

void hyperslab(std::ostream& os, const std::string& h5, const std::string& dataset, size_t frame,
               size_t frames, long vertices, const char* indent) {
  os << indent << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << vertices << " 3\">\n"
     << indent << "  <DataItem Dimensions=\"3 3\" Format=\"XML\">" << frame << " 0 0 1 1 1 1 "
     << vertices << " 3</DataItem>\n"
     << indent << "  <DataItem Dimensions=\"" << frames << " " << vertices
     << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << dataset
     << "</DataItem>\n"
     << indent << "</DataItem>\n";
}

void grid(std::ostream& os, const std::string& h5, const char* name, const char* type,
          const char* dataset, long elements, int nodes_per, const XdmfTopology& topo, size_t frame,
          size_t frames) {
  os << "        <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
     << "          <Topology TopologyType=\"" << type << "\" NumberOfElements=\"" << elements
     << "\">\n"
     << "            <DataItem Dimensions=\"" << elements << " " << nodes_per
     << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":" << dataset
     << "</DataItem>\n"
     << "          </Topology>\n"
     << "          <Geometry GeometryType=\"XYZ\">\n";
  hyperslab(os, h5, "/frames/positions", frame, frames, topo.vertices, "            ");
  os << "          </Geometry>\n"
     << "          <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
  hyperslab(os, h5, "/frames/velocities", frame, frames, topo.vertices, "            ");
  os << "          </Attribute>\n"
     << "        </Grid>\n";
}

}  // namespace

void write_xdmf(const std::filesystem::path& xdmf_path, const std::string& h5_name,
                const XdmfTopology& topo, const std::vector<double>& times) {
  std::ostringstream os;
  os.precision(17);
  os << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
     << "    <Grid Name=\"trajectory\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t f = 0; f < times.size(); ++f) {
    os << "      <Grid Name=\"frame_" << f << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
       << "        <Time Value=\"" << times[f] << "\"/>\n";
    if (topo.tets > 0)
      grid(os, h5_name, "solids", "Tetrahedron", "/topology/tets", topo.tets, 4, topo, f, times.size());
    if (topo.triangles > 0)
      grid(os, h5_name, "shells", "Triangle", "/topology/triangles", topo.triangles, 3, topo, f,
           times.size());
    os << "      </Grid>\n";
  }
  os << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  const std::filesystem::path tmp = xdmf_path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(xdmf_path.string() + ": cannot write the XDMF file");
    out << os.str();
  }
  std::filesystem::rename(tmp, xdmf_path);
}

}  // namespace impulse
