#include <cstdio>
#include <fstream>
#include <iomanip>

#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"

namespace cohandle {

void write_obj(const std::string& path, const Mesh& mesh) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError("cannot open for writing (check that the folder exists and is writable)", {path});
  out << "# written by cohandle\n";
  out << std::setprecision(17);
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    out << "v " << mesh.V(i, 0) << ' ' << mesh.V(i, 1) << ' ' << mesh.V(i, 2) << '\n';
  }
  const bool labelled = mesh.labels.size() == static_cast<std::size_t>(mesh.F.rows());
  const std::string* current = nullptr;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (labelled && (current == nullptr || *current != mesh.labels[f])) {
      current = &mesh.labels[f];
      out << "g " << *current << '\n';
    }
    out << "f " << mesh.F(f, 0) + 1 << ' ' << mesh.F(f, 1) + 1 << ' ' << mesh.F(f, 2) + 1 << '\n';
  }
  out.flush();
  if (!out) throw InputError("write failed (disk full?)", {path});
}

}  // namespace cohandle
