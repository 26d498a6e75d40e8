// Uses ilogmr through its installed package only: learns y = (2 x0 - x1, x0 x1) on a grid and
// checks a prediction between the grid points. Exit 0 when the prediction is within 0.05 of the
// truth, 1 otherwise.
#include <cmath>
#include <cstdio>

#include "ilogmr/model.hpp"

int main() {
  ilogmr::Options opt;
  opt.state_dim = 2;
  opt.output_dim = 2;
  opt.num_neighbors = 60;
  ilogmr::Model model(opt);
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j <= 40; ++j) {
      const double x[2] = {i / 40.0, j / 40.0};
      const double y[2] = {2 * x[0] - x[1], x[0] * x[1]};
      if (model.insert(x, y) != ilogmr::Status::kOk) {
        std::fprintf(stderr, "consumer: insert failed\n");
        return 1;
      }
    }
  }
  const double q[2] = {0.3125, 0.6875};
  ilogmr::Prediction p;
  const ilogmr::Status s = model.predict(q, p);
  const double want[2] = {2 * q[0] - q[1], q[0] * q[1]};
  std::printf("consumer: status %s, %zu samples, predicted (%.4f, %.4f), truth (%.4f, %.4f)\n", ilogmr::to_string(s),
              model.size(), p.mean[0], p.mean[1], want[0], want[1]);
  const bool ok = s == ilogmr::Status::kOk && model.size() == 41u * 41u && std::fabs(p.mean[0] - want[0]) < 0.05 &&
                  std::fabs(p.mean[1] - want[1]) < 0.05;
  return ok ? 0 : 1;
}
