#include "artvs/simulation/mesh.h"

#include <cmath>
#include <string>

#include "artvs/core/error.h"

namespace artvs {

void validateMesh(const TexturedMesh& mesh) {
  if (mesh.uv.size() != mesh.vertices.size())
    throw Error("mesh: " + std::to_string(mesh.uv.size()) + " texture coordinates for " +
                std::to_string(mesh.vertices.size()) + " vertices");
  for (const auto& v : mesh.vertices)
    if (!v.allFinite()) throw Error("mesh: a vertex is not finite");
  for (const auto& t : mesh.uv)
    if (!t.allFinite()) throw Error("mesh: a texture coordinate is not finite");
  if (!mesh.normals.empty() && mesh.normals.size() != mesh.vertices.size())
    throw Error("mesh: " + std::to_string(mesh.normals.size()) + " normals for " +
                std::to_string(mesh.vertices.size()) + " vertices");
  for (const auto& n : mesh.normals)
    if (!n.allFinite()) throw Error("mesh: a normal is not finite");
  if (!(mesh.specular >= 0) || !(mesh.shininess > 0)) throw Error("mesh: specular must be >= 0 and shininess > 0");
  const auto n = static_cast<int>(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    if (t.minCoeff() < 0 || t.maxCoeff() >= n) throw Error("mesh: a triangle's vertex index is outside the mesh");
  if (!mesh.texture.empty() && mesh.texture.type() != CV_8UC3) throw Error("mesh: the texture must be 8-bit BGR");
  if (mesh.object_id == 0) throw Error("mesh: object_id 0 is reserved for pixels that hit nothing");
}

namespace {

void append(TexturedMesh& to, const TexturedMesh& from) {
  const auto offset = static_cast<int>(to.vertices.size());
  to.vertices.insert(to.vertices.end(), from.vertices.begin(), from.vertices.end());
  to.uv.insert(to.uv.end(), from.uv.begin(), from.uv.end());
  to.normals.insert(to.normals.end(), from.normals.begin(), from.normals.end());
  for (const auto& t : from.triangles) to.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

Eigen::Vector3f world(const Pose& wMo, double x, double y, double z) {
  return (wMo * Eigen::Vector3d(x, y, z)).cast<float>();
}

// A fan from `centre` to a copy of the ring of vertices first .. first + count - 1 (a cap of a surface of
// revolution), with the cap's own flat normal `n` and the texture row `row`.
void addCap(TexturedMesh& m, const Eigen::Vector3f& centre, const Eigen::Vector3f& n, float row, int first, int count) {
  const auto c = static_cast<int>(m.vertices.size());
  m.vertices.push_back(centre);
  m.uv.emplace_back(0.5f, row);
  m.normals.push_back(n);
  for (int j = 0; j < count; ++j) {
    m.vertices.push_back(m.vertices[static_cast<size_t>(first + j)]);
    m.uv.emplace_back(m.uv[static_cast<size_t>(first + j)].x(), row);
    m.normals.push_back(n);
  }
  for (int j = 0; j + 1 < count; ++j) m.triangles.emplace_back(c, c + 1 + j, c + 2 + j);
}

}  // namespace

TexturedMesh quadMesh(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  TexturedMesh m;
  m.vertices = {origin.cast<float>(), (origin + u).cast<float>(), (origin + u + v).cast<float>(),
                (origin + v).cast<float>()};
  m.uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TexturedMesh revolutionMesh(const std::vector<Eigen::Vector2d>& profile, int segments, const Pose& wMo) {
  if (profile.size() < 2 || segments < 3) throw Error("revolution mesh: needs 2 profile points and 3 segments");
  for (const auto& p : profile)
    if (!p.allFinite() || p.x() < 0) throw Error("revolution mesh: profile radii must be finite and >= 0");
  const auto rings = static_cast<int>(profile.size());
  // Texture rows by arc length along the profile, so that a label is not stretched where the profile is steep.
  std::vector<double> arc(profile.size(), 0.0);
  for (size_t i = 1; i < profile.size(); ++i) arc[i] = arc[i - 1] + (profile[i] - profile[i - 1]).norm();
  const double length = arc.back() > 0 ? arc.back() : 1.0;
  TexturedMesh m;
  for (int i = 0; i < rings; ++i) {
    const auto& p = profile[static_cast<size_t>(i)];
    // The profile's outward normal in the (radius, height) plane, from its neighbours' chord.
    const Eigen::Vector2d chord =
        profile[static_cast<size_t>(std::min(i + 1, rings - 1))] - profile[static_cast<size_t>(std::max(i - 1, 0))];
    const Eigen::Vector2d n2 =
        chord.norm() > 0 ? Eigen::Vector2d(chord.y(), -chord.x()).normalized() : Eigen::Vector2d(1, 0);
    for (int j = 0; j <= segments; ++j) {  // the seam's vertices twice: columns 0 and 1 meet there
      const double a = 2 * M_PI * j / segments;
      m.vertices.push_back(world(wMo, p.x() * std::cos(a), p.x() * std::sin(a), p.y()));
      m.normals.push_back(
          (wMo.linear() * Eigen::Vector3d(n2.x() * std::cos(a), n2.x() * std::sin(a), n2.y())).cast<float>());
      m.uv.emplace_back(static_cast<float>(j) / static_cast<float>(segments),
                        static_cast<float>(1.0 - arc[static_cast<size_t>(i)] / length));
    }
  }
  const int ring = segments + 1;
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = i * ring + j, b = a + 1, c = a + ring, d = c + 1;
      m.triangles.emplace_back(a, b, d);
      m.triangles.emplace_back(a, d, c);
    }
  const Eigen::Vector3f up = (wMo.linear() * Eigen::Vector3d::UnitZ()).cast<float>();
  if (profile.front().x() > 0) addCap(m, world(wMo, 0, 0, profile.front().y()), -up, 1.0f, 0, ring);
  if (profile.back().x() > 0) addCap(m, world(wMo, 0, 0, profile.back().y()), up, 0.0f, (rings - 1) * ring, ring);
  return m;
}

TexturedMesh cylinderMesh(double radius, double height, int segments, const Pose& wMo) {
  return revolutionMesh({{radius, 0.0}, {radius, height}}, segments, wMo);
}

TexturedMesh sphereMesh(const Eigen::Vector3d& centre, double radius, int rings, int segments) {
  if (rings < 2 || segments < 3 || !(radius > 0)) throw Error("sphere mesh: needs radius > 0, 2 rings, 3 segments");
  TexturedMesh m;
  for (int i = 0; i <= rings; ++i) {
    const double polar = M_PI * i / rings;
    for (int j = 0; j <= segments; ++j) {
      const double a = 2 * M_PI * j / segments;
      const Eigen::Vector3d p = centre + radius * Eigen::Vector3d(std::sin(polar) * std::cos(a),
                                                                  std::sin(polar) * std::sin(a), std::cos(polar));
      m.vertices.push_back(p.cast<float>());
      m.normals.push_back(((p - centre) / radius).cast<float>());
      m.uv.emplace_back(static_cast<float>(j) / static_cast<float>(segments),
                        static_cast<float>(i) / static_cast<float>(rings));
    }
  }
  const int ring = segments + 1;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = i * ring + j, b = a + 1, c = a + ring, d = c + 1;
      m.triangles.emplace_back(a, b, d);
      m.triangles.emplace_back(a, d, c);
    }
  return m;
}

TexturedMesh boxMesh(const Eigen::Vector3d& size, const Pose& wMo) {
  if (!(size.minCoeff() > 0)) throw Error("box mesh: sizes must be > 0");
  const double x = size.x() / 2, y = size.y() / 2, z = size.z();
  const Eigen::Vector3d ux(size.x(), 0, 0), uy(0, size.y(), 0), down(0, 0, -z);
  struct Face {
    Eigen::Vector3d origin, u, v;
  };
  const Face faces[] = {{{-x, -y, z}, ux, uy},  {{-x, -y, 0}, ux, uy},   {{-x, -y, z}, ux, down},
                        {{x, y, z}, -ux, down}, {{-x, y, z}, -uy, down}, {{x, -y, z}, uy, down}};
  TexturedMesh m;
  for (const Face& f : faces) {
    TexturedMesh q = quadMesh(f.origin, f.u, f.v);
    for (auto& p : q.vertices) p = (wMo * p.cast<double>()).cast<float>();
    append(m, q);
  }
  return m;
}

}  // namespace artvs
