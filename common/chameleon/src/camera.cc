#include "swarmtrack/chameleon/camera.h"

#include <cmath>

namespace swarmtrack::chameleon {

Mat3 RotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}

Mat3 RotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}

Mat3 RotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Mat3 WorldFromPrimed() {
  // Exact entries: cos(pi) computed in floating point leaves 1.2e-16 residues in the off-diagonal.
  Mat3 r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return r;
}

bool CameraIntrinsics::IsValid(std::string* why) const {
  auto fail = [why](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!std::isfinite(sensor_width_m) || sensor_width_m <= 0) return fail("sensor_width_m must be finite and > 0");
  if (!std::isfinite(sensor_height_m) || sensor_height_m <= 0) return fail("sensor_height_m must be finite and > 0");
  if (n_pix_w <= 0) return fail("n_pix_w must be > 0");
  if (n_pix_h <= 0) return fail("n_pix_h must be > 0");
  if (!std::isfinite(focal_m) || focal_m <= 0) return fail("focal_m must be finite and > 0");
  if (!std::isfinite(skew)) return fail("skew must be finite");
  if (!std::isfinite(u0_pix)) return fail("u0_pix must be finite");
  if (!std::isfinite(v0_pix)) return fail("v0_pix must be finite");
  return true;
}

Mat3 CameraIntrinsics::Matrix() const {
  const double fw = FocalWidthPix(), fh = FocalHeightPix();
  Mat3 a;
  a << fw, skew * fw, u0_pix, 0, fh, v0_pix, 0, 0, 1;
  return a;
}

CameraIntrinsics CameraIntrinsics::WithFocal(double focal) {
  CameraIntrinsics c;
  c.focal_m = focal;
  return c;
}

core::Status Project(const CameraIntrinsics& cam, const Vec3& p_c, Eigen::Vector2d* uv) {
  if (!(p_c.z() > 0.0)) return Fail(ErrorCode::kBehindCamera, "point not in front of the camera (z_c <= 0)");
  const Vec3 h = cam.Matrix() * p_c;
  *uv = Eigen::Vector2d(h.x() / h.z(), h.y() / h.z());
  return core::Status::Ok();
}

Vec3 BackProject(const CameraIntrinsics& cam, const Eigen::Vector2d& uv) {
  // A is upper triangular with A(2,2) = 1, so the inverse is explicit; this keeps m'_z = 1
  // exactly instead of up to round-off from a general solve.
  const double fw = cam.FocalWidthPix(), fh = cam.FocalHeightPix();
  const double y = (uv.y() - cam.v0_pix) / fh;
  const double x = (uv.x() - cam.u0_pix - cam.skew * fw * y) / fw;
  return Vec3(x, y, 1.0);
}

Vec3 BackProjectUnit(const CameraIntrinsics& cam, const Eigen::Vector2d& uv) {
  return BackProject(cam, uv).normalized();
}

double BodyYaw(const Mat3& r) { return std::atan2(r(1, 0), r(0, 0)); }

}  // namespace swarmtrack::chameleon
