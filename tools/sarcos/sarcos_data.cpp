#include "sarcos_data.hpp"

#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace ilogmr::sarcos {

namespace {

// Whole file as text; zlib reads gzip and plain files alike.
std::string read_all(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const int got = gzread(f, buf, sizeof buf);
    if (got < 0) {
      int code = 0;
      const std::string msg = gzerror(f, &code);
      gzclose(f);
      throw std::runtime_error("cannot read " + path + ": " + msg);
    }
    if (got == 0) break;
    text.append(buf, static_cast<std::size_t>(got));
  }
  gzclose(f);
  return text;
}

}  // namespace

Dataset load_csv(const std::string& path) {
  const std::string text = read_all(path);
  Dataset data;
  data.values.reserve(text.size() / 8);
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++line_no;
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;  // blank line
    const char* p = line.c_str();
    for (int c = 0; c < kColumns; ++c) {
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      if (end == p || errno == ERANGE || !std::isfinite(v)) {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": column " + std::to_string(c + 1) +
                                 " is not a finite number");
      }
      data.values.push_back(v);
      p = end;
      while (*p == ' ' || *p == '\t') ++p;
      if (c + 1 < kColumns) {
        if (*p != ',') {
          throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected " + std::to_string(kColumns) +
                                   " columns, got " + std::to_string(c + 1));
        }
        ++p;
      }
    }
    if (*p != '\0') {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": more than " + std::to_string(kColumns) +
                               " columns");
    }
  }
  if (data.rows() == 0) throw std::runtime_error(path + ": no data rows");
  return data;
}

Range fold_range(std::size_t n, int k, int n_folds) {
  if (n_folds < 1 || k < 0 || k >= n_folds) throw std::invalid_argument("fold_range: bad fold index");
  const auto kk = static_cast<std::size_t>(k);
  const auto nf = static_cast<std::size_t>(n_folds);
  return Range{kk * n / nf, (kk + 1) * n / nf};
}

FoldScaler FoldScaler::fit(const Dataset& data, Range excluded) {
  FoldScaler s;
  std::array<double, kColumns> m2{};
  std::size_t count = 0;
  for (std::size_t i = 0; i < data.rows(); ++i) {
    if (i >= excluded.begin && i < excluded.end) continue;
    ++count;
    const double* r = data.row(i);
    for (int c = 0; c < kColumns; ++c) {  // Welford
      const double d = r[c] - s.mean[c];
      s.mean[c] += d / static_cast<double>(count);
      m2[c] += d * (r[c] - s.mean[c]);
    }
  }
  if (count == 0) throw std::invalid_argument("FoldScaler::fit: no training rows");
  for (int c = 0; c < kColumns; ++c) {
    const double sd = std::sqrt(m2[c] / static_cast<double>(count));
    s.stddev[c] = sd > 0.0 ? sd : 1.0;
  }
  return s;
}

void FoldScaler::standardize(const double* row, double* out) const {
  for (int c = 0; c < kColumns; ++c) out[c] = (row[c] - mean[c]) / stddev[c];
}

std::array<double, kOutputs> nmse(const double* pred, const Dataset& data, std::size_t first_row, std::size_t count) {
  std::array<double, kOutputs> out{};
  for (int j = 0; j < kOutputs; ++j) {
    double mean = 0.0;
    for (std::size_t i = 0; i < count; ++i) mean += data.row(first_row + i)[kInputs + j];
    mean /= static_cast<double>(count);
    double var = 0.0;
    double mse = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
      const double t = data.row(first_row + i)[kInputs + j];
      var += (t - mean) * (t - mean);
      const double e = pred[i * kOutputs + j] - t;
      mse += e * e;
    }
    out[j] = var > 0.0 ? mse / var : mse / static_cast<double>(count);
  }
  return out;
}

}  // namespace ilogmr::sarcos
