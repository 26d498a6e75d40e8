// The C++ side of tests/python/test_bindings.py: runs a script of inserts and predictions on
// ilogmr::Model and prints every prediction's doubles exactly (hex floats, %a), so the test can
// check that the Python bindings give the same doubles.
//   predict_dump <script>
// Script lines (numbers in any strtod format, hex floats included):
//   options <state_dim> <output_dim> <num_neighbors> <num_components> <framings: "all" or "0,1;2,3">
//   s <x...> <y...>     insert one sample
//   q <x...>            predict; prints "p <mean...> <covariance...> <framings> (<prediction...> <error> <weight>)..."
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ilogmr/model.hpp"

namespace {

std::vector<std::vector<int>> parse_framings(const std::string& text) {
  std::vector<std::vector<int>> framings;
  if (text == "all") return framings;
  std::stringstream all(text);
  std::string one;
  while (std::getline(all, one, ';')) {
    std::vector<int> dims;
    std::stringstream fs(one);
    std::string d;
    while (std::getline(fs, d, ',')) dims.push_back(std::stoi(d));
    framings.push_back(dims);
  }
  return framings;
}

std::vector<double> read_doubles(std::istringstream& in, int n) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& d : v) {
    std::string word;
    if (!(in >> word)) throw std::runtime_error("short line");
    d = std::strtod(word.c_str(), nullptr);
  }
  return v;
}

void print_prediction(const ilogmr::Prediction& p, int out_dim) {
  std::printf("p");
  for (int i = 0; i < out_dim; ++i) std::printf(" %a", p.mean[i]);
  for (int i = 0; i < out_dim * out_dim; ++i) std::printf(" %a", p.covariance[i]);
  std::printf(" %d", p.num_framings);
  for (int f = 0; f < p.num_framings; ++f) {
    for (int i = 0; i < out_dim; ++i) std::printf(" %a", p.framings[f].prediction[i]);
    std::printf(" %a %a", p.framings[f].error, p.framings[f].weight);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: predict_dump <script>\n");
    return 2;
  }
  std::ifstream script(argv[1]);
  std::string line;
  ilogmr::Options opt;
  std::unique_ptr<ilogmr::Model> m;
  try {
    while (std::getline(script, line)) {
      std::istringstream in(line);
      std::string tag;
      in >> tag;
      if (tag == "options") {
        std::string framings;
        in >> opt.state_dim >> opt.output_dim >> opt.num_neighbors >> opt.num_components >> framings;
        opt.framings = parse_framings(framings);
        m = std::make_unique<ilogmr::Model>(opt);
      } else if (tag == "s" && m != nullptr) {
        const std::vector<double> x = read_doubles(in, opt.state_dim);
        const std::vector<double> y = read_doubles(in, opt.output_dim);
        if (m->insert(x.data(), y.data()) != ilogmr::Status::kOk) throw std::runtime_error("insert failed");
      } else if (tag == "q" && m != nullptr) {
        const std::vector<double> x = read_doubles(in, opt.state_dim);
        ilogmr::Prediction p;
        const ilogmr::Status s = m->predict(x.data(), p);
        if (s != ilogmr::Status::kOk) throw std::runtime_error(std::string("predict: ") + ilogmr::to_string(s));
        print_prediction(p, opt.output_dim);
      } else if (!tag.empty()) {
        throw std::runtime_error("bad line: " + line);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "predict_dump: %s\n", e.what());
    return 1;
  }
  return 0;
}
