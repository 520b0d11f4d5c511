// Seeded random grasps for the quality tests: several families, from generic to highly
// symmetric (axis-aligned normals, antipodal pairs, regular polygons, mu = 0).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/common/eigen_types.h"
#include "core/quality/contact_wrenches.h"

namespace graspd::testing {

struct RandomGrasp {
  std::vector<Vec3> contacts;
  std::vector<Vec3> normals;
  FrictionModel model;
  int family = 0;
};

inline constexpr int kGraspFamilies = 6;

class RandomGraspGenerator {
 public:
  explicit RandomGraspGenerator(unsigned seed) : rng_(seed) {}

  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int UniformInt(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  Vec3 UnitVector() {
    std::normal_distribution<double> g;
    Vec3 v(g(rng_), g(rng_), g(rng_));
    while (v.norm() < 1e-3) v = Vec3(g(rng_), g(rng_), g(rng_));
    return v.normalized();
  }

  // m contacts, k cone edges; the rest of the model is random.
  RandomGrasp Next(int m, int k) {
    RandomGrasp g;
    g.family = UniformInt(0, kGraspFamilies - 1);
    g.model.cone_edges = k;
    g.model.mu = Uniform(0.0, 1.5);
    if (UniformInt(0, 19) == 0) g.model.mu = 0.0;
    g.model.torque_scale = Uniform(0.5, 2.0);
    g.model.center_of_mass = Vec3::Zero();
    if (UniformInt(0, 3) != 0) g.model.center_of_mass = 0.3 * Uniform(0, 1) * UnitVector();
    switch (g.family) {
      case 0:  // sphere, inward normals with noise: often force-closed
        for (int i = 0; i < m; ++i) {
          const Vec3 p = UnitVector();
          g.contacts.push_back(p);
          g.normals.push_back((-p + Uniform(0, 0.5) * UnitVector()).normalized());
        }
        break;
      case 1:  // cube faces, axis-aligned inward normals
        for (int i = 0; i < m; ++i) {
          const int axis = UniformInt(0, 2);
          const double side = UniformInt(0, 1) ? 1.0 : -1.0;
          Vec3 p(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1));
          if (UniformInt(0, 2) == 0)
            p = Vec3(std::round(p.x()), std::round(p.y()), std::round(p.z())) * 0.5;
          p[axis] = side;
          g.contacts.push_back(p);
          g.normals.push_back(-side * Vec3::Unit(axis));
        }
        break;
      case 2:  // arbitrary positions and normals: mostly not force-closed
        for (int i = 0; i < m; ++i) {
          g.contacts.push_back(Vec3(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1)));
          g.normals.push_back(UnitVector());
        }
        break;
      case 3: {  // regular polygon in a random plane, normals towards its centre
        const Vec3 axis = UnitVector();
        const Vec3 u = axis.unitOrthogonal();
        const Vec3 v = axis.cross(u);
        const double tilt = Uniform(-0.3, 0.3);
        for (int i = 0; i < m; ++i) {
          const double t = 2.0 * std::numbers::pi * i / m;
          const Vec3 p = std::cos(t) * u + std::sin(t) * v;
          g.contacts.push_back(p);
          g.normals.push_back((-p + tilt * axis).normalized());
        }
        g.model.center_of_mass = Vec3::Zero();
        break;
      }
      case 4:  // antipodal pairs (plus extra contacts), exactly opposite normals
        for (int i = 0; i < m; ++i) {
          if (i % 2 == 1) {
            g.contacts.push_back(-g.contacts.back());
            g.normals.push_back(-g.normals.back());
          } else {
            const Vec3 p = UnitVector();
            g.contacts.push_back(p);
            g.normals.push_back(-p);
          }
        }
        break;
      default: {  // axis-aligned sphere points: normals along axes and diagonals
        for (int i = 0; i < m; ++i) {
          Vec3 p(UniformInt(-1, 1), UniformInt(-1, 1), UniformInt(-1, 1));
          if (p.isZero()) p = Vec3::UnitZ();
          p.normalize();
          g.contacts.push_back(p);
          g.normals.push_back(-p);
        }
        break;
      }
    }
    return g;
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace graspd::testing
