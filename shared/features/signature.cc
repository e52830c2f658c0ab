#include "shared/features/signature.h"

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include "shared/util/error.h"
#include "shared/util/random.h"

namespace bimodal {
namespace {

constexpr int kDims = 128;
constexpr int kMaxWordBits = 16;
// A fixed centre for every frame: the unit vector with equal components.
const float kCentre = 1.0f / std::sqrt(128.0f);
constexpr uint64_t kProjectionSeed = 0x5349465457524453ULL;  // fixed: part of the format

// Fixed Gaussian projections, kMaxWordBits x 128, the same in every build.
const std::vector<std::array<float, kDims>>& Projections() {
  static const std::vector<std::array<float, kDims>> projections = [] {
    Random random(kProjectionSeed);
    std::vector<std::array<float, kDims>> p(kMaxWordBits);
    for (auto& row : p) {
      for (float& v : row) v = static_cast<float>(random.Normal(0.0, 1.0));
    }
    return p;
  }();
  return projections;
}

void SetBit(uint8_t* code, int bit) { code[bit / 8] |= static_cast<uint8_t>(1u << (bit % 8)); }

// Hamming distance of two byte strings of length n, 8 bytes at a time.
int Hamming(const uint8_t* a, const uint8_t* b, size_t n) {
  int distance = 0;
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    uint64_t x = 0, y = 0;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    distance += static_cast<int>(std::bitset<64>(x ^ y).count());
  }
  for (; i < n; ++i) distance += static_cast<int>(std::bitset<8>(a[i] ^ b[i]).count());
  return distance;
}

}  // namespace

const char* SignatureKindName(SignatureKind kind) {
  return kind == SignatureKind::kGist ? "gist" : "words";
}

SignatureKind ParseSignatureKind(const std::string& name) {
  if (name == "words") return SignatureKind::kWords;
  if (name == "gist") return SignatureKind::kGist;
  throw ConfigError("signature kind must be 'words' or 'gist', got '" + name + "'");
}

void SignatureOptions::Check() const {
  CheckOption(kind == SignatureKind::kWords || kind == SignatureKind::kGist,
              "signature kind must be words or gist");
  CheckOption(word_bits >= 3 && word_bits <= kMaxWordBits,
              "signature word_bits must be in [3, 16]");
}

int SignatureOptions::BytesPerCell() const {
  return kind == SignatureKind::kWords ? (1 << word_bits) / 8 : kDims / 8;
}

std::vector<uint8_t> ComputeSignature(const Features& features, int cells,
                                      const SignatureOptions& options) {
  options.Check();
  CheckOption(cells >= 1, "signature cells must be >= 1");
  const int bytes = options.BytesPerCell();
  std::vector<uint8_t> signature(static_cast<size_t>(cells) * bytes, 0);
  const auto n = static_cast<size_t>(features.descriptors.rows());
  if (n == 0) return signature;
  // Descriptors as unit vectors.
  std::vector<std::array<float, kDims>> unit(n);
  for (size_t i = 0; i < n; ++i) {
    for (int d = 0; d < kDims; ++d) {
      unit[i][d] = features.descriptors(static_cast<Eigen::Index>(i), d) / 512.0f;
    }
  }

  if (options.kind == SignatureKind::kWords) {
    const auto& projections = Projections();
    for (size_t i = 0; i < n; ++i) {
      int word = 0;
      for (int b = 0; b < options.word_bits; ++b) {
        double dot = 0.0;
        for (int d = 0; d < kDims; ++d) dot += projections[b][d] * (unit[i][d] - kCentre);
        word |= (dot > 0.0 ? 1 : 0) << b;
      }
      const int cell = std::min<int>(features.cells[i], cells - 1);
      SetBit(signature.data() + static_cast<size_t>(cell) * bytes, word);
    }
    return signature;
  }

  // kGist: per-cell mean descriptors against the median over cells.
  std::vector<std::array<double, kDims>> cell_mean(static_cast<size_t>(cells));
  std::vector<int> count(static_cast<size_t>(cells), 0);
  for (size_t i = 0; i < n; ++i) {
    const int cell = std::min<int>(features.cells[i], cells - 1);
    ++count[static_cast<size_t>(cell)];
    for (int d = 0; d < kDims; ++d) cell_mean[static_cast<size_t>(cell)][d] += unit[i][d];
  }
  for (size_t c = 0; c < cell_mean.size(); ++c) {
    for (double& v : cell_mean[c]) v = count[c] > 0 ? v / count[c] : 0.0;
  }
  std::vector<double> column(static_cast<size_t>(cells));
  for (int d = 0; d < kDims; ++d) {
    for (size_t c = 0; c < column.size(); ++c) column[c] = cell_mean[c][d];
    std::nth_element(column.begin(), column.begin() + cells / 2, column.end());
    const double median = column[static_cast<size_t>(cells / 2)];
    for (size_t c = 0; c < cell_mean.size(); ++c) {
      if (count[c] > 0 && cell_mean[c][d] > median) SetBit(signature.data() + c * bytes, d);
    }
  }
  return signature;
}

int SignatureDistance(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  CheckOption(a.size() == b.size(), "signatures of different sizes cannot be compared");
  return Hamming(a.data(), b.data(), a.size());
}

int SignatureDistanceUpToRotation(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b,
                                  int rows, int cols) {
  CheckOption(rows >= 1 && cols >= 1 && a.size() == b.size() &&
                  a.size() % static_cast<size_t>(rows * cols) == 0,
              "signatures of different sizes cannot be compared");
  const size_t bytes = a.size() / static_cast<size_t>(rows * cols);
  // b's cell that lands on a's cell (r, c) when b is turned by 0, 180, 90
  // and 270 degrees (the last two on a square grid only).
  const std::array<std::function<int(int, int)>, 4> turns = {
      [&](int r, int c) { return r * cols + c; },
      [&](int r, int c) { return (rows - 1 - r) * cols + (cols - 1 - c); },
      [&](int r, int c) { return (rows - 1 - c) * cols + r; },
      [&](int r, int c) { return c * cols + (cols - 1 - r); }};
  int best = std::numeric_limits<int>::max();
  for (size_t t = 0; t < (rows == cols ? 4u : 2u); ++t) {
    int distance = 0;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const size_t from_a = static_cast<size_t>(r * cols + c) * bytes;
        const size_t from_b = static_cast<size_t>(turns[t](r, c)) * bytes;
        distance += Hamming(a.data() + from_a, b.data() + from_b, bytes);
      }
    }
    best = std::min(best, distance);
  }
  return best;
}

int SignatureDistanceAnyCell(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b,
                             int cells) {
  CheckOption(a.size() == b.size() && cells >= 1 && a.size() % static_cast<size_t>(cells) == 0,
              "signatures of different sizes cannot be compared");
  const size_t bytes = a.size() / static_cast<size_t>(cells);
  int distance = 0;
  for (size_t k = 0; k < bytes; ++k) {
    uint8_t x = 0, y = 0;
    for (size_t c = 0; c < static_cast<size_t>(cells); ++c) {
      x |= a[c * bytes + k];
      y |= b[c * bytes + k];
    }
    distance += static_cast<int>(std::bitset<8>(x ^ y).count());
  }
  return distance;
}

}  // namespace bimodal
