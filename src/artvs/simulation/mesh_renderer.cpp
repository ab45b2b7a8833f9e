#include "artvs/simulation/mesh_renderer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <opencv2/core/utility.hpp>

#include "artvs/core/error.h"

namespace artvs {

namespace {

constexpr int kPacket = 8;  // rays per rtcIntersect8 call: 8 neighbouring pixels of a row (coherent)

// What shading a hit needs from its triangle: the plane's unit normal, and the Jacobian of level-0 texture
// coordinates (texels) with respect to world position within the plane (zero for an untextured mesh).
struct TriangleShading {
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  Eigen::Matrix<float, 2, 3> texels_per_metre = Eigen::Matrix<float, 2, 3>::Zero();
};

struct MeshData {
  std::vector<cv::Mat> mipmaps;  // empty: untextured
  cv::Vec3b colour;
  uint16_t id = 1;
  std::vector<Eigen::Vector2f> uv;
  std::vector<Eigen::Vector3f> normals;  // per vertex; empty: the triangles' own
  std::vector<Eigen::Vector3i> triangles;
  std::vector<TriangleShading> shading;
  float specular = 0, shininess = 40;
  bool repeat = false;
};

void throwOnDeviceError(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE)
    throw Error(std::string("mesh renderer: Embree failed in ") + what + " (error " +
                std::to_string(static_cast<int>(e)) + ")");
}

TriangleShading shadingOf(const TexturedMesh& m, const Eigen::Vector3i& t) {
  TriangleShading s;
  const Eigen::Vector3d p0 = m.vertices[static_cast<size_t>(t[0])].cast<double>();
  const Eigen::Vector3d e1 = m.vertices[static_cast<size_t>(t[1])].cast<double>() - p0;
  const Eigen::Vector3d e2 = m.vertices[static_cast<size_t>(t[2])].cast<double>() - p0;
  const Eigen::Vector3d n = e1.cross(e2);
  if (n.norm() < 1e-14) return s;  // degenerate: never hit
  s.normal = n.normalized().cast<float>();
  if (m.texture.empty()) return s;
  // J [e1 e2] = [dT1 dT2] within the plane: J = dT (E^T E)^-1 E^T.
  const Eigen::Vector2d scale(m.texture.cols, m.texture.rows);
  const Eigen::Vector2f uv0 = m.uv[static_cast<size_t>(t[0])];
  Eigen::Matrix2d dT;
  dT.col(0) = (m.uv[static_cast<size_t>(t[1])] - uv0).cast<double>().cwiseProduct(scale);
  dT.col(1) = (m.uv[static_cast<size_t>(t[2])] - uv0).cast<double>().cwiseProduct(scale);
  Eigen::Matrix<double, 3, 2> E;
  E << e1, e2;
  const Eigen::Matrix2d gram = E.transpose() * E;
  if (std::abs(gram.determinant()) < 1e-24) return s;
  s.texels_per_metre = (dT * gram.inverse() * E.transpose()).cast<float>();
  return s;
}

// Bilinear sample at texel-index coordinates (x, y), clamped to the edge or wrapped around it (`repeat`); 8-bit
// weights in fixed point (OpenCV's warps use 5 bits).
cv::Vec3b sampleBilinear(const cv::Mat& image, float x, float y, bool repeat) {
  int x0, y0, x1, y1;
  float fx, fy;
  if (repeat) {
    const float cols = static_cast<float>(image.cols), rows = static_cast<float>(image.rows);
    x -= std::floor(x / cols) * cols;
    y -= std::floor(y / rows) * rows;
    x0 = std::min(static_cast<int>(x), image.cols - 1);
    y0 = std::min(static_cast<int>(y), image.rows - 1);
    x1 = (x0 + 1) % image.cols;
    y1 = (y0 + 1) % image.rows;
  } else {
    x = std::clamp(x, 0.0f, static_cast<float>(image.cols - 1));
    y = std::clamp(y, 0.0f, static_cast<float>(image.rows - 1));
    x0 = static_cast<int>(x);
    y0 = static_cast<int>(y);
    x1 = std::min(x0 + 1, image.cols - 1);
    y1 = std::min(y0 + 1, image.rows - 1);
  }
  fx = x - static_cast<float>(x0);
  fy = y - static_cast<float>(y0);
  const int ax = static_cast<int>(fx * 256.0f + 0.5f), ay = static_cast<int>(fy * 256.0f + 0.5f);
  const int w00 = (256 - ax) * (256 - ay), w01 = ax * (256 - ay), w10 = (256 - ax) * ay, w11 = ax * ay;
  const auto* r0 = image.ptr<cv::Vec3b>(y0);
  const auto* r1 = image.ptr<cv::Vec3b>(y1);
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<uchar>((w00 * r0[x0][c] + w01 * r0[x1][c] + w10 * r1[x0][c] + w11 * r1[x1][c] + 32768) >> 16);
  return out;
}

}  // namespace

struct MeshRenderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<MeshData> meshes;  // by Embree geometry id
  cv::Vec3b background;
  size_t triangles = 0;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

MeshRenderer::MeshRenderer(std::vector<TexturedMesh> meshes, const CameraIntrinsics& camera, cv::Vec3b background,
                           const MeshLighting& lighting)
    : impl_(std::make_unique<Impl>()), camera_(camera), lighting_(lighting) {
  if (!camera_.valid()) throw Error("mesh renderer: invalid camera intrinsics");
  if (lighting_.enabled && (!lighting_.towards_light.allFinite() || lighting_.towards_light.norm() < 1e-9 ||
                            !(lighting_.ambient >= 0) || !(lighting_.diffuse >= 0) || !(lighting_.intensity >= 0)))
    throw Error("mesh renderer: the light needs a direction and non-negative ambient, diffuse and intensity");
  for (const auto& m : meshes) validateMesh(m);
  impl_->background = background;
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("mesh renderer: Embree could not create a device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);  // built once, cast against every frame
  for (auto& m : meshes) {
    if (m.triangles.empty()) continue;
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), m.triangles.size()));
    throwOnDeviceError(impl_->device, "allocating a mesh");
    for (size_t i = 0; i < m.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + static_cast<size_t>(k)] = m.vertices[i][k];
    for (size_t i = 0; i < m.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) idx[3 * i + static_cast<size_t>(k)] = static_cast<unsigned>(m.triangles[i][k]);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
    if (id != impl_->meshes.size()) throw Error("mesh renderer: unexpected Embree geometry id");
    MeshData d;
    if (!m.texture.empty()) d.mipmaps = buildMipmaps(m.texture);
    d.colour = m.colour;
    d.id = m.object_id;
    d.shading.reserve(m.triangles.size());
    for (const auto& t : m.triangles) d.shading.push_back(shadingOf(m, t));
    d.uv = std::move(m.uv);
    d.normals = std::move(m.normals);
    d.specular = m.specular;
    d.repeat = m.repeat;
    d.shininess = m.shininess;
    d.triangles = std::move(m.triangles);
    impl_->triangles += d.triangles.size();
    impl_->meshes.push_back(std::move(d));
  }
  rtcCommitScene(impl_->scene);
  throwOnDeviceError(impl_->device, "building the scene");
}

MeshRenderer::~MeshRenderer() = default;

size_t MeshRenderer::triangles() const { return impl_->triangles; }

void MeshRenderer::render(const Pose& wMc, RenderedFrame& frame) const {
  const int width = camera_.width, height = camera_.height;
  frame.image.create(height, width, CV_8UC3);
  frame.depth.create(height, width, CV_32F);
  frame.mask.create(height, width, CV_16U);
  const Eigen::Matrix3f wRc = wMc.linear().cast<float>();
  const Eigen::Vector3f C = wMc.translation().cast<float>();
  // The ray of pixel (u, v), pixel centres at integers: d = wRc ((u - cx) / fx, (v - cy) / fy, 1). Its camera-frame
  // z is 1, so the hit distance along d is the depth along the optical axis.
  const Eigen::Vector3f d_du = wRc.col(0) / static_cast<float>(camera_.fx);
  const Eigen::Vector3f d_dv = wRc.col(1) / static_cast<float>(camera_.fy);
  const Eigen::Vector3f d_origin = wRc * Eigen::Vector3f(static_cast<float>(-camera_.cx / camera_.fx),
                                                         static_cast<float>(-camera_.cy / camera_.fy), 1.0f);
  const Eigen::Vector3f light = lighting_.towards_light.normalized().cast<float>();
  const auto ambient = static_cast<float>(lighting_.ambient * lighting_.intensity);
  const auto diffuse = static_cast<float>(lighting_.diffuse * lighting_.intensity);
  const auto highlight = static_cast<float>(255.0 * lighting_.intensity);
  const Impl& impl = *impl_;
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(32) RTCRayHit8 packet;
    alignas(32) int valid[kPacket];
    for (int v = rows.start; v < rows.end; ++v) {
      auto* pixels = frame.image.ptr<cv::Vec3b>(v);
      auto* depth = frame.depth.ptr<float>(v);
      auto* mask = frame.mask.ptr<uint16_t>(v);
      const Eigen::Vector3f row_origin = d_origin + static_cast<float>(v) * d_dv;
      for (int u0 = 0; u0 < width; u0 += kPacket) {
        for (int k = 0; k < kPacket; ++k) {
          const int u = u0 + k;
          valid[k] = u < width ? -1 : 0;
          const Eigen::Vector3f d = row_origin + static_cast<float>(std::min(u, width - 1)) * d_du;
          packet.ray.org_x[k] = C.x();
          packet.ray.org_y[k] = C.y();
          packet.ray.org_z[k] = C.z();
          packet.ray.dir_x[k] = d.x();
          packet.ray.dir_y[k] = d.y();
          packet.ray.dir_z[k] = d.z();
          packet.ray.tnear[k] = 0.0f;
          packet.ray.tfar[k] = std::numeric_limits<float>::infinity();
          packet.ray.time[k] = 0.0f;
          packet.ray.mask[k] = 0xFFFFFFFFu;
          packet.ray.id[k] = static_cast<unsigned>(k);
          packet.ray.flags[k] = 0;
          packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect8(valid, impl.scene, &context, &packet);
        // The mip level of the packet's first hit on each mesh serves its other 8-pixel neighbours on that mesh
        // (the level is a rounded log2 of a smooth footprint; the planar renderer keeps one per image band).
        unsigned level_geom = RTC_INVALID_GEOMETRY_ID;
        int level = 0;
        for (int k = 0; k < kPacket && u0 + k < width; ++k) {
          const int u = u0 + k;
          const unsigned g = packet.hit.geomID[k];
          if (g == RTC_INVALID_GEOMETRY_ID) {
            pixels[u] = impl.background;
            depth[u] = std::numeric_limits<float>::quiet_NaN();
            mask[u] = 0;
            continue;
          }
          const MeshData& m = impl.meshes[g];
          const float t = packet.ray.tfar[k];
          depth[u] = t;
          mask[u] = m.id;
          const unsigned p = packet.hit.primID[k];
          const Eigen::Vector3i& tri = m.triangles[p];
          const float bu = packet.hit.u[k], bv = packet.hit.v[k], bw = 1 - bu - bv;
          const TriangleShading& s = m.shading[p];
          const Eigen::Vector3f d(packet.ray.dir_x[k], packet.ray.dir_y[k], packet.ray.dir_z[k]);
          cv::Vec3b albedo = m.colour;
          if (!m.mipmaps.empty()) {
            const Eigen::Vector2f uv = bw * m.uv[static_cast<size_t>(tri[0])] + bu * m.uv[static_cast<size_t>(tri[1])] +
                                       bv * m.uv[static_cast<size_t>(tri[2])];
            if (g != level_geom) {
              // Minification: the screen derivatives of the hit point within the triangle's plane, dP/du =
              // t (d_u - (n . d_u / n . d) d), through the texture Jacobian; the longer one picks the level.
              const float nd = s.normal.dot(d);
              float texels_per_pixel = 1.0f;
              if (std::abs(nd) > 1e-12f) {
                const Eigen::Vector3f dp_du = t * (d_du - (s.normal.dot(d_du) / nd) * d);
                const Eigen::Vector3f dp_dv = t * (d_dv - (s.normal.dot(d_dv) / nd) * d);
                texels_per_pixel = std::max((s.texels_per_metre * dp_du).norm(), (s.texels_per_metre * dp_dv).norm());
              }
              level = levelForMinification(texels_per_pixel, static_cast<int>(m.mipmaps.size()));
              level_geom = g;
            }
            const cv::Mat& mip = m.mipmaps[static_cast<size_t>(level)];
            // Level-0 continuous coordinates (texel centres at +0.5) to this level's texel indices.
            albedo = sampleBilinear(mip, uv.x() * static_cast<float>(mip.cols) - 0.5f,
                                    uv.y() * static_cast<float>(mip.rows) - 0.5f, m.repeat);
          }
          if (!lighting_.enabled) {
            pixels[u] = albedo;
            continue;
          }
          Eigen::Vector3f n = s.normal;
          if (!m.normals.empty())
            n = (bw * m.normals[static_cast<size_t>(tri[0])] + bu * m.normals[static_cast<size_t>(tri[1])] +
                 bv * m.normals[static_cast<size_t>(tri[2])])
                    .normalized();
          if (n.dot(d) > 0) n = -n;  // two-sided: the face the ray sees
          const float lambert = std::max(0.0f, n.dot(light));
          float spec = 0;
          if (m.specular > 0 && lambert > 0) {
            const Eigen::Vector3f half = (light - d.normalized()).normalized();
            spec = m.specular * std::pow(std::max(0.0f, n.dot(half)), m.shininess) * highlight;
          }
          const float gain = ambient + diffuse * lambert;
          for (int c = 0; c < 3; ++c)
            pixels[u][c] = cv::saturate_cast<uchar>(static_cast<float>(albedo[c]) * gain + spec);
        }
      }
    }
  });
}

}  // namespace artvs
