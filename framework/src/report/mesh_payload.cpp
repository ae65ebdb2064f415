#include "cohandle/report/mesh_payload.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <unordered_map>

#include "cohandle/error.h"

namespace cohandle {

namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

int sextet(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// Little-endian bytes of 32-bit values (the browser's typed arrays read them so on every
// machine a report is opened on).
template <typename T>
void append_le32(std::vector<unsigned char>* bytes, T value) {
  std::uint32_t bits = 0;
  static_assert(sizeof(T) == 4, "32-bit values only");
  std::memcpy(&bits, &value, 4);
  for (int b = 0; b < 4; ++b) bytes->push_back(static_cast<unsigned char>((bits >> (8 * b)) & 0xFFu));
}

}  // namespace

std::string base64_encode(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const std::uint32_t a = p[i], b = i + 1 < size ? p[i + 1] : 0, c = i + 2 < size ? p[i + 2] : 0;
    const std::uint32_t triple = (a << 16) | (b << 8) | c;
    out += kAlphabet[(triple >> 18) & 63];
    out += kAlphabet[(triple >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(triple >> 6) & 63] : '=';
    out += i + 2 < size ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

std::vector<unsigned char> base64_decode(const std::string& text) {
  if (text.size() % 4 != 0) throw InputError("base64: length " + std::to_string(text.size()) + " is not a multiple of 4");
  std::vector<unsigned char> out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    std::array<int, 4> s{};
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + static_cast<std::size_t>(k)];
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        s[static_cast<std::size_t>(k)] = 0;
        ++pad;
        continue;
      }
      if (pad > 0 || (s[static_cast<std::size_t>(k)] = sextet(c)) < 0) {
        throw InputError("base64: bad character at offset " + std::to_string(i + static_cast<std::size_t>(k)));
      }
    }
    const std::uint32_t triple = (static_cast<std::uint32_t>(s[0]) << 18) | (static_cast<std::uint32_t>(s[1]) << 12) |
                                 (static_cast<std::uint32_t>(s[2]) << 6) | static_cast<std::uint32_t>(s[3]);
    out.push_back(static_cast<unsigned char>((triple >> 16) & 0xFFu));
    if (pad < 2) out.push_back(static_cast<unsigned char>((triple >> 8) & 0xFFu));
    if (pad < 1) out.push_back(static_cast<unsigned char>(triple & 0xFFu));
  }
  return out;
}

VertexClustering cluster_vertices(const Mesh& mesh, std::size_t max_faces) {
  VertexClustering c;
  const Eigen::Index n = mesh.V.rows();
  if (static_cast<std::size_t>(mesh.F.rows()) <= max_faces || n == 0) {
    c.cluster.resize(static_cast<std::size_t>(n));
    for (Eigen::Index v = 0; v < n; ++v) c.cluster[static_cast<std::size_t>(v)] = static_cast<int>(v);
    c.merged = static_cast<int>(n);
    c.faces = mesh.F;
    c.kept.resize(static_cast<std::size_t>(mesh.F.rows()));
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) c.kept[static_cast<std::size_t>(f)] = static_cast<int>(f);
    return c;
  }
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const double longest = std::max((hi - lo).maxCoeff(), 1e-12);
  for (int k = 10; k >= 2; --k) {
    const double cell = longest / static_cast<double>(1 << k);
    std::unordered_map<std::uint64_t, int> ids;
    std::vector<int> cluster(static_cast<std::size_t>(n));
    for (Eigen::Index v = 0; v < n; ++v) {
      std::uint64_t key = 0;
      for (int d = 0; d < 3; ++d) {
        const auto q = static_cast<std::uint64_t>(std::min(std::floor((mesh.V(v, d) - lo(d)) / cell), 2047.0));
        key = (key << 21) | q;
      }
      cluster[static_cast<std::size_t>(v)] = ids.emplace(key, static_cast<int>(ids.size())).first->second;
    }
    std::vector<std::array<int, 3>> faces;
    std::vector<int> kept;
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      const int a = cluster[static_cast<std::size_t>(mesh.F(f, 0))], b = cluster[static_cast<std::size_t>(mesh.F(f, 1))],
                d = cluster[static_cast<std::size_t>(mesh.F(f, 2))];
      if (a == b || b == d || a == d) continue;
      faces.push_back({a, b, d});
      kept.push_back(static_cast<int>(f));
    }
    if (faces.size() <= max_faces || k == 2) {
      c.cluster = std::move(cluster);
      c.merged = static_cast<int>(ids.size());
      c.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
      for (std::size_t f = 0; f < faces.size(); ++f) {
        for (int j = 0; j < 3; ++j) c.faces(static_cast<Eigen::Index>(f), j) = faces[f][static_cast<std::size_t>(j)];
      }
      c.kept = std::move(kept);
      c.decimated = true;
      return c;
    }
  }
  return c;
}

nlohmann::json mesh_payload(const Mesh& mesh, const VertexClustering& clustering) {
  if (clustering.cluster.size() != static_cast<std::size_t>(mesh.V.rows())) {
    throw InputError("mesh payload: the vertex clustering is for " + std::to_string(clustering.cluster.size()) +
                     " vertices, the mesh has " + std::to_string(mesh.V.rows()));
  }
  std::vector<double> sum(static_cast<std::size_t>(clustering.merged) * 3, 0.0);
  std::vector<int> count(static_cast<std::size_t>(clustering.merged), 0);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const auto m = static_cast<std::size_t>(clustering.cluster[static_cast<std::size_t>(v)]);
    for (int d = 0; d < 3; ++d) sum[m * 3 + static_cast<std::size_t>(d)] += mesh.V(v, d);
    ++count[m];
  }
  std::vector<unsigned char> positions, indices, face_labels;
  positions.reserve(sum.size() * 4);
  for (std::size_t m = 0; m < count.size(); ++m) {
    for (int d = 0; d < 3; ++d) {
      const double x = count[m] > 0 ? sum[m * 3 + static_cast<std::size_t>(d)] / count[m] : 0.0;
      append_le32(&positions, static_cast<float>(x));
    }
  }
  indices.reserve(static_cast<std::size_t>(clustering.faces.rows()) * 12);
  for (Eigen::Index f = 0; f < clustering.faces.rows(); ++f) {
    for (int j = 0; j < 3; ++j) append_le32(&indices, static_cast<std::uint32_t>(clustering.faces(f, j)));
  }
  nlohmann::json j = {{"vertices", clustering.merged},
                      {"faces", clustering.faces.rows()},
                      {"positions", base64_encode(positions.data(), positions.size())},
                      {"indices", base64_encode(indices.data(), indices.size())}};
  if (mesh.labels.size() == static_cast<std::size_t>(mesh.F.rows()) && !mesh.labels.empty()) {
    std::map<std::string, std::uint32_t> index;
    nlohmann::json labels = nlohmann::json::array();
    for (int f : clustering.kept) {
      const std::string& label = mesh.labels[static_cast<std::size_t>(f)];
      auto [it, inserted] = index.emplace(label, static_cast<std::uint32_t>(index.size()));
      if (inserted) labels.push_back(label);
      append_le32(&face_labels, it->second);
    }
    j["labels"] = labels;
    j["face_labels"] = base64_encode(face_labels.data(), face_labels.size());
  }
  return j;
}

}  // namespace cohandle
