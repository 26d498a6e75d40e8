// 01_synthetic: teach ILO-GMR two tasks from demonstrations, without labels, and reproduce them.
//
// The state is the paper's 8-D arm state (hand relative to start, robot and object; object
// relative to robot) and the output the hand's 2-D velocity. Task "reach" (object in the
// upper left): go to the object. Task "S" (object in the upper right): draw an S from the
// start. Three demonstrations each go into one model; the object's position alone tells the
// tasks apart. Then both tasks are reproduced in closed loop from new scenes.
#include <cmath>
#include <cstdio>
#include <random>

#include "ilogmr/model.hpp"
#include "protocol/arm_features.hpp"

namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr int kSteps = 200;  // samples per demonstration (1 s at 200 Hz)

// The demonstrator's velocity [m/s] for a task at phase s in [0, 1).
void demo_velocity(int task, double s, const double hand[2], const double object[2], double v[2]) {
  if (task == 0) {  // reach: proportional to the remaining offset
    v[0] = 4.0 * (object[0] - hand[0]);
    v[1] = 4.0 * (object[1] - hand[1]);
  } else {  // S: 0.15 m wide, 0.3 m tall
    v[0] = 0.15 * kTwoPi * std::cos(kTwoPi * s);
    v[1] = -0.3;
  }
}

void scene(int task, std::mt19937_64& rng, double start[2], double object[2]) {
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  start[0] = u(rng);
  start[1] = u(rng);
  object[0] = (task == 0 ? -0.5 : 0.5) + u(rng);
  object[1] = 0.5 + u(rng);
}

}  // namespace

int main() {
  // The arm's model (arm::model_options): its 8-D state, the paper's framings {start, object},
  // {robot, object}, {object, object}, N = 500, M = 3, context gating and the stable end.
  const ilogmr::Options options = ilogmr::arm::model_options();
  ilogmr::Model model(options);

  std::mt19937_64 rng(1);
  std::normal_distribution<double> jitter(0.0, 0.002);
  for (int demo = 0; demo < 6; ++demo) {  // alternate tasks, never labelled
    const int task = demo % 2;
    double start[2], object[2];
    scene(task, rng, start, object);
    double hand[2] = {start[0], start[1]};
    for (int i = 0; i < kSteps; ++i) {
      double v[2];
      demo_velocity(task, static_cast<double>(i) / kSteps, hand, object, v);
      const auto x = ilogmr::arm::make_state(hand, start, object);
      if (model.insert(x.data(), v) != ilogmr::Status::kOk) return 1;
      hand[0] += v[0] / kSteps + jitter(rng);
      hand[1] += v[1] / kSteps + jitter(rng);
    }
  }
  std::printf("taught %zu samples from 6 demonstrations of 2 tasks\n", model.size());

  const char* names[2] = {"reach", "S"};
  for (int task = 0; task < 2; ++task) {
    double start[2], object[2];
    scene(task, rng, start, object);
    double hand[2] = {start[0], start[1]}, ideal[2] = {start[0], start[1]};
    double weight[3] = {0, 0, 0}, mean_us = 0.0;
    ilogmr::Prediction p;
    for (int i = 0; i < kSteps; ++i) {  // closed loop: x_{t+1} = x_t + v * dt
      const auto x = ilogmr::arm::make_state(hand, start, object);
      if (model.predict(x.data(), p) != ilogmr::Status::kOk) return 1;
      for (int f = 0; f < 3; ++f) weight[f] += p.framings[f].weight / kSteps;
      mean_us += p.compute_us / kSteps;
      double v[2];
      demo_velocity(task, static_cast<double>(i) / kSteps, ideal, object, v);
      ideal[0] += v[0] / kSteps;
      ideal[1] += v[1] / kSteps;
      hand[0] += p.mean[0] / kSteps;
      hand[1] += p.mean[1] / kSteps;
    }
    std::printf(
        "%-5s from a new scene: end (%+.3f, %+.3f) m, demonstrated end (%+.3f, %+.3f) m, "
        "mean framing weights start/robot/object %.2f/%.2f/%.2f, mean predict %.0f us\n",
        names[task], hand[0], hand[1], ideal[0], ideal[1], weight[0], weight[1], weight[2], mean_us);
  }
  return 0;
}
