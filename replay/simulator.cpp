#include "simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <ostream>
#include <stdexcept>

namespace cplslam::replay {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Angle of heading index h (0: +x, 1: +y, 2: -x, 3: -y), in (-pi, pi].
double heading_angle(int h) {
  switch (((h % 4) + 4) % 4) {
    case 0: return 0.0;
    case 1: return kPi / 2;
    case 2: return kPi;
    default: return -kPi / 2;
  }
}

// (x, y) expressed in the frame of heading h, i.e. rotated by -h * 90 degrees (exact).
void rotate_into(int h, double x, double y, double& bx, double& by) {
  switch (((h % 4) + 4) % 4) {
    case 0: bx = x; by = y; break;
    case 1: bx = y; by = -x; break;
    case 2: bx = -x; by = -y; break;
    default: bx = -y; by = x; break;
  }
}

double wrap_angle(double a) {
  a = std::remainder(a, 2 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2 * kPi;
  return a;
}

const int kDx[4] = {1, 0, -1, 0};
const int kDy[4] = {0, 1, 0, -1};

std::string format_double(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string world_name(World world) { return world == World::City ? "city" : "tree"; }

World parse_world(const std::string& name) {
  if (name == "city") return World::City;
  if (name == "tree") return World::Tree;
  throw std::invalid_argument("unknown world '" + name + "' (expected city or tree)");
}

SimulatorConfig SimulatorConfig::defaults(World world) {
  SimulatorConfig c;
  c.world = world;
  if (world == World::City) {
    c.num_poses = 3000;
    c.num_landmarks = 0;
    c.p_loop = 0.1;
    c.p_landmark = 0.0;
    c.sigma_t = 0.15;
    c.sigma_r = 0.05 * kPi;
    c.sigma_l = 0.05;
  } else {
    c.num_poses = 5000;
    c.num_landmarks = 250;
    c.p_loop = 0.0;
    c.p_landmark = 0.2;
    c.sigma_t = 0.05;
    c.sigma_r = 0.015 * kPi;
    c.sigma_l = 0.05;
  }
  return c;
}

// ---------------------------------------------------------------- samplers

double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);  // 2^-53
}

double standard_normal(std::mt19937_64& rng) {
  // Marsaglia's polar method; the second variate of each pair is discarded so
  // that every call consumes the generator independently of earlier calls.
  for (;;) {
    const double u = 2.0 * uniform01(rng) - 1.0;
    const double v = 2.0 * uniform01(rng) - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

Complex complex_normal(std::mt19937_64& rng, double mean_square) {
  const double sd = std::sqrt(mean_square / 2.0);  // per component
  const double re = sd * standard_normal(rng);
  const double im = sd * standard_normal(rng);
  return {re, im};
}

double von_mises(std::mt19937_64& rng, double k) {
  if (!(k >= 0.0) || !std::isfinite(k)) throw std::invalid_argument("von_mises: bad concentration");
  if (k < 1e-12) return wrap_angle(kPi * (2.0 * uniform01(rng) - 1.0));
  if (k > 1e10) return wrap_angle(standard_normal(rng) / std::sqrt(k));  // error O(1/k)
  // Best & Fisher (1979): wrapped-Cauchy envelope, acceptance in two tests.
  const double a = 1.0 + std::sqrt(1.0 + 4.0 * k * k);
  const double b = (a - std::sqrt(2.0 * a)) / (2.0 * k);
  const double r = (1.0 + b * b) / (2.0 * b);
  double f = 0.0;
  for (;;) {
    const double u1 = uniform01(rng);
    const double z = std::cos(kPi * u1);
    f = (1.0 + r * z) / (r + z);
    const double c = k * (r - f);
    const double u2 = uniform01(rng);
    if (c * (2.0 - c) - u2 > 0.0) break;
    if (u2 > 0.0 && std::log(c / u2) + 1.0 - c >= 0.0) break;
    if (u2 == 0.0) break;
  }
  const double u3 = uniform01(rng);
  const double t = std::acos(std::clamp(f, -1.0, 1.0));
  return wrap_angle(u3 > 0.5 ? t : -t);
}

double angular_mean_square(double k) {
  if (k <= 0.0) return kPi * kPi / 3.0;
  // E[t^2] = int t^2 w(t) / int w(t) over [0, L], w(t) = exp(k (cos t - 1)) =
  // exp(-2 k sin^2(t/2)) (no cancellation); beyond 14 standard deviations
  // w < e^-98 is negligible. Composite Simpson rule.
  const double L = std::min(kPi, 14.0 / std::sqrt(k));
  const int n = 4000;
  const double h = L / n;
  double num = 0.0, den = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double t = i * h;
    const double s = std::sin(t / 2.0);
    const double w = std::exp(-2.0 * k * s * s);
    const double c = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    num += c * t * t * w;
    den += c * w;
  }
  return num / den;
}

double von_mises_concentration_for_rmse(double sigma) {
  const double limit = kPi / std::sqrt(3.0);
  if (!(sigma > 0.0) || !(sigma < limit))
    throw std::invalid_argument("sigma_R must be in (0, pi/sqrt(3)) = (0, " + format_double(limit) +
                                ") rad, got " + format_double(sigma));
  const double target = sigma * sigma;
  double lo = std::log(1e-12), hi = std::log(1e16);  // in log k
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (angular_mean_square(std::exp(mid)) > target) lo = mid; else hi = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

// ---------------------------------------------------------------- config

void validate(const SimulatorConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("simulator: " + m); };
  if (c.grid_size < 1 || c.grid_size > 100000) fail("grid size must be in [1, 100000]");
  if (!(c.cell_size > 0.0) || !std::isfinite(c.cell_size)) fail("cell size must be positive");
  if (c.num_poses < 1) fail("need at least one pose (n >= 1)");
  const double squares = static_cast<double>(c.grid_size) * c.grid_size;
  if (static_cast<double>(c.num_landmarks) > squares)
    fail("n' = " + std::to_string(c.num_landmarks) + " trees do not fit in " +
         std::to_string(c.grid_size) + "^2 squares");
  if (!(c.p_loop >= 0.0 && c.p_loop <= 1.0)) fail("p_C must be in [0, 1]");
  if (!(c.p_landmark >= 0.0 && c.p_landmark <= 1.0)) fail("p_L must be in [0, 1]");
  if (!(c.landmark_range >= 0.0) || !std::isfinite(c.landmark_range)) fail("landmark range must be >= 0");
  auto positive = [&](const std::optional<double>& w, double sigma, const char* wn, const char* sn) {
    if (w) {
      if (!(*w > 0.0) || !std::isfinite(*w)) fail(std::string(wn) + " must be positive and finite");
    } else if (!(sigma > 0.0) || !std::isfinite(sigma)) {
      fail(std::string(sn) + " must be positive and finite");
    }
  };
  positive(c.tau, c.sigma_t, "tau", "sigma_t");
  positive(c.kappa, c.sigma_r, "kappa", "sigma_R");
  positive(c.nu, c.sigma_l, "nu", "sigma_l");
  if (!c.kappa && !(c.sigma_r < kPi / std::sqrt(3.0)))
    fail("sigma_R must be < pi/sqrt(3) (the RMSE of a uniform angle)");
}

NoiseWeights weights_of(const SimulatorConfig& c) {
  validate(c);
  NoiseWeights w;
  w.tau = c.tau ? *c.tau : 1.0 / (c.sigma_t * c.sigma_t);
  w.nu = c.nu ? *c.nu : 1.0 / (c.sigma_l * c.sigma_l);
  w.kappa = c.kappa ? *c.kappa : 0.5 * von_mises_concentration_for_rmse(c.sigma_r);
  return w;
}

std::array<double, 6> pose_information(const NoiseWeights& w) {
  return {w.tau, 0.0, 0.0, w.tau, 0.0, w.kappa / 2.0};
}

std::array<double, 3> landmark_information(const NoiseWeights& w) { return {w.nu, 0.0, w.nu}; }

// ---------------------------------------------------------------- simulation

SimulatedDataset simulate(const SimulatorConfig& config) {
  SimulatedDataset d;
  d.config = config;
  d.weights = weights_of(config);
  const NoiseWeights& w = d.weights;
  const int G = config.grid_size;
  const double cell = config.cell_size;
  std::mt19937_64 rng(config.seed);

  // Trees: distinct squares by a partial Fisher-Yates shuffle of square indices.
  const std::size_t num_squares = static_cast<std::size_t>(G) * static_cast<std::size_t>(G);
  std::vector<long> tree_at(config.num_landmarks > 0 ? num_squares : 0, -1);
  if (config.num_landmarks > 0) {
    std::vector<std::size_t> squares(num_squares);
    for (std::size_t i = 0; i < num_squares; ++i) squares[i] = i;
    for (std::size_t t = 0; t < config.num_landmarks; ++t) {
      const std::size_t remaining = num_squares - t;
      std::size_t pick = t + static_cast<std::size_t>(uniform01(rng) * static_cast<double>(remaining));
      if (pick >= num_squares) pick = num_squares - 1;
      std::swap(squares[t], squares[pick]);
      const std::size_t sq = squares[t];
      const long si = static_cast<long>(sq % static_cast<std::size_t>(G));
      const long sj = static_cast<long>(sq / static_cast<std::size_t>(G));
      tree_at[sq] = static_cast<long>(t);
      d.landmarks.push_back({(static_cast<double>(si) + 0.5) * cell, (static_cast<double>(sj) + 0.5) * cell});
    }
    d.landmark_seen.assign(config.num_landmarks, false);
  }

  // Visits per node, for loop closures.
  const std::size_t num_nodes = static_cast<std::size_t>(G + 1) * static_cast<std::size_t>(G + 1);
  std::vector<std::vector<std::size_t>> visits(config.p_loop > 0.0 ? num_nodes : 0);
  auto node_index = [G](long x, long y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(G + 1) + static_cast<std::size_t>(x);
  };
  auto inside = [G](long x, long y) { return x >= 0 && y >= 0 && x <= G && y <= G; };

  const double k_vm = 2.0 * w.kappa;  // von Mises concentration of the angle noise
  auto noisy_pose = [&](std::size_t from, std::size_t to, double tx, double ty, double tth) {
    const Complex e = complex_normal(rng, 1.0 / w.tau);
    const double t = von_mises(rng, k_vm);
    PoseMeasurement m;
    m.from = static_cast<PoseId>(from);
    m.to = static_cast<PoseId>(to);
    m.dx = tx + e.real();
    m.dy = ty + e.imag();
    m.dtheta = wrap_angle(tth + t);
    m.kappa = w.kappa;
    m.tau = w.tau;
    return m;
  };

  std::vector<long> xs, ys;
  std::vector<int> hs;
  xs.reserve(config.num_poses);
  ys.reserve(config.num_poses);
  hs.reserve(config.num_poses);
  long x = 0, y = 0;
  int h = 0;
  const long range_cells = static_cast<long>(std::ceil(config.landmark_range / cell)) + 1;

  for (std::size_t k = 0; k < config.num_poses; ++k) {
    if (k > 0) {
      // Move one cell along the current heading, then choose the next heading.
      x += kDx[h];
      y += kDy[h];
      const int options[3] = {h, (h + 1) % 4, (h + 3) % 4};
      int valid[3];
      int nvalid = 0;
      for (int o : options)
        if (inside(x + kDx[o], y + kDy[o])) valid[nvalid++] = o;
      const double u = uniform01(rng);
      if (nvalid == 0) {
        h = (h + 2) % 4;
      } else {
        int pick = static_cast<int>(u * nvalid);
        if (pick >= nvalid) pick = nvalid - 1;
        h = valid[pick];
      }
    }
    xs.push_back(x);
    ys.push_back(y);
    hs.push_back(h);
    d.poses.push_back({static_cast<double>(x) * cell, static_cast<double>(y) * cell, heading_angle(h)});

    if (k > 0) {
      // Odometry k-1 -> k.
      const std::size_t j = k - 1;
      double bx, by;
      rotate_into(hs[j], static_cast<double>(x - xs[j]) * cell, static_cast<double>(y - ys[j]) * cell, bx, by);
      d.pose_measurements.push_back(noisy_pose(j, k, bx, by, heading_angle(h - hs[j])));
      ++d.num_odometry;
    }
    if (config.p_loop > 0.0) {
      std::vector<std::size_t>& here = visits[node_index(x, y)];
      for (std::size_t j : here) {
        if (j + 1 >= k) continue;
        if (uniform01(rng) < config.p_loop) {
          // Same place: zero true translation, rotation by the heading difference.
          d.pose_measurements.push_back(noisy_pose(j, k, 0.0, 0.0, heading_angle(h - hs[j])));
          ++d.num_loop_closures;
        }
      }
      here.push_back(k);
    }
    if (config.num_landmarks > 0 && config.p_landmark > 0.0) {
      // Trees in the squares around the node, ascending tree id.
      std::vector<long> near;
      for (long sj = y - range_cells; sj < y + range_cells; ++sj) {
        for (long si = x - range_cells; si < x + range_cells; ++si) {
          if (si < 0 || sj < 0 || si >= G || sj >= G) continue;
          const long t = tree_at[static_cast<std::size_t>(sj) * static_cast<std::size_t>(G) + static_cast<std::size_t>(si)];
          if (t < 0) continue;
          const double ddx = (static_cast<double>(si) + 0.5 - static_cast<double>(x)) * cell;
          const double ddy = (static_cast<double>(sj) + 0.5 - static_cast<double>(y)) * cell;
          if (std::hypot(ddx, ddy) <= config.landmark_range * (1.0 + 1e-12)) near.push_back(t);
        }
      }
      std::sort(near.begin(), near.end());
      for (long t : near) {
        if (!(uniform01(rng) < config.p_landmark)) continue;
        const Point2& p = d.landmarks[static_cast<std::size_t>(t)];
        double bx, by;
        rotate_into(h, p.x - static_cast<double>(x) * cell, p.y - static_cast<double>(y) * cell, bx, by);
        const Complex e = complex_normal(rng, 1.0 / w.nu);
        LandmarkMeasurement m;
        m.pose = static_cast<PoseId>(k);
        m.landmark = static_cast<LandmarkId>(t);
        m.dx = bx + e.real();
        m.dy = by + e.imag();
        m.nu = w.nu;
        d.landmark_measurements.push_back(m);
        d.landmark_seen[static_cast<std::size_t>(t)] = true;
      }
    }
  }
  return d;
}

// ---------------------------------------------------------------- output

void write_g2o(std::ostream& out, const SimulatedDataset& d) {
  const SimulatorConfig& c = d.config;
  out << "# cplslam-replay simulator: world=" << world_name(c.world) << " seed=" << c.seed
      << " n=" << c.num_poses << " n'=" << c.num_landmarks << " grid=" << c.grid_size
      << " cell=" << format_double(c.cell_size) << "\n";
  out << "# p_C=" << format_double(c.p_loop) << " p_L=" << format_double(c.p_landmark)
      << " range=" << format_double(c.landmark_range) << " sigma_t=" << format_double(c.sigma_t)
      << " sigma_R=" << format_double(c.sigma_r) << " sigma_l=" << format_double(c.sigma_l) << "\n";
  out << "# weights (Eq. 10): kappa=" << format_double(d.weights.kappa)
      << " tau=" << format_double(d.weights.tau) << " nu=" << format_double(d.weights.nu)
      << "; I_pose = diag(tau, tau, kappa/2), I_landmark = diag(nu, nu)\n";
  out << "# " << d.num_odometry << " odometry, " << d.num_loop_closures << " loop closures, "
      << d.landmark_measurements.size() << " landmark sightings\n";
  const std::array<double, 6> ip = pose_information(d.weights);
  const std::array<double, 3> il = landmark_information(d.weights);
  std::string pose_info, lm_info;
  for (double v : ip) pose_info += " " + format_double(v);
  for (double v : il) lm_info += " " + format_double(v);
  // Interleave in generation (online) order: a step's pose edges, then its sightings.
  std::size_t li = 0;
  const auto& lms = d.landmark_measurements;
  auto flush_landmarks_upto = [&](PoseId pose) {
    while (li < lms.size() && lms[li].pose <= pose) {
      const LandmarkMeasurement& m = lms[li++];
      out << "LANDMARK2 " << m.pose << " " << m.landmark << " " << format_double(m.dx) << " "
          << format_double(m.dy) << lm_info << "\n";
    }
  };
  for (const PoseMeasurement& m : d.pose_measurements) {
    flush_landmarks_upto(m.to - 1);
    out << "EDGE_SE2 " << m.from << " " << m.to << " " << format_double(m.dx) << " "
        << format_double(m.dy) << " " << format_double(m.dtheta) << pose_info << "\n";
  }
  flush_landmarks_upto(std::numeric_limits<PoseId>::max());
}

void write_tum(std::ostream& out, const SimulatedDataset& d) {
  out << "# timestamp(pose id) tx ty tz qx qy qz qw\n";
  for (std::size_t i = 0; i < d.poses.size(); ++i) {
    const Pose2& p = d.poses[i];
    out << i << " " << format_double(p.x) << " " << format_double(p.y) << " 0 0 0 "
        << format_double(std::sin(p.theta / 2)) << " " << format_double(std::cos(p.theta / 2)) << "\n";
  }
}

void write_landmarks(std::ostream& out, const SimulatedDataset& d) {
  out << "# landmark_id x y seen\n";
  for (std::size_t i = 0; i < d.landmarks.size(); ++i)
    out << i << " " << format_double(d.landmarks[i].x) << " " << format_double(d.landmarks[i].y) << " "
        << (d.landmark_seen[i] ? 1 : 0) << "\n";
}

void write_files(const SimulatedDataset& data, const std::string& g2o_path,
                 const std::string& tum_path, const std::string& landmarks_path) {
  auto write = [](const std::string& path, auto&& fn) {
    if (path.empty()) return;
    std::ofstream f(path);
    if (!f) throw std::runtime_error(path + ": cannot open for writing");
    fn(f);
    f.flush();
    if (!f) throw std::runtime_error(path + ": write failed");
  };
  write(g2o_path, [&](std::ostream& o) { write_g2o(o, data); });
  write(tum_path, [&](std::ostream& o) { write_tum(o, data); });
  write(landmarks_path, [&](std::ostream& o) { write_landmarks(o, data); });
}

MeasurementGraph to_graph(const SimulatedDataset& d) {
  MeasurementGraph g;
  // Same interleaving as the g2o file, so compact indices match reading it back.
  std::size_t li = 0;
  const auto& lms = d.landmark_measurements;
  for (const PoseMeasurement& m : d.pose_measurements) {
    while (li < lms.size() && lms[li].pose <= m.to - 1) g.add_landmark_measurement(lms[li++]);
    g.add_pose_measurement(m);
  }
  while (li < lms.size()) g.add_landmark_measurement(lms[li++]);
  return g;
}

}  // namespace cplslam::replay
