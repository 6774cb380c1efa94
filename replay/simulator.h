// The City / Tree simulator of Section VII of the CPL-SLAM paper.
//
// World: a grid of `grid_size` x `grid_size` squares of side `cell_size` (25 x 25 of 1 m
// in the paper). Grid nodes are the squares' corners, (i * cell, j * cell) for
// i, j in 0..grid_size. The robot starts at node (0, 0) facing +x and moves one
// cell per step along the grid lines (a rectilinear path), one pose per step. At
// every node it picks, uniformly at random, one of {straight on, turn left, turn
// right} among those that keep it inside the grid (a U-turn only if none does),
// and its heading at pose k is the direction of its next move.
//
//   City: a loop closure is added between the new pose k and each earlier pose j
//         (j < k - 1) at the same node, each with probability p_loop.
//   Tree: `num_landmarks` trees stand at the centres of distinct squares drawn at
//         random; the new pose sees every tree within `landmark_range` of it, each
//         with probability p_landmark.
// Both mechanisms may be combined (flags), the worlds only differ by defaults.
//
// Noise (Eq. 10 of the paper, with the paper's densities):
//   translation   c~ = c + e,  e ~ CN(0, 1/tau): circular complex normal,
//                 E|e|^2 = 1/tau, real and imaginary parts independent N(0, 1/(2 tau)).
//   rotation      z~ = z * exp(i t), t ~ vMF(1, kappa) whose density is
//                 proportional to exp(kappa (z + conj z)) = exp(2 kappa cos t):
//                 a von Mises angle of concentration 2 kappa.
//   landmarks     s~ = s + e,  e ~ CN(0, 1/nu), E|e|^2 = 1/nu.
// With these densities the core's objective
//   sum kappa |z_i z~_ij - z_j|^2 + tau |c_j - c_i - z_i c~_ij|^2 + nu |...|^2
// is exactly the negative log-likelihood (up to a constant), i.e. (MLE) is the
// maximum-likelihood estimate.
//
// Relation between the requested RMSEs and the weights (exact, not small-noise):
//   sigma_t^2 = E|e_c|^2 = 1/tau          => tau = 1 / sigma_t^2
//   sigma_l^2 = E|e_s|^2 = 1/nu           => nu  = 1 / sigma_l^2
//   sigma_R^2 = E[t^2], t von Mises(2 kappa) on (-pi, pi]
//               => kappa = k / 2 with k solving angular_mean_square(k) = sigma_R^2
//               (for small sigma_R, k ~ 1/sigma_R^2, so kappa ~ 1 / (2 sigma_R^2)).
// Any weight may be given directly instead (then its sigma is ignored).
//
// Information matrices written to g2o (and sent over LCM) are chosen so that the
// core's isotropic reduction (measurement.h: kappa = 2 I_tt,
// tau = 2 / trace(I_xy^-1), nu = 2 / trace(I^-1)) gives back exactly these weights:
//   pose:     I = diag(tau, tau, kappa / 2)   (g2o order xx xy xt yy yt tt)
//   landmark: I = diag(nu, nu)                (xx xy yy)
// Note that a tool reading I as a Gaussian inverse covariance in g2o's sense
// would see per-axis variance 1/tau, twice the true 1/(2 tau).
//
// Randomness: std::mt19937_64 seeded with `seed`, consumed only through the
// project's own samplers below, so a seed gives the same dataset on every platform
// (up to the last bits of libm's cos/log/sqrt).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cplslam/measurement.h"
#include "cplslam/measurement_graph.h"
#include "cplslam/pose2.h"

namespace cplslam::replay {

enum class World { City, Tree };

struct SimulatorConfig {
  World world = World::City;
  int grid_size = 25;        // squares per side
  double cell_size = 1.0;    // [m]
  std::size_t num_poses = 3000;      // n
  std::size_t num_landmarks = 0;     // n' (trees placed; only seen ones enter the graph)
  double p_loop = 0.1;               // p_C
  double p_landmark = 0.0;           // p_L
  double landmark_range = 1.0;       // [m] a tree is "nearby" within this distance
  double sigma_t = 0.15;             // [m]   translational RMSE
  double sigma_r = 0.05 * 3.14159265358979323846;  // [rad] angular RMSE
  double sigma_l = 0.05;             // [m]   landmark positional RMSE
  std::optional<double> tau, kappa, nu;  // direct weights, override the sigmas
  std::uint64_t seed = 1;

  // The paper's defaults: City (n = 3000, p_C = 0.1, sigma_t = 0.15 m,
  // sigma_R = 0.05 pi) and Tree (n = 5000, n' = 250, p_L = 0.2, sigma_t = 0.05 m,
  // sigma_R = 0.015 pi, sigma_l = 0.05 m, no loop closures).
  static SimulatorConfig defaults(World world);
};

struct NoiseWeights {
  double kappa = 0, tau = 0, nu = 0;
};

// Throws std::invalid_argument on a config that cannot be simulated (sizes,
// probabilities outside [0, 1], sigma_R >= pi / sqrt(3), non-positive sigma, ...).
void validate(const SimulatorConfig& config);
NoiseWeights weights_of(const SimulatorConfig& config);

struct SimulatedDataset {
  SimulatorConfig config;
  NoiseWeights weights;
  std::vector<Pose2> poses;       // ground truth, pose id = index
  std::vector<Point2> landmarks;  // ground truth of every tree, landmark id = index
  std::vector<bool> landmark_seen;
  // Measurements in the order they were generated, which is an online order:
  // at step k the odometry (k-1 -> k), then loop closures (j -> k, j ascending),
  // then landmark sightings (k -> l, l ascending).
  std::vector<PoseMeasurement> pose_measurements;
  std::vector<LandmarkMeasurement> landmark_measurements;
  std::size_t num_odometry = 0, num_loop_closures = 0;
};

SimulatedDataset simulate(const SimulatorConfig& config);

// Information matrices that encode the weights for the core's reduction.
std::array<double, 6> pose_information(const NoiseWeights& w);
std::array<double, 3> landmark_information(const NoiseWeights& w);

// Output. g2o: EDGE_SE2 / LANDMARK2 lines with 17 significant digits, preceded by
// '#' comment lines naming the configuration. TUM: "id x y 0 0 0 qz qw" per pose
// (timestamp = pose id, rotation about z). Landmarks: "id x y seen" per tree.
void write_g2o(std::ostream& out, const SimulatedDataset& data);
void write_tum(std::ostream& out, const SimulatedDataset& data);
void write_landmarks(std::ostream& out, const SimulatedDataset& data);
// Writes the three files; throws std::runtime_error naming a file that cannot be written.
void write_files(const SimulatedDataset& data, const std::string& g2o_path,
                 const std::string& tum_path, const std::string& landmarks_path);

// The dataset as the core's graph (measurements in generation order).
MeasurementGraph to_graph(const SimulatedDataset& data);

// Samplers (exposed for the statistical tests). All draw from a std::mt19937_64.
double uniform01(std::mt19937_64& rng);             // in [0, 1), 53 random bits
double standard_normal(std::mt19937_64& rng);       // Marsaglia polar method
Complex complex_normal(std::mt19937_64& rng, double mean_square);  // E|e|^2 = mean_square
// Von Mises angle on (-pi, pi] with density proportional to exp(k cos t)
// (Best & Fisher 1979 rejection sampler; uniform for k == 0).
double von_mises(std::mt19937_64& rng, double k);
// E[t^2] of that von Mises law (numerical quadrature), decreasing in k from pi^2/3.
double angular_mean_square(double k);
// Inverse of angular_mean_square: the k with E[t^2] = sigma^2 (0 < sigma < pi/sqrt 3).
double von_mises_concentration_for_rmse(double sigma);

std::string world_name(World world);
World parse_world(const std::string& name);  // "city" | "tree"; std::invalid_argument otherwise

}  // namespace cplslam::replay
