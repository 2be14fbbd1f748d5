// Grasp quality: hull metrics on polytopes with known answers, epsilon against a support-function
// minimisation that never calls qhull, flat grasps, bad input, and the GWS's invariances.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "core/common/error.h"
#include "core/eval/grasp_quality.h"

namespace geomatch {
namespace {

constexpr double kRel = 0.01;  // the 1% the independent checks must agree within

// h(x / |x|) with h(u) = max_j u.w_j, the support function of the rows' hull.
double Support(const Eigen::MatrixXd& w, const Eigen::VectorXd& x) {
  return (w * x.normalized()).maxCoeff();
}

// Nelder–Mead (reflect 1, expand 2, contract 1/2, shrink 1/2) on x -> h(x / |x|).
Eigen::VectorXd NelderMead(const Eigen::MatrixXd& w, const Eigen::VectorXd& x0, double step,
                           int iterations) {
  const int d = static_cast<int>(x0.size());
  std::vector<Eigen::VectorXd> s(d + 1, x0);
  for (int i = 0; i < d; ++i) s[i + 1][i] += step;
  std::vector<double> f(d + 1);
  for (int i = 0; i <= d; ++i) f[i] = Support(w, s[i]);
  std::vector<int> order(d + 1);
  for (int it = 0; it < iterations; ++it) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
    const int best = order[0], worst = order[d], second = order[d - 1];
    Eigen::VectorXd c = Eigen::VectorXd::Zero(d);
    for (int i = 0; i < d; ++i) c += s[order[i]] / d;
    const Eigen::VectorXd xr = 2 * c - s[worst];
    const double fr = Support(w, xr);
    if (fr < f[best]) {
      const Eigen::VectorXd xe = 3 * c - 2 * s[worst];
      const double fe = Support(w, xe);
      s[worst] = fe < fr ? xe : xr;
      f[worst] = std::min(fe, fr);
    } else if (fr < f[second]) {
      s[worst] = xr, f[worst] = fr;
    } else {
      const Eigen::VectorXd xc = 0.5 * (c + s[worst]);
      const double fc = Support(w, xc);
      if (fc < f[worst]) {
        s[worst] = xc, f[worst] = fc;
      } else {
        for (int i = 0; i <= d; ++i) {
          if (i == best) continue;
          s[i] = 0.5 * (s[i] + s[best]);
          f[i] = Support(w, s[i]);
        }
      }
    }
  }
  return s[std::min_element(f.begin(), f.end()) - f.begin()];
}

// min over unit u of max_j u.w_j: for a hull holding the origin, the distance from the origin to
// its boundary. Dense random directions, then Nelder–Mead restarts with shrinking steps from the
// best few. It is an upper bound wherever it stops, so it can only err by being too large.
double SupportMinimum(const Eigen::MatrixXd& w, int samples = 20000) {
  const int d = static_cast<int>(w.cols());
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  Eigen::MatrixXd u(d, samples);
  for (int k = 0; k < u.size(); ++k) u.data()[k] = gauss(rng);
  u.colwise().normalize();
  const Eigen::RowVectorXd h = (w * u).colwise().maxCoeff();
  std::vector<int> idx(samples);
  std::iota(idx.begin(), idx.end(), 0);
  constexpr int kStarts = 8;
  std::partial_sort(idx.begin(), idx.begin() + kStarts, idx.end(),
                    [&](int a, int b) { return h[a] < h[b]; });
  double best = h[idx[0]];
  for (int k = 0; k < kStarts; ++k) {
    Eigen::VectorXd x = u.col(idx[k]);
    for (double step : {0.1, 0.02, 0.004, 0.0008, 0.0002}) {
      x = NelderMead(w, x, step, 150 * d).normalized();
    }
    best = std::min(best, Support(w, x));
  }
  return best;
}

Eigen::MatrixXd Hypercube(int d, double half) {
  Eigen::MatrixXd p(1 << d, d);
  for (int i = 0; i < (1 << d); ++i) {
    for (int k = 0; k < d; ++k) p(i, k) = (i >> k & 1) ? half : -half;
  }
  return p;
}

Eigen::MatrixXd CrossPolytope(int d) {
  Eigen::MatrixXd p(2 * d, d);
  p << Eigen::MatrixXd::Identity(d, d), -Eigen::MatrixXd::Identity(d, d);
  return p;
}

// Six contacts at centre +- r along the axes, pushing inwards.
std::vector<QualityContact> SphereContacts(double r, const Eigen::Vector3d& centre) {
  std::vector<QualityContact> out;
  for (int k = 0; k < 3; ++k) {
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector3d axis = sign * Eigen::Vector3d::Unit(k);
      out.push_back({centre + r * axis, -axis});
    }
  }
  return out;
}

// One contact on each face of a cube of half-side a about `centre`, none at a face centre.
std::vector<QualityContact> CubeContacts(double a, const Eigen::Vector3d& centre) {
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> spots = {
      {{1, 0.3, -0.2}, {-1, 0, 0}},  {{-1, -0.25, 0.1}, {1, 0, 0}}, {{0.15, 1, 0.35}, {0, -1, 0}},
      {{-0.3, -1, -0.1}, {0, 1, 0}}, {{0.2, -0.4, 1}, {0, 0, -1}},  {{-0.1, 0.25, -1}, {0, 0, 1}}};
  std::vector<QualityContact> out;
  for (const auto& [p, n] : spots) out.push_back({centre + a * p, n});
  return out;
}

QualityOptions Options(double mu, int edges, double scale, const Eigen::Vector3d& centre) {
  QualityOptions o;
  o.friction = mu;
  o.cone_edges = edges;
  o.torque_scale = scale;
  o.centre = centre;
  return o;
}

TEST(HullMetrics, UnitCubeWithInteriorPoints) {
  Eigen::MatrixXd p(8 + 20, 3);
  p.topRows(8) = Hypercube(3, 0.5);
  p.bottomRows(20) = 0.4 * Eigen::MatrixXd::Random(20, 3);  // inside: must change nothing
  const HullMetrics m = OriginHullMetrics(p);
  EXPECT_EQ(m.rank, 3);
  EXPECT_NEAR(m.offset_min, 0.5, 0.5 * kRel);
  EXPECT_NEAR(m.volume, 1.0, kRel);
  EXPECT_TRUE(m.note.empty()) << m.note;
}

TEST(HullMetrics, CrossPolytopes) {
  const HullMetrics m3 = OriginHullMetrics(CrossPolytope(3));
  EXPECT_NEAR(m3.offset_min, 1 / std::sqrt(3.0), kRel / std::sqrt(3.0));
  EXPECT_NEAR(m3.volume, 4.0 / 3, 4.0 / 3 * kRel);
  const HullMetrics m6 = OriginHullMetrics(CrossPolytope(6));
  EXPECT_EQ(m6.rank, 6);
  EXPECT_NEAR(m6.offset_min, 1 / std::sqrt(6.0), kRel / std::sqrt(6.0));
  EXPECT_NEAR(m6.volume, 64.0 / 720, 64.0 / 720 * kRel);
}

TEST(HullMetrics, Hypercube6D) {
  const HullMetrics m = OriginHullMetrics(Hypercube(6, 1.0));
  EXPECT_EQ(m.rank, 6);
  EXPECT_NEAR(m.offset_min, 1.0, kRel);
  EXPECT_NEAR(m.volume, 64.0, 64 * kRel);
}

// A random simplex about its centroid: volume |det| / 6! and each facet's distance 1 / |n| with
// n.x = 1 through its six vertices, all by linear algebra.
TEST(HullMetrics, RandomSimplex6DMatchesLinearAlgebra) {
  std::srand(3);
  Eigen::MatrixXd v = Eigen::MatrixXd::Random(7, 6);
  v = v.rowwise() - v.colwise().mean();
  Eigen::MatrixXd edges = v.bottomRows(6).rowwise() - v.row(0);
  const double volume = std::abs(edges.determinant()) / 720;
  double nearest = 1e9;
  for (int skip = 0; skip < 7; ++skip) {
    Eigen::MatrixXd facet(6, 6);
    for (int i = 0, r = 0; i < 7; ++i) {
      if (i != skip) facet.row(r++) = v.row(i);
    }
    const Eigen::VectorXd n = facet.fullPivLu().solve(Eigen::VectorXd::Ones(6));
    nearest = std::min(nearest, 1 / n.norm());
  }
  const HullMetrics m = OriginHullMetrics(v);
  EXPECT_NEAR(m.volume, volume, volume * kRel);
  EXPECT_NEAR(m.offset_min, nearest, nearest * kRel);
}

TEST(HullMetrics, OriginOutsideOrOnTheBoundaryGivesZeroOffset) {
  const Eigen::MatrixXd shifted = Hypercube(3, 0.5).array() + 1.5;  // [1, 2]^3
  const HullMetrics out = OriginHullMetrics(shifted);
  EXPECT_EQ(out.rank, 3);
  EXPECT_EQ(out.offset_min, 0);
  EXPECT_NEAR(out.volume, 1.0, kRel);
  EXPECT_FALSE(out.note.empty());
  const Eigen::MatrixXd corner = Hypercube(3, 0.5).array() + 0.5;  // [0, 1]^3: origin a vertex
  EXPECT_EQ(OriginHullMetrics(corner).offset_min, 0);
}

TEST(HullMetrics, FlatSetsGiveZerosWithoutReachingQhull) {
  Eigen::MatrixXd square = Hypercube(3, 0.5);
  square.col(2).setZero();  // the plane z = 0, origin in the square
  const HullMetrics m = OriginHullMetrics(square);
  EXPECT_EQ(m.rank, 2);
  EXPECT_EQ(m.offset_min, 0);
  EXPECT_EQ(m.volume, 0);
  EXPECT_FALSE(m.note.empty());
  // 40 points of a 5-D subspace of R^6, with rounding in every coordinate.
  const Eigen::MatrixXd basis = Eigen::MatrixXd::Random(5, 6);
  const HullMetrics m6 = OriginHullMetrics(Eigen::MatrixXd::Random(40, 5) * basis);
  EXPECT_EQ(m6.rank, 5);
  EXPECT_EQ(m6.volume, 0);
  EXPECT_EQ(OriginHullMetrics(Eigen::MatrixXd::Ones(1, 4)).rank, 0);
  EXPECT_EQ(OriginHullMetrics(Eigen::MatrixXd(0, 3)).rank, 0);
}

TEST(HullMetrics, BadInputThrows) {
  Eigen::MatrixXd p = CrossPolytope(3);
  p(2, 1) = std::nan("");
  EXPECT_THROW(OriginHullMetrics(p), Error);
  EXPECT_THROW(OriginHullMetrics(Eigen::MatrixXd::Ones(4, 1)), Error);
}

// The independent minimiser itself, on inradii known in closed form.
TEST(HullMetrics, SupportMinimumFindsKnownInradii) {
  EXPECT_NEAR(SupportMinimum(CrossPolytope(6)), 1 / std::sqrt(6.0), kRel / std::sqrt(6.0));
  EXPECT_NEAR(SupportMinimum(Hypercube(6, 1.0)), 1.0, kRel);
  EXPECT_NEAR(SupportMinimum(CrossPolytope(3)), 1 / std::sqrt(3.0), kRel / std::sqrt(3.0));
}

TEST(GraspQuality, EdgeWrenchesAreTheLinearisedCone) {
  const Eigen::Vector3d p(0.01, 0.02, -0.03), centre(0, 0.01, 0), n(0, 0, -1);
  const QualityOptions o = Options(0.5, 8, 0.05, centre);
  const Eigen::MatrixXd w = ContactWrenches({{p, 2 * n}}, o);  // the normal is normalised
  ASSERT_EQ(w.rows(), 8);
  Eigen::Vector3d tangential_sum = Eigen::Vector3d::Zero();
  for (int j = 0; j < 8; ++j) {
    const Eigen::Vector3d f = w.row(j).head<3>();
    EXPECT_NEAR(f.dot(n), 1, 1e-12);
    EXPECT_NEAR((f - n).norm(), 0.5, 1e-12);
    const Eigen::Vector3d next = w.row((j + 1) % 8).head<3>();
    EXPECT_NEAR(std::acos((f - n).dot(next - n) / 0.25), 2 * M_PI / 8, 1e-9);
    EXPECT_LT((Eigen::Vector3d(w.row(j).tail<3>()) - (p - centre).cross(f) / 0.05).norm(), 1e-12);
    tangential_sum += f - n;
  }
  EXPECT_LT(tangential_sum.norm(), 1e-12);
  const Eigen::MatrixXd w0 = ContactWrenches({{p, n}}, Options(0, 8, 0.05, centre));
  ASSERT_EQ(w0.rows(), 1);  // frictionless: the normal alone
  EXPECT_LT((Eigen::Vector3d(w0.row(0).head<3>()) - n).norm(), 1e-15);
}

TEST(GraspQuality, SixSphereContactsMatchSupportFunction) {
  const Eigen::Vector3d centre(0.2, -0.1, 0.05);
  const double r = 0.05;
  const QualityOptions o = Options(0.5, 8, r, centre);
  const auto contacts = SphereContacts(r, centre);
  const GraspQuality q = ComputeGraspQuality(contacts, o);
  const double expected = SupportMinimum(ContactWrenches(contacts, o));
  EXPECT_EQ(q.rank, 6);
  EXPECT_EQ(q.contacts, 6);
  EXPECT_GT(q.volume, 0);
  EXPECT_TRUE(q.note.empty()) << q.note;
  EXPECT_NEAR(q.epsilon, expected, expected * kRel);
}

TEST(GraspQuality, OffCentreCubeContactsMatchSupportFunction) {
  const Eigen::Vector3d centre(0.1, -0.2, 0.3);
  const double a = 0.04;
  for (const auto& [mu, edges] : {std::pair{0.3, 6}, std::pair{1.0, 4}, std::pair{10.0, 8}}) {
    const QualityOptions o = Options(mu, edges, a * std::sqrt(3.0), centre);
    const auto contacts = CubeContacts(a, centre);
    const GraspQuality q = ComputeGraspQuality(contacts, o);
    const double expected = SupportMinimum(ContactWrenches(contacts, o));
    EXPECT_GT(expected, 0) << "mu " << mu;
    EXPECT_NEAR(q.epsilon, expected, expected * kRel) << "mu " << mu << ", " << edges << " edges";
  }
}

TEST(GraspQuality, TwoOppositeContactsAreFlat) {
  const double r = 0.05;
  const std::vector<QualityContact> pinch = {{{r, 0, 0}, {-1, 0, 0}}, {{-r, 0, 0}, {1, 0, 0}}};
  const GraspQuality q = ComputeGraspQuality(pinch, Options(0.5, 8, r, Eigen::Vector3d::Zero()));
  EXPECT_EQ(q.rank, 5);  // no torque about the line through the two contacts
  EXPECT_EQ(q.epsilon, 0);
  EXPECT_EQ(q.volume, 0);
  EXPECT_FALSE(q.note.empty());
}

TEST(GraspQuality, FrictionlessContactsOnASphereHaveNoTorque) {
  const Eigen::Vector3d centre(0.3, 0.1, -0.2);
  const double r = 0.07;
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  std::vector<QualityContact> contacts;
  for (int i = 0; i < 9; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    contacts.push_back({centre + r * d, -d});  // normals through the centre: torques round to ~0
  }
  const GraspQuality q = ComputeGraspQuality(contacts, Options(0, 8, r, centre));
  EXPECT_EQ(q.rank, 3);
  EXPECT_EQ(q.epsilon, 0);
  EXPECT_EQ(q.volume, 0);
  EXPECT_FALSE(q.note.empty());
}

TEST(GraspQuality, SolidHullWithoutForceClosure) {
  // All six contacts on the upper half push down: the hull has volume but misses the origin.
  std::vector<QualityContact> contacts;
  for (int i = 0; i < 6; ++i) {
    const double a = 2 * M_PI * i / 6;
    const Eigen::Vector3d d(0.6 * std::cos(a), 0.6 * std::sin(a), 0.8);
    contacts.push_back({0.05 * d, -d});
  }
  const GraspQuality q =
      ComputeGraspQuality(contacts, Options(0.2, 8, 0.05, Eigen::Vector3d::Zero()));
  EXPECT_EQ(q.rank, 6);
  EXPECT_GT(q.volume, 0);
  EXPECT_EQ(q.epsilon, 0);
  EXPECT_NE(q.note.find("force closure"), std::string::npos) << q.note;
}

TEST(GraspQuality, NoContactsAndBadInput) {
  const QualityOptions o = Options(0.5, 8, 0.05, Eigen::Vector3d::Zero());
  const GraspQuality none = ComputeGraspQuality({}, o);
  EXPECT_EQ(none.epsilon, 0);
  EXPECT_EQ(none.contacts, 0);
  EXPECT_FALSE(none.note.empty());
  const auto good = SphereContacts(0.05, Eigen::Vector3d::Zero());
  auto nan_point = good;
  nan_point[2].point.x() = std::nan("");
  EXPECT_THROW(ComputeGraspQuality(nan_point, o), Error);
  auto zero_normal = good;
  zero_normal[1].normal.setZero();
  EXPECT_THROW(ComputeGraspQuality(zero_normal, o), Error);
  for (double scale : {0.0, -0.05, std::nan("")}) {
    EXPECT_THROW(ComputeGraspQuality(good, Options(0.5, 8, scale, Eigen::Vector3d::Zero())), Error);
  }
  EXPECT_THROW(ComputeGraspQuality(good, Options(-0.1, 8, 0.05, Eigen::Vector3d::Zero())), Error);
  EXPECT_THROW(ComputeGraspQuality(good, Options(0.5, 2, 0.05, Eigen::Vector3d::Zero())), Error);
  EXPECT_NE(DescribeConventions(o).find("union"), std::string::npos);
}

TEST(GraspQuality, ContactOrderDoesNotMatter) {
  const Eigen::Vector3d centre(0.1, -0.2, 0.3);
  const QualityOptions o = Options(0.3, 6, 0.04 * std::sqrt(3.0), centre);
  auto contacts = CubeContacts(0.04, centre);
  const GraspQuality q = ComputeGraspQuality(contacts, o);
  ASSERT_GT(q.epsilon, 0);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    std::shuffle(contacts.begin(), contacts.end(), rng);
    const GraspQuality shuffled = ComputeGraspQuality(contacts, o);
    EXPECT_NEAR(shuffled.epsilon, q.epsilon, 1e-9 * q.epsilon);
    EXPECT_NEAR(shuffled.volume, q.volume, 1e-9 * q.volume);
  }
}

// Frictionless contacts, four per face of a cube of half-side a about `centre`, at (+-b, +-b)
// from each face's centre: the forces are the six axes, whose hull has inradius 1 / sqrt(3), and
// the torques of each face surround zero, so for a short torque scale a pure force limits epsilon.
std::vector<QualityContact> CubeFaceQuads(double a, double b, const Eigen::Vector3d& centre) {
  std::vector<QualityContact> out;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      for (double u : {b, -b}) {
        for (double v : {b, -b}) {
          Eigen::Vector3d p = Eigen::Vector3d::Zero();
          p[axis] = sign * a, p[(axis + 1) % 3] = u, p[(axis + 2) % 3] = v;
          out.push_back({centre + p, -sign * Eigen::Vector3d::Unit(axis)});
        }
      }
    }
  }
  return out;
}

// Torques are (p - c) x f / L: a larger L shrinks the three torque axes of the hull by that
// factor, so the volume falls by its cube and epsilon stays within [eps / k, eps]; epsilon is
// unchanged by a smaller L when a pure force limits it, and scales as 1 / k when a torque does.
TEST(GraspQuality, TorqueScaleActsAsExpected) {
  const Eigen::Vector3d centre(0.02, 0.01, -0.03);
  const double r = 0.05;
  const auto contacts = SphereContacts(r, centre);
  auto quality = [&](double scale) {
    return ComputeGraspQuality(contacts, Options(0.5, 8, scale, centre));
  };
  const GraspQuality base = quality(r), doubled = quality(2 * r);
  EXPECT_NEAR(doubled.volume, base.volume / 8, 1e-6 * base.volume);
  EXPECT_GE(doubled.epsilon, base.epsilon / 2 - 1e-12);
  EXPECT_LE(doubled.epsilon, base.epsilon + 1e-12);

  // At L = 20 r the sphere grasp is torque-limited: epsilon is the torque rows' own inradius.
  const Eigen::MatrixXd w = ContactWrenches(contacts, Options(0.5, 8, r, centre));
  const double torque_limit = SupportMinimum(w.rightCols(3)) / 20;
  const double torque_eps = quality(20 * r).epsilon;
  EXPECT_NEAR(torque_eps, torque_limit, torque_limit * kRel);
  EXPECT_NEAR(quality(40 * r).epsilon, torque_eps / 2, 1e-6 * torque_eps);

  const double a = 0.04;
  const auto quads = CubeFaceQuads(a, a / 2, centre);
  const double force_eps = ComputeGraspQuality(quads, Options(0, 8, a / 4, centre)).epsilon;
  EXPECT_NEAR(force_eps, 1 / std::sqrt(3.0), kRel / std::sqrt(3.0));
  const double shorter = ComputeGraspQuality(quads, Options(0, 8, a / 8, centre)).epsilon;
  EXPECT_NEAR(shorter, force_eps, 1e-6 * force_eps);
}

TEST(GraspQuality, AddingContactsNeverLowersEpsilonOrVolume) {
  const Eigen::Vector3d centre(0.1, -0.2, 0.3);
  const double a = 0.04;
  const QualityOptions o = Options(0.3, 6, a * std::sqrt(3.0), centre);
  const auto cube = CubeContacts(a, centre);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> spot(-0.9, 0.9);
  std::uniform_int_distribution<int> face(0, 5);
  std::vector<QualityContact> grown(cube.begin(), cube.begin() + 2);  // flat to begin with
  GraspQuality last = ComputeGraspQuality(grown, o);
  for (int i = 0; i < 16; ++i) {
    QualityContact c;
    if (i < 4) {
      c = cube[2 + i];
    } else {
      const int f = face(rng), axis = f / 2;
      const double sign = f % 2 ? -1 : 1;
      Eigen::Vector3d p(spot(rng), spot(rng), spot(rng));
      p[axis] = sign;
      c = {centre + a * p, -sign * Eigen::Vector3d::Unit(axis)};
    }
    grown.push_back(c);
    const GraspQuality next = ComputeGraspQuality(grown, o);
    EXPECT_GE(next.epsilon, last.epsilon - 1e-12) << "after contact " << grown.size();
    EXPECT_GE(next.volume, last.volume * (1 - 1e-9)) << "after contact " << grown.size();
    last = next;
  }
  EXPECT_GT(last.epsilon, 0);
}

}  // namespace
}  // namespace geomatch
