// Synthetic data for the benchmark: the paper's four arm tasks as noisy parametric
// demonstrations in the 8-D state, and a SARCOS-shaped inverse-dynamics set (21 -> 7).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "protocol/arm_features.hpp"

namespace ilogmr::bench {

struct Dataset {
  int state_dim = 0, output_dim = 0;
  std::vector<double> x;         //!< n x state_dim
  std::vector<double> y;         //!< n x output_dim
  std::size_t demo_samples = 0;  //!< samples per demonstration (0: one demonstration, e.g. SARCOS)
  std::size_t size() const { return state_dim > 0 ? x.size() / static_cast<std::size_t>(state_dim) : 0; }
};

//! The hand's velocity [m/s] for task `task` (0..3) at `hand` given start and object; the
//! tasks are defined as vector fields so that a rollout can follow them.
inline std::array<double, 2> arm_task_velocity(int task, double phase, const double start[2], const double object[2]) {
  constexpr double kTwoPi = 6.283185307179586;
  switch (task) {
    case 0: {  // reach: straight towards the object, slowing down
      const double k = 1.0 - phase;
      return {(object[0] - start[0]) * k * 2.0, (object[1] - start[1]) * k * 2.0};
    }
    case 1:  // S from the start
      return {0.15 * kTwoPi * std::cos(kTwoPi * phase), -0.3};
    case 2:  // circle around the object
      return {-0.2 * kTwoPi * std::sin(kTwoPi * phase), 0.2 * kTwoPi * std::cos(kTwoPi * phase)};
    default:  // big rounded square relative to the robot
      return {0.4 * kTwoPi * std::cos(kTwoPi * phase) * std::abs(std::cos(kTwoPi * phase)),
              0.4 * kTwoPi * std::sin(kTwoPi * phase) * std::abs(std::sin(kTwoPi * phase))};
  }
}

//! One demonstration: `steps` samples of task `task` (integrated with noise), appended to d.
inline void arm_demo(Dataset& d, int task, int steps, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::normal_distribution<double> noise(0.0, 0.01);
  const double corner[4][2] = {{-0.6, 0.6}, {0.6, 0.6}, {-0.6, -0.6}, {0.6, -0.6}};
  double start[2] = {u(rng), u(rng)};
  const double object[2] = {corner[task][0] + 0.5 * u(rng), corner[task][1] + 0.5 * u(rng)};
  double hand[2] = {start[0], start[1]};
  if (task == 2) {  // the circle starts on its rim, to the right of the object
    hand[0] = object[0] + 0.2;
    hand[1] = object[1];
  } else if (task == 3) {  // the square is fixed relative to the robot
    hand[0] = 0.1 + 0.1 * u(rng);
    hand[1] = -0.1 + 0.1 * u(rng);
  }
  if (task >= 2) {
    start[0] = hand[0];
    start[1] = hand[1];
  }
  const double dt = 1.0 / steps;
  for (int i = 0; i < steps; ++i) {
    const double phase = i * dt;
    auto v = arm_task_velocity(task, phase, start, object);
    v[0] += noise(rng);
    v[1] += noise(rng);
    const auto s = arm::make_state(hand, start, object);
    d.x.insert(d.x.end(), s.begin(), s.end());
    d.y.insert(d.y.end(), v.begin(), v.end());
    hand[0] += v[0] * dt;
    hand[1] += v[1] * dt;
  }
}

//! 20 demonstrations (5 per task) of `steps` samples each.
inline Dataset arm_dataset(int steps, std::uint64_t seed) {
  Dataset d;
  d.state_dim = arm::kStateDim;
  d.output_dim = arm::kOutputDim;
  d.demo_samples = static_cast<std::size_t>(steps);
  std::mt19937_64 rng(seed);
  for (int rep = 0; rep < 5; ++rep)
    for (int task = 0; task < 4; ++task) arm_demo(d, task, steps, rng);
  return d;
}

//! One held-out demonstration per task (different random scenes).
inline Dataset arm_heldout(int steps, std::uint64_t seed) {
  Dataset d;
  d.state_dim = arm::kStateDim;
  d.output_dim = arm::kOutputDim;
  std::mt19937_64 rng(seed);
  for (int task = 0; task < 4; ++task) arm_demo(d, task, steps, rng);
  return d;
}

//! A 7-joint inverse-dynamics-like map: tau = M(q) qdd + c(q, qd) + g(q), sampled at 100 Hz
//! along smooth trajectories (sums of sinusoids), like SARCOS (21 inputs, 7 outputs). The
//! trajectories are variations (+-5 % amplitude, +-2 % frequency, small phase shifts) of 8
//! fixed rhythmic base movements (harmonics of one frequency per movement), so sets drawn
//! with different seeds lie near each other, as the GPML SARCOS test rows lie near the
//! training rows.
inline Dataset sarcos_like(std::size_t samples, std::uint64_t seed) {
  constexpr int J = 7, H = 3, kBases = 8;
  Dataset d;
  d.state_dim = 3 * J;
  d.output_dim = J;
  double BA[kBases][J][H], BW[kBases][J][H], BP[kBases][J][H];
  std::mt19937_64 base_rng(0x5a3c05);  // the base movements are the same for every seed
  std::uniform_real_distribution<double> amp(0.1, 0.8), freq(0.2, 1.5), ph(0.0, 6.283185307179586);
  for (int b = 0; b < kBases; ++b) {
    const double omega = 2.0 * freq(base_rng);
    for (int j = 0; j < J; ++j)
      for (int h = 0; h < H; ++h)
        BA[b][j][h] = amp(base_rng) / (h + 1), BW[b][j][h] = omega * (h + 1), BP[b][j][h] = ph(base_rng);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> var(0.95, 1.05), fvar(0.98, 1.02), shift(-0.1, 0.1), t0d(0.0, 100.0);
  const std::size_t per_traj = 1000;
  int traj = 0;
  while (d.size() < samples) {
    const int b = traj++ % kBases;
    double A[J][H], W[J][H], P[J][H];
    for (int j = 0; j < J; ++j)
      for (int h = 0; h < H; ++h)
        A[j][h] = BA[b][j][h] * var(rng), W[j][h] = BW[b][j][h] * fvar(rng), P[j][h] = BP[b][j][h] + shift(rng);
    const double start = t0d(rng);
    for (std::size_t s = 0; s < per_traj && d.size() < samples; ++s) {
      const double t = start + 0.01 * static_cast<double>(s);
      double q[J], qd[J], qdd[J];
      for (int j = 0; j < J; ++j) {
        q[j] = qd[j] = qdd[j] = 0.0;
        for (int h = 0; h < H; ++h) {
          const double a = W[j][h] * t + P[j][h];
          q[j] += A[j][h] * std::sin(a);
          qd[j] += A[j][h] * W[j][h] * std::cos(a);
          qdd[j] -= A[j][h] * W[j][h] * W[j][h] * std::sin(a);
        }
      }
      for (int j = 0; j < J; ++j) d.x.push_back(q[j]);
      for (int j = 0; j < J; ++j) d.x.push_back(qd[j]);
      for (int j = 0; j < J; ++j) d.x.push_back(qdd[j]);
      for (int i = 0; i < J; ++i) {
        double tau = 9.81 * (1.5 - 0.2 * i) * std::sin(q[i] + (i > 0 ? q[i - 1] : 0.0));  // gravity
        for (int j = 0; j < J; ++j) {
          const double mij =
              (i == j ? 1.0 + 0.3 * std::cos(q[i]) : 0.15 * std::cos(q[i] - q[j])) / (1 + 0.2 * std::max(i, j));
          tau += mij * qdd[j];
        }
        tau += 0.2 * qd[i] * std::abs(qd[i]) + 0.05 * std::sin(q[i]) * qd[(i + 1) % J] * qd[i];  // friction, coupling
        d.y.push_back(tau);
      }
    }
  }
  return d;
}

}  // namespace ilogmr::bench
