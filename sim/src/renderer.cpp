#include "vine/sim/renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>

#include "jpeg_round_trip.hpp"
#include "vine/angles.hpp"
#include "vine/demand.hpp"

// The tile kernels get AVX-512 and AVX2 clones picked at load time (GCC function
// multiversioning); other compilers build the portable version only.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define VINE_RENDER_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define VINE_RENDER_CLONES
#endif

namespace vine::sim {
namespace {

constexpr int kN = Renderer::kTilePixels;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kMinDistance = 1e-4f;   // [m] nearer hits are ignored
constexpr double kConeMargin = 1e-4;    // [rad] added to tile cones (float rays)
constexpr int kNoiseTableBits = 16;

struct Vec3f {
  float x = 0, y = 0, z = 0;
};

Vec3f toFloat(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

inline float dot(const Vec3f& a, float x, float y, float z) { return a.x * x + a.y * y + a.z * z; }

struct Colour {
  float r = 0, g = 0, b = 0;
};

Colour scaled(const Rgb& c, double s) {
  return {static_cast<float>(c.r * s), static_cast<float>(c.g * s), static_cast<float>(c.b * s)};
}

// ---- primitives in the camera frame (camera at the origin), rebuilt every frame ----------

struct PlaneCam {  // n . X = h; in-plane coordinates a = e1 . X - c1, b = e2 . X - c2
  Vec3f n, e1, e2;
  float h, c1, c2, half1, half2, inv_checker;
  Colour lit, lit_checker;
};
struct BoxCam {  // box axes in the camera frame; o = camera origin in box coordinates
  Vec3f axis[3];
  float o[3], s[3];
  Colour face_lit[6];  // +x, -x, +y, -y, +z, -z faces
};
struct SphereCam {
  Vec3f c;
  float c2_minus_r2, inv_r;
  Rgb rgb;
};
struct TunnelCam {  // o = camera origin relative to the tunnel start, w = unit axis
  Vec3f o, w;
  float ow, r2, length, inv_ring;
  Rgb rgb, inner_rgb;
};
struct LightCam {
  Vec3f dir;
  float distance, inv_two_sigma2;
  Colour peak;  // radiance at the blob centre
};
/// Where a primitive can appear, as seen from the camera: within `angle` of `direction`
/// (its bounding sphere's cone; `always` when the camera is inside it) and, for a plane,
/// only on rays with direction . normal > 0 (toward it; `bounded` false: infinite plane).
struct Bound {
  bool never = false;  // a hidden primitive: meets no cone
  bool bounded = true;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double cos_angle = 1.0, sin_angle = 0.0;
  bool always = false;
  bool half_space = false;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

/// The bound of a sphere (centre in the camera frame) or of a cone of angle `angle_rad`.
Bound sphereBound(const Eigen::Vector3d& center, double radius) {
  Bound b;
  const double distance = center.norm();
  b.always = distance <= radius * (1.0 + 1e-9);
  if (b.always) return b;
  b.direction = center / distance;
  b.sin_angle = radius / distance;
  b.cos_angle = std::sqrt(1.0 - b.sin_angle * b.sin_angle);
  return b;
}

Bound coneBound(const Eigen::Vector3d& direction, double angle_rad) {
  Bound b;
  b.always = angle_rad >= 0.5 * kPi;
  b.direction = direction;
  b.cos_angle = std::cos(angle_rad);
  b.sin_angle = std::sin(angle_rad);
  return b;
}

struct FrameGeometry {
  std::vector<PlaneCam> planes;
  std::vector<BoxCam> boxes;
  std::vector<SphereCam> spheres;
  std::vector<TunnelCam> tunnels;
  std::vector<LightCam> lights;
  std::vector<Bound> plane_bounds, box_bounds, sphere_bounds, tunnel_bounds, light_bounds;
  Vec3f sun;  // direction sunlight travels, camera frame
  float ambient = 0, sun_strength = 0;
};

// ---- intersections: one ray (dx, dy, dz) from the origin; distance or kInf ----------------

inline float hitPlane(const PlaneCam& p, float dx, float dy, float dz) {
  const float t = p.h / dot(p.n, dx, dy, dz);
  const float a = t * dot(p.e1, dx, dy, dz) - p.c1;
  const float b = t * dot(p.e2, dx, dy, dz) - p.c2;
  const bool hit = (t > kMinDistance) & (std::fabs(a) <= p.half1) & (std::fabs(b) <= p.half2);
  return hit ? t : kInf;
}

inline float hitBox(const BoxCam& q, float dx, float dy, float dz) {  // slab test
  float t_near = -kInf, t_far = kInf;
  for (int k = 0; k < 3; ++k) {
    const float inv = 1.0f / dot(q.axis[k], dx, dy, dz);
    const float t1 = (-q.s[k] - q.o[k]) * inv, t2 = (q.s[k] - q.o[k]) * inv;
    t_near = std::max(t_near, std::min(t1, t2));
    t_far = std::min(t_far, std::max(t1, t2));
  }
  const float t = t_near > kMinDistance ? t_near : t_far;  // from inside: the far wall
  return (t_far >= t_near) & (t > kMinDistance) ? t : kInf;
}

inline float hitSphere(const SphereCam& s, float dx, float dy, float dz) {
  const float b = dot(s.c, dx, dy, dz);
  const float disc = b * b - s.c2_minus_r2;
  const float root = std::sqrt(std::max(disc, 0.0f));
  const float t = b - root > kMinDistance ? b - root : b + root;
  return (disc >= 0.0f) & (t > kMinDistance) ? t : kInf;
}

inline float hitTunnel(const TunnelCam& c, float dx, float dy, float dz) {
  // |o_perp + t d_perp|^2 = r^2 with the axial coordinate s = ow + t dw in [0, length].
  const float dw = dot(c.w, dx, dy, dz);
  const float px = dx - dw * c.w.x, py = dy - dw * c.w.y, pz = dz - dw * c.w.z;
  const float ox = c.o.x - c.ow * c.w.x, oy = c.o.y - c.ow * c.w.y, oz = c.o.z - c.ow * c.w.z;
  const float A = px * px + py * py + pz * pz;
  const float B = ox * px + oy * py + oz * pz;
  const float C = ox * ox + oy * oy + oz * oz - c.r2;
  const float disc = B * B - A * C;
  const float root = std::sqrt(std::max(disc, 0.0f));
  const float t1 = (-B - root) / A, t2 = (-B + root) / A;
  const float s1 = c.ow + t1 * dw, s2 = c.ow + t2 * dw;
  const bool ok1 = (disc >= 0.0f) & (t1 > kMinDistance) & (s1 >= 0.0f) & (s1 <= c.length);
  const bool ok2 = (disc >= 0.0f) & (t2 > kMinDistance) & (s2 >= 0.0f) & (s2 <= c.length);
  return ok1 ? t1 : (ok2 ? t2 : kInf);
}

// ---- shading of a hit at distance t along (dx, dy, dz) -----------------------------------

inline Colour shadePlane(const PlaneCam& p, float t, float dx, float dy, float dz) {
  const float a = t * dot(p.e1, dx, dy, dz) - p.c1;
  const float b = t * dot(p.e2, dx, dy, dz) - p.c2;
  // Checker parity in floating point (0 or 1), so that the loop vectorises.
  const float cells = std::floor(a * p.inv_checker) + std::floor(b * p.inv_checker);
  const float odd = cells - 2.0f * std::floor(0.5f * cells);
  return {p.lit.r + odd * (p.lit_checker.r - p.lit.r), p.lit.g + odd * (p.lit_checker.g - p.lit.g),
          p.lit.b + odd * (p.lit_checker.b - p.lit.b)};
}

inline Colour shadeBox(const BoxCam& q, float t, float dx, float dy, float dz) {
  int face = 0;
  float best = -1.0f;
  for (int k = 0; k < 3; ++k) {  // the face is the axis where the hit is nearest the wall
    const float coordinate = q.o[k] + t * dot(q.axis[k], dx, dy, dz);
    const float r = std::fabs(coordinate) / q.s[k];
    if (r > best) {
      best = r;
      face = 2 * k + (coordinate < 0.0f ? 1 : 0);
    }
  }
  return q.face_lit[face];
}

struct Lighting {  // the frame's lights for shading, camera frame
  Vec3f sun;
  float ambient, sun_strength;
};

inline Colour shadeSphere(const SphereCam& s, const Lighting& g, float t, float dx, float dy, float dz) {
  const float nx = (t * dx - s.c.x) * s.inv_r, ny = (t * dy - s.c.y) * s.inv_r, nz = (t * dz - s.c.z) * s.inv_r;
  const float light = g.ambient + g.sun_strength * std::max(0.0f, -(nx * g.sun.x + ny * g.sun.y + nz * g.sun.z));
  return {s.rgb.r * light, s.rgb.g * light, s.rgb.b * light};
}

inline Colour shadeTunnel(const TunnelCam& c, const Lighting& g, float t, float dx, float dy, float dz) {
  const float s = c.ow + t * dot(c.w, dx, dy, dz);
  const float qx = c.o.x + t * dx - s * c.w.x, qy = c.o.y + t * dy - s * c.w.y, qz = c.o.z + t * dz - s * c.w.z;
  const bool inside = qx * dx + qy * dy + qz * dz > 0.0f;  // looking outward: the inner wall
  const float inv_r = 1.0f / std::sqrt(c.r2);
  const float facing = std::fabs(qx * g.sun.x + qy * g.sun.y + qz * g.sun.z) * inv_r;
  const float rings = std::floor(s * c.inv_ring);
  const float odd = rings - 2.0f * std::floor(0.5f * rings);
  const float light = (g.ambient + g.sun_strength * facing) * (inside ? 0.7f : 1.0f) * (1.0f - 0.25f * odd);
  const Rgb& base = inside ? c.inner_rgb : c.rgb;
  return {base.r * light, base.g * light, base.b * light};
}

// ---- culling: a tile's bounding cone against a primitive --------------------------------

struct Cone {  // a tile's rays lie within half_angle of axis (half_angle < 90 deg)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double half_angle = 0.0, cos_half = 1.0, sin_half = 0.0;
};

/// Two cones meet iff the angle between their axes is at most the sum of their angles:
/// cos(angle) >= cos(a + b) = cos a cos b - sin a sin b (both angles below 90 deg). An
/// infinite plane is met iff some ray of the cone points to its camera side.
bool coneMeetsBound(const Cone& cone, const Bound& b) {
  if (b.never) return false;
  if (b.half_space && !(cone.axis.dot(b.normal) > -cone.sin_half)) return false;
  if (b.always || !b.bounded) return true;
  return cone.axis.dot(b.direction) >= cone.cos_half * b.cos_angle - cone.sin_half * b.sin_angle;
}

}  // namespace

// ---- the renderer's private state --------------------------------------------------------

/// Every pixel's ray (tile-major, kN per tile) and each tile's bounding cone, for one camera.
/// Tiles are tile_width x tile_height pixels (kN in all): square 16 x 16 for the tightest
/// cones, or one row of 256 so that every tile has a single exposure time (rolling shutter).
struct RayTable {
  struct Tile {
    int x0, y0;
    bool any_valid = false;
    Cone cone;
  };
  int width = 0, height = 0, tiles_x = 0;
  int tile_width = 0, tile_height = 0;
  std::vector<Tile> tiles;
  std::vector<float> dx, dy, dz;  // unit rays in the camera frame
  std::vector<float> valid;       // 1 inside the field of view, else 0
};

struct Renderer::Impl {
  std::shared_ptr<const RayTable> rays;      // square tiles; shared by renderers of the same camera
  std::shared_ptr<const RayTable> row_rays;  // one row per tile, for a rolling shutter (else null)
  std::vector<float> noise_table;            // N(0, 1) samples
  FrameGeometry frame, query;
  std::vector<int> cand_planes, cand_boxes, cand_spheres, cand_tunnels, cand_lights;
  float dn_per_radiance = 255.0f, read_variance = 0.0f, shot_gain = 0.0f;

  // The camera's effects (camera_effects.hpp), each sized once at construction.
  CameraEffects effects;
  std::vector<float> pixel_gain;           // the effects' tiles: in the field x vignetting (empty: none)
  std::vector<float> accumulation;         // motion blur: the tiles' radiance, 3 x kN per tile
  std::vector<std::uint8_t> in_circle;     // auto-exposure: 1 in the field of view, image layout
  std::size_t in_circle_count = 0;
  double exposure_gain = 1.0;              // auto-exposure's g
  bool has_previous_frame = false;
  std::int64_t previous_frame_us = 0;
  double previous_mean_dn = 0.0;
  std::unique_ptr<JpegRoundTrip> jpeg;     // when jpeg_quality > 0

  const RayTable& effectRays() const { return row_rays ? *row_rays : *rays; }
};

namespace {

/// The two tile shapes of a RayTable.
enum class TileShape { kSquare, kRow };

RayTable buildRayTable(const visp::FisheyeCamera& camera, TileShape shape) {
  RayTable m;
  m.width = static_cast<int>(camera.intrinsics().width);
  m.height = static_cast<int>(camera.intrinsics().height);
  m.tile_width = shape == TileShape::kSquare ? Renderer::kTileSize : kN;
  m.tile_height = kN / m.tile_width;
  m.tiles_x = (m.width + m.tile_width - 1) / m.tile_width;
  const int tiles_y = (m.height + m.tile_height - 1) / m.tile_height;
  const std::size_t n = static_cast<std::size_t>(m.tiles_x) * tiles_y * kN;
  m.dx.assign(n, 0.0f);
  m.dy.assign(n, 0.0f);
  m.dz.assign(n, 0.0f);
  m.valid.assign(n, 0.0f);
  m.tiles.resize(static_cast<std::size_t>(m.tiles_x) * tiles_y);
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < m.tiles_x; ++tx) {
      const std::size_t index = static_cast<std::size_t>(ty) * m.tiles_x + tx;
      RayTable::Tile& tile = m.tiles[index];
      tile.x0 = tx * m.tile_width;
      tile.y0 = ty * m.tile_height;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int k = 0; k < kN; ++k) {
        const int u = tile.x0 + k % m.tile_width, v = tile.y0 + k / m.tile_width;
        Eigen::Vector3d ray;
        if (u >= m.width || v >= m.height || !camera.unproject(u, v, ray)) continue;
        const std::size_t i = index * kN + k;
        m.dx[i] = static_cast<float>(ray.x());
        m.dy[i] = static_cast<float>(ray.y());
        m.dz[i] = static_cast<float>(ray.z());
        m.valid[i] = 1.0f;
        sum += ray;
        tile.any_valid = true;
      }
      if (!tile.any_valid) continue;
      tile.cone.axis = sum.normalized();
      for (int k = 0; k < kN; ++k) {
        const std::size_t i = index * kN + k;
        if (m.valid[i] == 0.0f) continue;
        const Eigen::Vector3d ray(m.dx[i], m.dy[i], m.dz[i]);
        const double angle = std::acos(std::clamp(tile.cone.axis.dot(ray.normalized()), -1.0, 1.0));
        tile.cone.half_angle = std::max(tile.cone.half_angle, angle);
      }
      tile.cone.half_angle += kConeMargin;
      tile.cone.cos_half = std::cos(tile.cone.half_angle);
      tile.cone.sin_half = std::sin(tile.cone.half_angle);
    }
  }
  return m;
}

/// The ray table of `camera` in tiles of `shape`, computed once per process for each distinct
/// camera model and shape (a 640x480 table takes ~0.2 s of ViSP unprojections and 5 MB).
std::shared_ptr<const RayTable> rayTableFor(const visp::FisheyeCamera& camera, TileShape shape) {
  const KannalaBrandtCamera& c = camera.intrinsics();
  const std::array<double, 12> key{double(c.width), double(c.height), c.px, c.py, c.u0, c.v0, c.kb_coefficients[0],
                                   c.kb_coefficients[1], c.kb_coefficients[2], c.kb_coefficients[3], c.fov_deg,
                                   double(static_cast<int>(shape))};
  static std::mutex mutex;
  static std::vector<std::pair<std::array<double, 12>, std::shared_ptr<const RayTable>>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  for (const auto& entry : cache) {
    if (entry.first == key) return entry.second;
  }
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.emplace_back(key, std::make_shared<const RayTable>(buildRayTable(camera, shape)));
  return cache.back().second;
}

/// A rigid transform from Base into the frame of a camera (R_BaseCamera, p_BaseCamera_Base).
struct ToCamera {
  Eigen::Matrix3d R_CameraBase;
  Eigen::Vector3d p_BaseCamera_Base;
  Eigen::Vector3d point(const Eigen::Vector3d& p_Base) const { return R_CameraBase * (p_Base - p_BaseCamera_Base); }
  Eigen::Vector3d direction(const Eigen::Vector3d& d_Base) const { return R_CameraBase * d_Base; }
};

void planeInCamera(const RenderScene::Plane& s, const ToCamera& to, const RenderScene& scene, const Eigen::Vector3d& sun_C,
                   PlaneCam& p, Bound& b) {
  const Eigen::Vector3d p0 = to.point(s.point), n = to.direction(s.normal);
  const Eigen::Vector3d e1 = to.direction(s.axis1), e2 = to.direction(s.axis2);
  p.n = toFloat(n);
  p.e1 = toFloat(e1);
  p.e2 = toFloat(e2);
  p.h = static_cast<float>(n.dot(p0));
  p.c1 = static_cast<float>(e1.dot(p0));
  p.c2 = static_cast<float>(e2.dot(p0));
  p.half1 = static_cast<float>(s.half1);
  p.half2 = static_cast<float>(s.half2);
  p.inv_checker = s.checker_m > 0.0 ? static_cast<float>(1.0 / s.checker_m) : 0.0f;
  const double light = scene.ambient + scene.sun * std::abs(n.dot(sun_C));  // two-sided
  p.lit = scaled(s.rgb, light);
  p.lit_checker = scaled(s.checker_rgb, light);
  const bool infinite = !std::isfinite(s.half1) || !std::isfinite(s.half2);
  b = infinite ? Bound{} : sphereBound(p0, std::hypot(s.half1, s.half2));
  b.bounded = !infinite;
  b.half_space = true;
  b.normal = p.h >= 0.0f ? n : Eigen::Vector3d(-n);
}

void boxInCamera(const RenderScene::Box& s, const ToCamera& to, const RenderScene& scene, const Eigen::Vector3d& sun_C,
                 BoxCam& q, Bound& b) {
  const Eigen::Vector3d c = to.point(s.center);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d axis = to.direction(s.R_BaseBox.col(k));
    q.axis[k] = toFloat(axis);
    q.o[k] = static_cast<float>(-axis.dot(c));
    q.s[k] = static_cast<float>(s.half_size[k]);
    for (int side = 0; side < 2; ++side) {  // faces lit by the sun from outside only
      const double outward_dot_sun = (side == 0 ? 1.0 : -1.0) * axis.dot(sun_C);
      q.face_lit[2 * k + side] = scaled(s.rgb, scene.ambient + scene.sun * std::max(0.0, -outward_dot_sun));
    }
  }
  b = sphereBound(c, s.half_size.norm());
}

void sphereInCamera(const RenderScene::Sphere& s, const ToCamera& to, SphereCam& q, Bound& b) {
  const Eigen::Vector3d c = to.point(s.center);
  q.c = toFloat(c);
  q.c2_minus_r2 = static_cast<float>(c.squaredNorm() - s.radius * s.radius);
  q.inv_r = static_cast<float>(1.0 / s.radius);
  q.rgb = s.rgb;
  b = sphereBound(c, s.radius);
}

void tunnelInCamera(const RenderScene::Tunnel& s, const ToCamera& to, TunnelCam& q, Bound& b) {
  const Eigen::Vector3d o = -to.point(s.start), w = to.direction(s.axis);
  q.o = toFloat(o);
  q.w = toFloat(w);
  q.ow = static_cast<float>(o.dot(w));
  q.r2 = static_cast<float>(s.radius * s.radius);
  q.length = static_cast<float>(s.length);
  q.inv_ring = s.ring_m > 0.0 ? static_cast<float>(1.0 / s.ring_m) : 0.0f;
  q.rgb = s.rgb;
  q.inner_rgb = s.inner_rgb;
  b = sphereBound(-o + 0.5 * s.length * w, std::hypot(0.5 * s.length, s.radius));
}

/// A light blob: Gaussian in angle, the bulb's angular radius but at least blob_sigma_px at
/// the image centre; it ends (for culling) where it falls below 0.2 DN.
void lightInCamera(const RenderScene::Light& s, const ToCamera& to, double min_sigma_rad, LightCam& q, Bound& b) {
  const Eigen::Vector3d v = to.point(s.position);
  const double distance = std::max(v.norm(), 1e-6);
  q.dir = toFloat(v / distance);
  q.distance = static_cast<float>(distance);
  const double sigma = std::max(std::atan(s.radius / distance), min_sigma_rad);
  q.inv_two_sigma2 = static_cast<float>(1.0 / (2.0 * sigma * sigma));
  q.peak = scaled(s.rgb, s.intensity);
  const double peak_dn = 255.0 * s.intensity * std::max({s.rgb.r, s.rgb.g, s.rgb.b});
  b = coneBound(v / distance, sigma * std::sqrt(2.0 * std::log(std::max(peak_dn / 0.2, 1.0001))));
}

/// Moves the scene into the frame of a camera at p with orientation R (both in Base).
void buildFrameGeometry(const RenderScene& scene, const Eigen::Matrix3d& R_BaseCamera,
                        const Eigen::Vector3d& p_BaseCamera_Base, double px, FrameGeometry& g) {
  const ToCamera to{R_BaseCamera.transpose(), p_BaseCamera_Base};
  const Eigen::Vector3d sun_C = to.direction(scene.sun_direction_Base);
  g.sun = toFloat(sun_C);
  g.ambient = static_cast<float>(scene.ambient);
  g.sun_strength = static_cast<float>(scene.sun);
  for (std::size_t i = 0; i < scene.planes.size(); ++i) planeInCamera(scene.planes[i], to, scene, sun_C, g.planes[i], g.plane_bounds[i]);
  for (std::size_t i = 0; i < scene.boxes.size(); ++i) boxInCamera(scene.boxes[i], to, scene, sun_C, g.boxes[i], g.box_bounds[i]);
  for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
    sphereInCamera(scene.spheres[i], to, g.spheres[i], g.sphere_bounds[i]);
    g.sphere_bounds[i].never = scene.spheres[i].hidden;
  }
  for (std::size_t i = 0; i < scene.tunnels.size(); ++i) tunnelInCamera(scene.tunnels[i], to, g.tunnels[i], g.tunnel_bounds[i]);
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    lightInCamera(scene.lights[i], to, scene.blob_sigma_px / px, g.lights[i], g.light_bounds[i]);
    g.light_bounds[i].never = scene.lights[i].hidden;
  }
}

void sizeFrameGeometry(const RenderScene& scene, FrameGeometry& g) {
  g.planes.resize(scene.planes.size());
  g.plane_bounds.resize(scene.planes.size());
  g.boxes.resize(scene.boxes.size());
  g.box_bounds.resize(scene.boxes.size());
  g.spheres.resize(scene.spheres.size());
  g.sphere_bounds.resize(scene.spheres.size());
  g.tunnels.resize(scene.tunnels.size());
  g.tunnel_bounds.resize(scene.tunnels.size());
  g.lights.resize(scene.lights.size());
  g.light_bounds.resize(scene.lights.size());
}

// ---- per-tile kernels (vectorised loops over the tile's kN rays) -------------------------

struct TileBuffers {
  alignas(64) float depth[kN];
  alignas(64) int id[kN];
  alignas(64) float r[kN];
  alignas(64) float g[kN];
  alignas(64) float b[kN];
};

/// Depth test of one primitive over the tile's rays (`hit` holds the primitive by value, so
/// that nothing the loop writes can alias it and the loop vectorises).
template <typename Hit>
inline void intersectAll(int code, const float* __restrict dx, const float* __restrict dy,
                         const float* __restrict dz, TileBuffers& t, Hit hit) {
  float* __restrict depth = t.depth;
  int* __restrict id = t.id;
  for (int k = 0; k < kN; ++k) {
    const float d = hit(dx[k], dy[k], dz[k]);
    const bool nearer = d < depth[k];
    depth[k] = nearer ? d : depth[k];
    id[k] = nearer ? code : id[k];
  }
}

/// Colour of the pixels whose nearest surface is primitive `code` (none: nothing to do).
template <typename Shade>
inline void shadeAll(int code, const float* __restrict dx, const float* __restrict dy, const float* __restrict dz,
                     TileBuffers& t, Shade shade) {
  const float* __restrict depth = t.depth;
  const int* __restrict id = t.id;
  int present = 0;
  for (int k = 0; k < kN; ++k) present |= id[k] == code;
  if (!present) return;
  float* __restrict r = t.r;
  float* __restrict g = t.g;
  float* __restrict b = t.b;
  for (int k = 0; k < kN; ++k) {
    const Colour c = shade(depth[k], dx[k], dy[k], dz[k]);
    const bool mine = id[k] == code;
    r[k] = mine ? c.r : r[k];
    g[k] = mine ? c.g : g[k];
    b[k] = mine ? c.b : b[k];
  }
}

struct TileCodes {  // id of each primitive kind in TileBuffers::id: offset + index
  int boxes, spheres, tunnels;
};

VINE_RENDER_CLONES
void geometryAndShading(const FrameGeometry& g, const Renderer::Impl& m, const TileCodes& codes,
                        const Rgb& background, const float* dx, const float* dy, const float* dz,
                        TileBuffers& t) {
  for (int k = 0; k < kN; ++k) {
    t.depth[k] = kInf;
    t.id[k] = -1;
    t.r[k] = background.r;
    t.g[k] = background.g;
    t.b[k] = background.b;
  }
  for (int i : m.cand_planes) {
    const PlaneCam p = g.planes[i];
    intersectAll(i, dx, dy, dz, t, [p](float x, float y, float z) { return hitPlane(p, x, y, z); });
  }
  for (int i : m.cand_boxes) {
    const BoxCam q = g.boxes[i];
    intersectAll(codes.boxes + i, dx, dy, dz, t, [q](float x, float y, float z) { return hitBox(q, x, y, z); });
  }
  for (int i : m.cand_spheres) {
    const SphereCam s = g.spheres[i];
    intersectAll(codes.spheres + i, dx, dy, dz, t, [s](float x, float y, float z) { return hitSphere(s, x, y, z); });
  }
  for (int i : m.cand_tunnels) {
    const TunnelCam c = g.tunnels[i];
    intersectAll(codes.tunnels + i, dx, dy, dz, t, [c](float x, float y, float z) { return hitTunnel(c, x, y, z); });
  }
  for (int i : m.cand_planes) {
    const PlaneCam p = g.planes[i];
    shadeAll(i, dx, dy, dz, t, [p](float d, float x, float y, float z) { return shadePlane(p, d, x, y, z); });
  }
  for (int i : m.cand_boxes) {
    const BoxCam q = g.boxes[i];
    shadeAll(codes.boxes + i, dx, dy, dz, t, [q](float d, float x, float y, float z) { return shadeBox(q, d, x, y, z); });
  }
  for (int i : m.cand_spheres) {
    const SphereCam s = g.spheres[i];
    const Lighting light{g.sun, g.ambient, g.sun_strength};
    shadeAll(codes.spheres + i, dx, dy, dz, t, [s, light](float d, float x, float y, float z) { return shadeSphere(s, light, d, x, y, z); });
  }
  for (int i : m.cand_tunnels) {
    const TunnelCam c = g.tunnels[i];
    const Lighting light{g.sun, g.ambient, g.sun_strength};
    shadeAll(codes.tunnels + i, dx, dy, dz, t, [c, light](float d, float x, float y, float z) { return shadeTunnel(c, light, d, x, y, z); });
  }
}

/// Light blobs: Gaussian in the chord |d - l|, the small-angle distance between the ray and
/// the light's direction; only where nothing nearer than the light lies on the ray.
void addLights(const FrameGeometry& g, const std::vector<int>& lights, const float* dx, const float* dy,
               const float* dz, TileBuffers& t) {
  for (int i : lights) {
    const LightCam& l = g.lights[i];
    for (int k = 0; k < kN; ++k) {
      const float ex = dx[k] - l.dir.x, ey = dy[k] - l.dir.y, ez = dz[k] - l.dir.z;
      const float exponent = (ex * ex + ey * ey + ez * ez) * l.inv_two_sigma2;
      if (exponent > 40.0f || !(t.depth[k] > l.distance)) continue;
      const float w = std::exp(-exponent);
      t.r[k] += w * l.peak.r;
      t.g[k] += w * l.peak.g;
      t.b[k] += w * l.peak.b;
    }
  }
}

/// A tile's radiance: kN values per channel.
struct TileRadiance {
  const float *b, *g, *r;
};

/// Exposure: `dn` per unit radiance times each pixel's `gain` (0 outside the field of view,
/// the vignetting inside it); shot and read noise (table samples from a per-tile random
/// offset); 8-bit BGR.
VINE_RENDER_CLONES
void writeTile(const Renderer::Impl& m, const RayTable& rays, const RayTable::Tile& tile, const float* gain, float dn,
               const TileRadiance& t, std::uint64_t offsets, std::uint8_t* bgr) {
  const float* channel[3] = {t.b, t.g, t.r};
  alignas(64) float out[3][kN];
  for (int c = 0; c < 3; ++c) {
    // A run of kN table samples from a random start (never past the end: contiguous reads).
    const std::size_t start = static_cast<std::size_t>((offsets >> (16 * c)) & 0xFFFF) % (m.noise_table.size() - kN);
    const float* __restrict noise = m.noise_table.data() + start;
    const float* __restrict in = channel[c];
    for (int k = 0; k < kN; ++k) {
      const float signal = in[k] * gain[k] * dn;
      const float sigma = std::sqrt(m.read_variance + m.shot_gain * std::max(signal, 0.0f));
      out[c][k] = std::min(std::max(signal + sigma * noise[k], 0.0f), 255.0f) + 0.5f;
    }
  }
  // Locals: the byte stores below may alias anything the loop would otherwise reread.
  const int tile_width = rays.tile_width, image_width = rays.width;
  const int w = std::min(tile_width, image_width - tile.x0), h = std::min(rays.tile_height, rays.height - tile.y0);
  for (int row = 0; row < h; ++row) {
    std::uint8_t* dst = bgr + (static_cast<std::size_t>(tile.y0 + row) * image_width + tile.x0) * 3;
    for (int col = 0; col < w; ++col) {
      const int k = row * tile_width + col;
      dst[3 * col + 0] = static_cast<std::uint8_t>(out[0][k]);
      dst[3 * col + 1] = static_cast<std::uint8_t>(out[1][k]);
      dst[3 * col + 2] = static_cast<std::uint8_t>(out[2][k]);
    }
  }
}

void collectCandidates(const FrameGeometry& g, const Cone& cone, Renderer::Impl& m) {
  const auto collect = [&cone](const std::vector<Bound>& bounds, std::vector<int>& out) {
    out.clear();
    for (std::size_t i = 0; i < bounds.size(); ++i) {
      if (coneMeetsBound(cone, bounds[i])) out.push_back(static_cast<int>(i));
    }
  };
  collect(g.plane_bounds, m.cand_planes);
  collect(g.box_bounds, m.cand_boxes);
  collect(g.sphere_bounds, m.cand_spheres);
  collect(g.tunnel_bounds, m.cand_tunnels);
  collect(g.light_bounds, m.cand_lights);
}

TileCodes tileCodes(const RenderScene& scene) {
  return {static_cast<int>(scene.planes.size()), static_cast<int>(scene.planes.size() + scene.boxes.size()),
          static_cast<int>(scene.planes.size() + scene.boxes.size() + scene.spheres.size())};
}

/// The radiance of tile `index` seen through the frame geometry (m.frame).
void shadeTile(const RenderScene& scene, const TileCodes& codes, const RayTable& rays, std::size_t index,
               Renderer::Impl& m, TileBuffers& buffers) {
  const RayTable::Tile& tile = rays.tiles[index];
  const std::size_t first = index * kN;
  const float *dx = &rays.dx[first], *dy = &rays.dy[first], *dz = &rays.dz[first];
  if (tile.any_valid) {
    collectCandidates(m.frame, tile.cone, m);
  } else {
    for (std::vector<int>* v : {&m.cand_planes, &m.cand_boxes, &m.cand_spheres, &m.cand_tunnels, &m.cand_lights}) v->clear();
  }
  geometryAndShading(m.frame, m, codes, scene.background, dx, dy, dz, buffers);
  addLights(m.frame, m.cand_lights, dx, dy, dz, buffers);
}

/// Adds weight x the tile's radiance into `sum` (b, g, r: kN each), or sets it (`first`).
void accumulate(const TileBuffers& t, float weight, bool first, float* __restrict sum) {
  const float* channel[3] = {t.b, t.g, t.r};
  for (int c = 0; c < 3; ++c) {
    const float* __restrict in = channel[c];
    float* __restrict out = sum + c * kN;
    for (int k = 0; k < kN; ++k) out[k] = (first ? 0.0f : out[k]) + weight * in[k];
  }
}

/// When the rows of a frame are exposed (camera_effects.hpp): sample s of row r at
/// t_f - T_r + (r / H) T_r - T_e + (s + 1/2) T_e / N. All zero: every sample at t_f.
struct ExposureTimes {
  double frame_end_us = 0.0, readout_us = 0.0, exposure_us = 0.0;
  int rows = 1, samples = 1;
  double sampleUs(int row, int sample) const {
    return frame_end_us - readout_us + readout_us * row / rows - exposure_us + (sample + 0.5) * exposure_us / samples;
  }
};

/// Renders a frame exposed at `times` with the camera at poseAt(t_us) into bgr: the scene is
/// moved into the camera frame once per distinct sample time (once per frame for a global
/// shutter; once per row and sample for a rolling one), several samples are averaged per
/// pixel, then exposure and noise are applied once.
template <typename PoseAt>
void renderExposure(const RenderScene& scene, double px, const RayTable& rays, const ExposureTimes& times,
                    PoseAt poseAt, const float* gain, float dn, Renderer::Impl& m, RandomStream& noise,
                    std::uint8_t* bgr) {
  const TileCodes codes = tileCodes(scene);
  TileBuffers buffers;
  double built_us = std::numeric_limits<double>::quiet_NaN();
  for (int s = 0; s < times.samples; ++s) {
    for (std::size_t index = 0; index < rays.tiles.size(); ++index) {
      const RayTable::Tile& tile = rays.tiles[index];
      const double t_us = times.sampleUs(tile.y0, s);
      if (!(t_us == built_us)) {
        const CameraPose pose = poseAt(t_us);
        buildFrameGeometry(scene, pose.R_BaseCamera, pose.p_BaseCamera_Base, px, m.frame);
        built_us = t_us;
      }
      shadeTile(scene, codes, rays, index, m, buffers);
      if (times.samples == 1) {
        writeTile(m, rays, tile, gain + index * kN, dn, {buffers.b, buffers.g, buffers.r}, noise.nextU64(), bgr);
      } else {
        accumulate(buffers, 1.0f / static_cast<float>(times.samples), s == 0, &m.accumulation[index * 3 * kN]);
      }
    }
  }
  if (times.samples == 1) return;
  for (std::size_t index = 0; index < rays.tiles.size(); ++index) {
    const float* sum = &m.accumulation[index * 3 * kN];
    writeTile(m, rays, rays.tiles[index], gain + index * kN, dn, {sum, sum + kN, sum + 2 * kN}, noise.nextU64(), bgr);
  }
}

/// Vignetting (camera_effects.hpp) times the field of view, per pixel of `rays`' tiles.
std::vector<float> vignettedGains(const RayTable& rays, const KannalaBrandtCamera& c, double vignetting) {
  double corner_px = 0.0;
  for (const double u : {0.0, c.width - 1.0}) {
    for (const double v : {0.0, c.height - 1.0}) corner_px = std::max(corner_px, std::hypot(u - c.u0, v - c.v0));
  }
  const double a = 1.0 / std::sqrt(1.0 - vignetting) - 1.0;
  std::vector<float> gain(rays.valid.size());
  for (std::size_t index = 0; index < rays.tiles.size(); ++index) {
    const RayTable::Tile& tile = rays.tiles[index];
    for (int k = 0; k < kN; ++k) {
      const double u = tile.x0 + k % rays.tile_width, v = tile.y0 + k / rays.tile_width;
      const double rho2 = (std::pow(u - c.u0, 2) + std::pow(v - c.v0, 2)) / (corner_px * corner_px);
      const double falloff = 1.0 / std::pow(1.0 + a * rho2, 2);
      gain[index * kN + k] = rays.valid[index * kN + k] * static_cast<float>(falloff);
    }
  }
  return gain;
}

/// 1 for the pixels within the field of view, in image layout (row-major).
std::vector<std::uint8_t> fieldOfViewMask(const RayTable& rays) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(rays.width) * rays.height, 0);
  for (std::size_t index = 0; index < rays.tiles.size(); ++index) {
    const RayTable::Tile& tile = rays.tiles[index];
    for (int k = 0; k < kN; ++k) {
      const int u = tile.x0 + k % rays.tile_width, v = tile.y0 + k / rays.tile_width;
      if (u < rays.width && v < rays.height && rays.valid[index * kN + k] != 0.0f) {
        mask[static_cast<std::size_t>(v) * rays.width + u] = 1;
      }
    }
  }
  return mask;
}

/// The mean DN (over the three channels) of the pixels within the field of view.
double meanDnInField(const std::vector<std::uint8_t>& in_field, std::size_t count, const std::vector<std::uint8_t>& bgr) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < in_field.size(); ++i) {
    sum += in_field[i] * static_cast<std::uint32_t>(bgr[3 * i] + bgr[3 * i + 1] + bgr[3 * i + 2]);
  }
  return count > 0 ? static_cast<double>(sum) / (3.0 * static_cast<double>(count)) : 0.0;
}

// Auto-exposure's range of gains (the sensor's exposure times and analogue gains) and the
// darkest mean it trusts (below it, a black scene would ask for an unbounded gain).
constexpr double kMinExposureGain = 1.0 / 64.0, kMaxExposureGain = 64.0, kMinMeanDn = 0.5;

/// The first-order step of auto-exposure's gain to the frame at frame_us (camera_effects.hpp).
void updateExposureGain(Renderer::Impl& m, std::int64_t frame_us) {
  if (!m.effects.auto_exposure || !m.has_previous_frame) return;
  const double dt_s = std::max<double>(0.0, static_cast<double>(frame_us - m.previous_frame_us) * 1e-6);
  const double ideal = std::clamp(m.exposure_gain * m.effects.auto_exposure_target_dn / std::max(m.previous_mean_dn, kMinMeanDn),
                                  kMinExposureGain, kMaxExposureGain);
  m.exposure_gain = ideal + (m.exposure_gain - ideal) * std::exp(-dt_s / m.effects.auto_exposure_time_constant_s);
}

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& n) {
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (helper - helper.dot(n) * n).normalized();
}

}  // namespace

RenderScene makeRenderScene(const SceneSpec& spec, const std::vector<TargetSpec>& targets,
                            const BasePose& base_pose) {
  const Eigen::Matrix3d R_BaseWorld = base_pose.R_WorldBase.transpose();
  const auto pointToBase = [&](const Eigen::Vector3d& p_World) {
    return Eigen::Vector3d(R_BaseWorld * (p_World - base_pose.p_WorldBase_World));
  };
  RenderScene scene;
  scene.ambient = spec.ambient;
  scene.sun = spec.sun;
  scene.sun_direction_Base = R_BaseWorld * spec.sun_direction_world.normalized();
  scene.background = spec.background_rgb;
  scene.blob_sigma_px = spec.blob_sigma_px;
  for (const PlaneSpec& p : spec.planes) {
    const Eigen::Vector3d n = p.normal_world.normalized();
    Eigen::Vector3d a1 = p.axis_world - p.axis_world.dot(n) * n;
    a1 = a1.norm() > 1e-9 ? a1.normalized() : anyPerpendicular(n);
    scene.planes.push_back({pointToBase(p.point_world_m), R_BaseWorld * n, R_BaseWorld * a1,
                            R_BaseWorld * n.cross(a1), p.half_size_m[0], p.half_size_m[1], p.rgb,
                            p.checker_rgb, p.checker_m});
  }
  for (const BoxSpec& b : spec.boxes) {
    scene.boxes.push_back({pointToBase(b.center_world_m), R_BaseWorld * b.R_WorldBox, b.half_size_m, b.rgb});
  }
  for (const TunnelSpec& t : spec.tunnels) {
    const Eigen::Vector3d start = pointToBase(t.start_world_m), end = pointToBase(t.end_world_m);
    scene.tunnels.push_back({start, (end - start).normalized(), (end - start).norm(), t.radius_m, t.ring_m,
                             t.rgb, t.inner_rgb});
  }
  for (const LightSpec& l : spec.lights) {
    scene.lights.push_back({pointToBase(l.position_m), l.radius_m, l.intensity, l.rgb});
  }
  for (const MarkerSpec& s : spec.markers) scene.spheres.push_back({pointToBase(s.position_m), s.radius_m, s.rgb});
  for (const TargetSpec& t : targets) {  // targets are given in the base frame
    using Kind = RenderScene::TargetPrimitive::Kind;
    if (t.kind == TargetKind::kLight) {
      scene.targets.push_back({Kind::kLight, scene.lights.size()});
      scene.lights.push_back({t.position_m, t.light.radius_m, t.light.intensity, t.light.rgb});
    } else if (t.kind == TargetKind::kMarker) {
      scene.targets.push_back({Kind::kSphere, scene.spheres.size()});
      scene.spheres.push_back({t.position_m, t.marker.radius_m, t.marker.rgb});
    } else {
      scene.targets.push_back({Kind::kNone, 0});
    }
  }
  return scene;
}

Renderer::Renderer(const visp::FisheyeCamera& camera, RenderScene scene, const NoiseOptions& noise,
                   std::uint64_t noise_table_seed, const CameraEffects& effects)
    : camera_(camera), scene_(std::move(scene)), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.rays = rayTableFor(camera_, TileShape::kSquare);
  setUpEffects(effects);
  sizeFrameGeometry(scene_, m.frame);
  sizeFrameGeometry(scene_, m.query);
  const std::size_t primitives = scene_.planes.size() + scene_.boxes.size() + scene_.spheres.size() +
                                 scene_.tunnels.size() + scene_.lights.size();
  for (std::vector<int>* v : {&m.cand_planes, &m.cand_boxes, &m.cand_spheres, &m.cand_tunnels, &m.cand_lights}) {
    v->reserve(primitives);
  }
  RandomStream table_stream(noise_table_seed);
  m.noise_table.resize(std::size_t{1} << kNoiseTableBits);
  for (float& sample : m.noise_table) sample = static_cast<float>(table_stream.normal());
  m.dn_per_radiance = static_cast<float>(255.0 * camera_.intrinsics().exposure);
  m.read_variance = static_cast<float>(noise.camera_read_dn * noise.camera_read_dn);
  m.shot_gain = static_cast<float>(noise.camera_shot_dn);
}

Renderer::~Renderer() = default;

void Renderer::setUpEffects(const CameraEffects& effects) {
  Impl& m = *impl_;
  effects.validate(1.0 / camera_.intrinsics().rate_hz);
  m.effects = effects;
  if (effects.rollingShutter()) m.row_rays = rayTableFor(camera_, TileShape::kRow);
  const RayTable& rays = m.effectRays();
  if (effects.vignetting > 0.0) m.pixel_gain = vignettedGains(rays, camera_.intrinsics(), effects.vignetting);
  if (effects.motionBlur()) m.accumulation.resize(rays.tiles.size() * 3 * kN);
  if (effects.auto_exposure) {
    m.in_circle = fieldOfViewMask(rays);
    m.in_circle_count = static_cast<std::size_t>(std::count(m.in_circle.begin(), m.in_circle.end(), 1));
  }
  if (effects.jpeg_quality > 0) m.jpeg = std::make_unique<JpegRoundTrip>(rays.width, rays.height, effects.jpeg_quality);
}

void Renderer::render(const Eigen::Matrix3d& R_BaseCamera, const Eigen::Vector3d& p_BaseCamera_Base,
                      RandomStream& noise, std::vector<std::uint8_t>& bgr) {
  Impl& m = *impl_;
  const RayTable& rays = *m.rays;
  bgr.resize(static_cast<std::size_t>(rays.width) * rays.height * 3);
  const CameraPose pose{R_BaseCamera, p_BaseCamera_Base};
  renderExposure(scene_, camera_.intrinsics().px, rays, ExposureTimes{}, [&pose](double) { return pose; },
                 rays.valid.data(), m.dn_per_radiance, m, noise, bgr.data());
}

void Renderer::render(const CameraPoseHistory& poses, std::int64_t frame_us, RandomStream& noise,
                      std::vector<std::uint8_t>& bgr) {
  Impl& m = *impl_;
  const CameraEffects& e = m.effects;
  const RayTable& rays = m.effectRays();
  bgr.resize(static_cast<std::size_t>(rays.width) * rays.height * 3);
  updateExposureGain(m, frame_us);
  const ExposureTimes times{static_cast<double>(frame_us), e.rolling_shutter_readout_s * 1e6, e.exposure_s * 1e6,
                            rays.height, e.motion_blur_samples};
  const float* gain = m.pixel_gain.empty() ? rays.valid.data() : m.pixel_gain.data();
  const float dn = m.dn_per_radiance * static_cast<float>(m.exposure_gain);
  renderExposure(scene_, camera_.intrinsics().px, rays, times, [&poses](double t_us) { return poses.at(t_us); }, gain, dn,
                 m, noise, bgr.data());
  if (e.auto_exposure) {
    m.previous_mean_dn = meanDnInField(m.in_circle, m.in_circle_count, bgr);
    m.previous_frame_us = frame_us;
    m.has_previous_frame = true;
  }
  if (m.jpeg) m.jpeg->apply(bgr);
}

double Renderer::exposureGain() const { return impl_->exposure_gain; }

const CameraEffects& Renderer::effects() const { return impl_->effects; }

double Renderer::castRay(const Eigen::Vector3d& origin_Base, const Eigen::Vector3d& direction_Base) {
  Impl& m = *impl_;
  buildFrameGeometry(scene_, Eigen::Matrix3d::Identity(), origin_Base, camera_.intrinsics().px, m.query);
  const Eigen::Vector3d d = direction_Base.normalized();
  const float dx = static_cast<float>(d.x()), dy = static_cast<float>(d.y()), dz = static_cast<float>(d.z());
  float nearest = kInf;
  for (const PlaneCam& p : m.query.planes) nearest = std::min(nearest, hitPlane(p, dx, dy, dz));
  for (const BoxCam& q : m.query.boxes) nearest = std::min(nearest, hitBox(q, dx, dy, dz));
  for (std::size_t i = 0; i < m.query.spheres.size(); ++i) {
    if (!scene_.spheres[i].hidden) nearest = std::min(nearest, hitSphere(m.query.spheres[i], dx, dy, dz));
  }
  for (const TunnelCam& c : m.query.tunnels) nearest = std::min(nearest, hitTunnel(c, dx, dy, dz));
  return nearest;
}

std::size_t Renderer::validPixelCount() const {
  const std::vector<float>& valid = impl_->rays->valid;
  return static_cast<std::size_t>(std::count(valid.begin(), valid.end(), 1.0f));
}

void Renderer::setTargetHidden(std::size_t index, bool hidden) {
  VINE_DEMAND(index < scene_.targets.size());
  const RenderScene::TargetPrimitive& t = scene_.targets[index];
  using Kind = RenderScene::TargetPrimitive::Kind;
  if (t.kind == Kind::kLight) scene_.lights[t.index].hidden = hidden;
  if (t.kind == Kind::kSphere) scene_.spheres[t.index].hidden = hidden;
}

}  // namespace vine::sim
