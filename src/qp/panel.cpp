#include "qp/panel.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <stdexcept>
#include <string>

namespace frugal::qp {
namespace {

using Column = Eigen::Matrix<double, 8, 1>;

// P whole 8-row blocks and a tail of T < 8 rows (its own fixed-size accumulator, so that every n is
// served by the same register-blocked loop: a 74-row product costs what its rows cost).
template <int P, int T>
void columns(int depth, int cols, const double* A, Eigen::Index lda, PanelOperand B, KRange range, double sign,
             const double* init, Eigen::Index ldi, double* out, Eigen::Index ldo) {
  using Tail = Eigen::Matrix<double, T == 0 ? 1 : T, 1>;
  for (int c = 0; c < cols; ++c) {
    Column acc[P == 0 ? 1 : P];
    Tail tail;
    if (init) {
      for (int b = 0; b < P; ++b) acc[b] = Eigen::Map<const Column>(init + c * ldi + 8 * b);
      if constexpr (T > 0) tail = Eigen::Map<const Tail>(init + c * ldi + 8 * P);
    } else {
      for (int b = 0; b < P; ++b) acc[b].setZero();
      if constexpr (T > 0) tail.setZero();
    }
    const int k0 = range == KRange::From ? std::min(c, depth) : 0;
    const int k1 = range == KRange::UpTo ? std::min(c + 1, depth) : depth;
    const double* bc = B.data + c * B.stride_c;
    for (int k = k0; k < k1; ++k) {
      const double s = sign * bc[k * B.stride_k];
      const double* a = A + k * lda;
      for (int b = 0; b < P; ++b) acc[b] += Eigen::Map<const Column>(a + 8 * b) * s;
      if constexpr (T > 0) tail += Eigen::Map<const Tail>(a + 8 * P) * s;
    }
    for (int b = 0; b < P; ++b) Eigen::Map<Column>(out + c * ldo + 8 * b) = acc[b];
    if constexpr (T > 0) Eigen::Map<Tail>(out + c * ldo + 8 * P) = tail;
  }
}

using Columns = void (*)(int, int, const double*, Eigen::Index, PanelOperand, KRange, double, const double*,
                        Eigen::Index, double*, Eigen::Index);
// Entry r − 1 serves r rows.
template <std::size_t... I>
constexpr std::array<Columns, sizeof...(I)> columns_table(std::index_sequence<I...>) {
  return {&columns<static_cast<int>(I + 1) / 8, static_cast<int>(I + 1) % 8>...};
}
constexpr auto kColumns = columns_table(std::make_index_sequence<kMaxPanelRows>{});

}  // namespace

void panel_product(int rows, int depth, int cols, const double* A, Eigen::Index lda, PanelOperand B, KRange range,
                   double sign, const double* init, Eigen::Index ldi, double* out, Eigen::Index ldo) {
  if (rows <= 0 || rows > kMaxPanelRows || depth < 0 || cols < 0)
    throw std::invalid_argument("frugal::qp::panel_product: rows must be in [1, " + std::to_string(kMaxPanelRows) +
                                "], got " + std::to_string(rows));
  kColumns[rows - 1](depth, cols, A, lda, B, range, sign, init, ldi, out, ldo);
}

}  // namespace frugal::qp
