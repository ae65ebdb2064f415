#include <cmath>

#include "reader_support.h"

namespace cohandle {
namespace io_internal {

namespace {

using Vec3 = std::array<double, 3>;
struct Point2 {
  double x, y;
};

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double orient(const Point2& a, const Point2& b, const Point2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Closed triangle test so that a reflex corner lying on an ear's edge blocks that ear.
bool inside_triangle(const Point2& p, const Point2& a, const Point2& b, const Point2& c) {
  return orient(a, b, p) >= 0 && orient(b, c, p) >= 0 && orient(c, a, p) >= 0;
}

void fan(const std::vector<int>& corners, std::vector<std::array<int, 3>>& out) {
  for (std::size_t i = 1; i + 1 < corners.size(); ++i) out.push_back({corners[0], corners[i], corners[i + 1]});
}

}  // namespace

std::size_t triangulate_polygon(const std::vector<std::array<double, 3>>& positions,
                                const std::vector<int>& corners,
                                std::vector<std::array<int, 3>>& out) {
  const std::size_t n = corners.size();
  if (n == 3) {
    out.push_back({corners[0], corners[1], corners[2]});
    return 1;
  }
  // Newell's method: robust normal of a (possibly non-planar) polygon, its length twice the area.
  Vec3 normal{0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& a = positions[corners[i]];
    const Vec3& b = positions[corners[(i + 1) % n]];
    normal[0] += (a[1] - b[1]) * (a[2] + b[2]);
    normal[1] += (a[2] - b[2]) * (a[0] + b[0]);
    normal[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  const double length = std::sqrt(dot(normal, normal));
  if (!(length > 0)) {
    // Zero-area polygon (all corners on a line): no plane to clip in, any split is as good.
    fan(corners, out);
    return n - 2;
  }
  normal = {normal[0] / length, normal[1] / length, normal[2] / length};
  // Right-handed frame (u, w, normal) so the polygon is counter-clockwise in (u, w).
  const Vec3 helper = std::fabs(normal[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  Vec3 u = cross(helper, normal);
  const double ul = std::sqrt(dot(u, u));
  u = {u[0] / ul, u[1] / ul, u[2] / ul};
  const Vec3 w = cross(normal, u);
  std::vector<Point2> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = sub(positions[corners[i]], positions[corners[0]]);
    p[i] = {dot(d, u), dot(d, w)};
  }

  bool convex = true;
  for (std::size_t i = 0; i < n && convex; ++i) {
    if (orient(p[(i + n - 1) % n], p[i], p[(i + 1) % n]) < 0) convex = false;
  }
  if (convex) {
    fan(corners, out);
    return n - 2;
  }

  std::vector<std::size_t> ring(n);
  for (std::size_t i = 0; i < n; ++i) ring[i] = i;
  while (ring.size() > 3) {
    const std::size_t m = ring.size();
    std::size_t ear = m;
    for (std::size_t k = 0; k < m && ear == m; ++k) {
      const Point2& a = p[ring[(k + m - 1) % m]];
      const Point2& b = p[ring[k]];
      const Point2& c = p[ring[(k + 1) % m]];
      if (orient(a, b, c) <= 0) continue;
      bool blocked = false;
      for (std::size_t j = 0; j < m && !blocked; ++j) {
        if (j == k || j == (k + m - 1) % m || j == (k + 1) % m) continue;
        blocked = inside_triangle(p[ring[j]], a, b, c);
      }
      if (!blocked) ear = k;
    }
    // A self-intersecting polygon may have no ear; clipping the first corner still terminates
    // and keeps every corner used, which is the best a triangle list can say about such input.
    if (ear == m) ear = 0;
    out.push_back({corners[ring[(ear + m - 1) % m]], corners[ring[ear]], corners[ring[(ear + 1) % m]]});
    ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(ear));
  }
  out.push_back({corners[ring[0]], corners[ring[1]], corners[ring[2]]});
  return n - 2;
}

}  // namespace io_internal
}  // namespace cohandle
