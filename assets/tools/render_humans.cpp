// csrd_render_humans: debug views of the shipped humans, to look at them.
//
//   csrd_render_humans [out_prefix=/tmp/humans_] [identity=-1]
//
// Writes <out_prefix><base>.png per base humanoid: standing front / left side / back /
// three-quarter, then walking side views at phases 0, .25, .5, .75 and a head turn,
// with an orthographic z-buffer rasteriser (Lambert shading, stripes/checks from UVs).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "assets/appearance.h"
#include "assets/human_model.h"
#include "assets/posed_human.h"

namespace {

using csrd::Vec3;

// Linear albedo to 8-bit sRGB.
uint8_t to_srgb8(double c) {
  c = std::clamp(c, 0.0, 1.0);
  const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(s * 255));
}

// Orthographic view from heading `view_yaw_deg` (direction from the person to the
// viewer, body frame), pixels_per_m, centred on (cx, ground at cy).
void render(cv::Mat& img, const csrd::PosedHuman& h, double view_yaw_deg, double ppm, int cx,
            int ground_y, bool draw_joints) {
  const double a = csrd::deg_to_rad(view_yaw_deg);
  const Vec3 to_viewer(std::cos(a), std::sin(a), 0);
  const Vec3 right = (-to_viewer).cross(Vec3::UnitZ());
  cv::Mat depth(img.rows, img.cols, CV_64F, cv::Scalar(-1e9));
  const auto& m = h.mesh;
  const Vec3 light = (to_viewer + Vec3(0, 0, 0.6) + 0.4 * right).normalized();
  auto project = [&](const Vec3& p) {
    return Eigen::Vector3d(cx + ppm * p.dot(right), ground_y - ppm * p.z(), p.dot(to_viewer));
  };
  for (size_t t = 0; t < m.num_triangles(); ++t) {
    Eigen::Vector3d s[3];
    for (int k = 0; k < 3; ++k) s[k] = project(m.positions[m.indices[3 * t + k]].cast<double>());
    const int x0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].x(), s[1].x(), s[2].x()}))));
    const int x1 = std::min(img.cols - 1,
                            static_cast<int>(std::ceil(std::max({s[0].x(), s[1].x(), s[2].x()}))));
    const int y0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].y(), s[1].y(), s[2].y()}))));
    const int y1 = std::min(img.rows - 1,
                            static_cast<int>(std::ceil(std::max({s[0].y(), s[1].y(), s[2].y()}))));
    const double area = (s[1].x() - s[0].x()) * (s[2].y() - s[0].y()) -
                        (s[2].x() - s[0].x()) * (s[1].y() - s[0].y());
    if (std::abs(area) < 1e-12) continue;
    const csrd::Material& mat = m.materials[m.triangle_material[t]];
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 =
            ((s[1].x() - px) * (s[2].y() - py) - (s[2].x() - px) * (s[1].y() - py)) / area;
        const double w1 =
            ((s[2].x() - px) * (s[0].y() - py) - (s[0].x() - px) * (s[2].y() - py)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * s[0].z() + w1 * s[1].z() + w2 * s[2].z();
        if (z <= depth.at<double>(y, x)) continue;
        depth.at<double>(y, x) = z;
        const uint32_t* id = &m.indices[3 * t];
        Vec3 n =
            (w0 * m.normals[id[0]] + w1 * m.normals[id[1]] + w2 * m.normals[id[2]]).cast<double>();
        n.normalize();
        if (n.dot(to_viewer) < 0) n = -n;  // back faces (hair inside) lit like front
        const Eigen::Vector2f uv = w0 * m.uvs[id[0]] + w1 * m.uvs[id[1]] + w2 * m.uvs[id[2]];
        Eigen::Vector3f albedo = mat.albedo;
        const double sc = mat.pattern_scale;
        if (mat.pattern == csrd::Pattern::kStripes &&
            static_cast<long>(std::floor(uv.y() * sc)) % 2) {
          albedo = mat.albedo2;
        } else if (mat.pattern == csrd::Pattern::kChecks &&
                   (static_cast<long>(std::floor(uv.x() * sc)) +
                    static_cast<long>(std::floor(uv.y() * sc))) %
                       2) {
          albedo = mat.albedo2;
        } else if (mat.pattern == csrd::Pattern::kDenim &&
                   static_cast<long>(std::floor((uv.x() + uv.y()) * sc)) % 3 == 0) {
          albedo = 0.5f * (mat.albedo + mat.albedo2);
        }
        const double shade = 0.25 + 0.75 * std::max(0.0, n.dot(light));
        img.at<cv::Vec3b>(y, x) =
            cv::Vec3b(to_srgb8(albedo.z() * shade), to_srgb8(albedo.y() * shade),
                      to_srgb8(albedo.x() * shade));
      }
    }
  }
  if (draw_joints) {
    for (int c = 0; c < csrd::kNumCocoJoints; ++c) {
      const auto p = project(h.coco_joints[c]);
      const cv::Scalar col = c <= csrd::kRightEar ? cv::Scalar(0, 255, 255)
                             : (c % 2 == 1)       ? cv::Scalar(0, 200, 0)  // left joints green
                                                  : cv::Scalar(0, 0, 255);       // right joints red
      cv::circle(img, cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())), 2, col, -1);
    }
    const auto e = project(h.eye_point);
    cv::circle(img, cv::Point(static_cast<int>(e.x()), static_cast<int>(e.y())), 2,
               cv::Scalar(255, 0, 255), -1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string prefix = argc > 1 ? argv[1] : "/tmp/humans_";
  const int identity = argc > 2 ? std::stoi(argv[2]) : -1;
  const auto models = csrd::load_shipped_humans();
  csrd::AppearanceModel appearances(csrd::AppearanceConfig{});
  for (size_t b = 0; b < models.size(); ++b) {
    csrd::Appearance look =
        appearances.appearance(identity >= 0 ? identity : static_cast<int>(3 + b));
    if (identity < 0) look.has_hat = false, look.has_bag = false;
    const int panel_w = 260, panel_h = 470, cols = 5;
    cv::Mat img(panel_h * 2, panel_w * cols, CV_8UC3, cv::Scalar(235, 235, 235));
    const double ppm = 230;
    const int ground = panel_h - 20;
    csrd::BodyShape shape{1.75, 0.0};
    const double yaws[5] = {0, 90, 180, 35, -90};
    for (int i = 0; i < 5; ++i) {
      csrd::GaitState g;
      csrd::Appearance a = look;
      if (i == 3) a.has_hat = true, a.has_bag = true;
      if (i == 4) g.head_yaw_deg = 40, g.head_pitch_deg = -15;
      const auto h = csrd::pose_human(models[b], shape, g, a);
      render(img, h, yaws[i], ppm, panel_w * i + panel_w / 2, ground, true);
    }
    for (int i = 0; i < 5; ++i) {
      csrd::GaitState g;
      g.walking = true;
      g.phase = i * 0.2;
      csrd::Appearance a = look;
      if (i == 4) a.has_bag = true;
      const auto h = csrd::pose_human(models[b], shape, g, a);
      render(img, h, i == 4 ? 0 : 90, ppm, panel_w * i + panel_w / 2, panel_h + ground, true);
    }
    const std::string path = prefix + models[b].name() + ".png";
    cv::imwrite(path, img);
    std::cout << "wrote " << path << " (rest height " << models[b].rest_height_m() << " m)\n";
  }
  return 0;
}
