#include "contact/level_set_grid.hh"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace cmg::contact {
namespace {

using grid::Point;

// At most this many node values (8 GB of doubles).
constexpr std::uint64_t max_values = 1'000'000'000;

std::string str(const Point& p) { return fmt::format("({:g}, {:g}, {:g})", p[0], p[1], p[2]); }

// Why the cell counts are not usable, or "".
std::string check_cells(const std::array<int, 3>& cells) {
  if (cells[0] < 1 || cells[1] < 1 || cells[2] < 0)
    return fmt::format("cell counts must be nx >= 1, ny >= 1, nz >= 0 (nz = 0: 2D), got {} {} {}", cells[0], cells[1],
                       cells[2]);
  std::uint64_t n = 1;
  for (int d = 0; d < 3; ++d) {
    n *= std::uint64_t(cells[d]) + 1;  // each factor <= 2^31: no overflow before the check
    if (n > max_values) return fmt::format("more than {} node values", max_values);
  }
  return {};
}

// Why the box is not usable with these (valid) cell counts, or "".
std::string check_box(const Point& lower, const Point& upper, const std::array<int, 3>& cells) {
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(lower[d]) || !std::isfinite(upper[d])) return "the box corners must be finite";
  for (int d = 0; d < 3; ++d) {
    if (d == 2 && cells[2] == 0) {
      if (upper[2] != lower[2]) return "a 2D grid (nz = 0) needs upper z = lower z";
    } else if (!(upper[d] > lower[d])) {
      return fmt::format("upper {} must exceed lower {} in every direction", str(upper), str(lower));
    } else if (const double h = (upper[d] - lower[d]) / cells[d]; !(std::isfinite(h) && h > 0)) {
      return fmt::format("the cell size {:g} in direction {} is not a positive finite number", h, "xyz"[d]);
    }
  }
  return {};
}

std::size_t n_values(const std::array<int, 3>& c) {
  return (std::size_t(c[0]) + 1) * (std::size_t(c[1]) + 1) * (std::size_t(c[2]) + 1);
}

// Line-oriented reader that knows where it is, for "path:line: ..." errors.
class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw std::runtime_error(path + ": cannot open level-set file");
  }
  bool next_line() {
    if (!std::getline(in_, line_)) {
      if (in_.bad()) fail("read error");
      return false;
    }
    ++number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    pos_ = 0;
    return true;
  }
  [[noreturn]] void fail(const std::string& what, int line = 0) const {
    throw std::runtime_error(fmt::format("{}:{}: {}", path_, line > 0 ? line : std::max(number_, 1), what));
  }
  int line_number() const { return number_; }
  // The next whitespace-separated token of the current line ("" at its end).
  std::string_view token() {
    const std::string_view l(line_);
    const auto b = l.find_first_not_of(" \t", pos_);
    if (b == std::string_view::npos) return pos_ = l.size(), std::string_view{};
    auto e = l.find_first_of(" \t", b);
    if (e == std::string_view::npos) e = l.size();
    pos_ = e;
    return l.substr(b, e - b);
  }
  template <class T>
  T number(std::string_view what) {
    const auto t = token();
    if (t.empty()) fail(fmt::format("missing {}", what));
    T v{};
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size()) fail(fmt::format("malformed {} '{}'", what, t));
    if constexpr (std::is_floating_point_v<T>)
      if (!std::isfinite(v)) fail(fmt::format("non-finite {} '{}'", what, t));
    return v;
  }
  void end_of_line() {
    const auto t = token();
    if (!t.empty()) fail(fmt::format("unexpected '{}' at the end of the line", t));
  }
  // "keyword a b c" on its own line.
  template <class T>
  std::array<T, 3> triple(std::string_view keyword) {
    if (!next_line()) fail(fmt::format("missing line '{} ...'", keyword));
    if (token() != keyword) fail(fmt::format("expected '{} ...'", keyword));
    std::array<T, 3> v;
    for (int d = 0; d < 3; ++d) v[d] = number<T>(fmt::format("{} {}", keyword, "xyz"[d]));
    end_of_line();
    return v;
  }
  const std::string& line() const { return line_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::string line_;
  std::size_t pos_ = 0;
  int number_ = 0;
};

}  // namespace

LevelSetGridObstacle::LevelSetGridObstacle(const Point& lower, const Point& upper, const std::array<int, 3>& cells,
                                           std::vector<double> values, std::string origin)
    : lower_(lower), upper_(upper), h_{}, cells_(cells), values_(std::move(values)), origin_(std::move(origin)) {
  for (int d = 0; d < 3; ++d) h_[d] = cells_[d] > 0 ? (upper_[d] - lower_[d]) / cells_[d] : 0.0;
}

LevelSetGridObstacle::LevelSetGridObstacle(const Obstacle& source, const Point& lower, const Point& upper,
                                           const std::array<int, 3>& cells)
    : LevelSetGridObstacle(lower, upper, cells, {}, "sampled from " + source.describe()) {
  auto why = check_cells(cells);
  if (why.empty()) why = check_box(lower, upper, cells);
  if (!why.empty()) throw std::invalid_argument("level-set grid: " + why);
  values_.reserve(n_values(cells));
  auto coordinate = [&](int d, int i) { return i == cells[d] ? upper[d] : lower[d] + h_[d] * i; };
  for (int k = 0; k <= cells[2]; ++k)
    for (int j = 0; j <= cells[1]; ++j)
      for (int i = 0; i <= cells[0]; ++i) {
        const Point x{coordinate(0, i), coordinate(1, j), cells[2] > 0 ? coordinate(2, k) : lower[2]};
        const double v = source.distance(x);
        if (!std::isfinite(v))
          throw std::invalid_argument(
              fmt::format("level-set grid: {} has the non-finite distance {} at {}", source.describe(), v, str(x)));
        values_.push_back(v);
      }
}

LevelSetGridObstacle LevelSetGridObstacle::read(const std::string& path) {
  Reader r(path);
  if (!r.next_line() || r.line() != "contactmg-level-set 1") r.fail("expected the header 'contactmg-level-set 1'");
  const auto lower = r.triple<double>("lower");
  const auto upper = r.triple<double>("upper");
  const int upper_line = r.line_number();
  const auto cells = r.triple<int>("cells");
  if (const auto why = check_cells(cells); !why.empty()) r.fail(why);
  if (const auto why = check_box(lower, upper, cells); !why.empty()) r.fail(why, upper_line);
  const std::size_t n = n_values(cells);
  std::vector<double> values;
  values.reserve(std::min<std::size_t>(n, 1 << 20));  // the header may lie about the size
  while (r.next_line())
    for (;;) {
      const auto t = r.token();
      if (t.empty()) break;
      if (values.size() == n)
        r.fail(fmt::format("more than the {} values of {}x{}x{} cells", n, cells[0], cells[1], cells[2]));
      double v = 0;
      const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
      if (ec != std::errc() || end != t.data() + t.size()) r.fail(fmt::format("malformed value '{}'", t));
      if (!std::isfinite(v)) r.fail(fmt::format("non-finite value '{}'", t));
      values.push_back(v);
    }
  if (values.size() != n) r.fail(fmt::format("{} values, expected (nx+1)(ny+1)(nz+1) = {}", values.size(), n));
  return LevelSetGridObstacle(lower, upper, cells, std::move(values), "read from " + path);
}

void LevelSetGridObstacle::write(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open level-set file for writing");
  out << "contactmg-level-set 1\n"
      << fmt::format("lower {} {} {}\nupper {} {} {}\ncells {} {} {}\n", lower_[0], lower_[1], lower_[2], upper_[0],
                     upper_[1], upper_[2], cells_[0], cells_[1], cells_[2]);
  // fmt's "{}" is the shortest representation that reads back identically.
  const std::size_t row = std::size_t(cells_[0]) + 1;
  std::string line;
  for (std::size_t r = 0; r < values_.size(); r += row) {
    line.clear();
    for (std::size_t i = 0; i < row; ++i)
      fmt::format_to(std::back_inserter(line), "{}{}", i ? " " : "", values_[r + i]);
    line += '\n';
    out << line;
  }
  out.close();
  if (!out) throw std::runtime_error(path + ": error writing level-set file");
}

void LevelSetGridObstacle::evaluate(const Point& x, double* value, Point* gradient) const {
  const int dims = cells_[2] > 0 ? 3 : 2;
  for (int d = 0; d < dims; ++d)
    if (!std::isfinite(x[d])) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      if (value) *value = nan;
      if (gradient) *gradient = {nan, nan, nan};
      return;
    }
  Point away{0, 0, 0};
  std::array<int, 3> cell{0, 0, 0};
  std::array<double, 3> t{0, 0, 0};
  for (int d = 0; d < dims; ++d) {
    const double xc = std::clamp(x[d], lower_[d], upper_[d]);
    away[d] = x[d] - xc;
    double s = (xc - lower_[d]) / h_[d];                // in [0, n] up to rounding
    s = s >= 0 ? std::min(s, double(cells_[d])) : 0.0;  // so that the conversion below is defined
    cell[d] = std::clamp(static_cast<int>(std::floor(s)), 0, cells_[d] - 1);
    t[d] = std::clamp(s - cell[d], 0.0, 1.0);
  }
  const std::size_t sy = std::size_t(cells_[0]) + 1, sz = sy * (std::size_t(cells_[1]) + 1);
  const std::size_t base = cell[0] + sy * cell[1] + sz * cell[2];
  double v = 0;
  Point g{0, 0, 0};
  for (int corner = 0; corner < (1 << dims); ++corner) {
    std::array<double, 3> w{1, 1, 1}, dw{0, 0, 0};  // 1D hat values and slopes per direction
    for (int d = 0; d < dims; ++d) {
      const bool hi = (corner >> d) & 1;
      w[d] = hi ? t[d] : 1 - t[d];
      dw[d] = hi ? 1.0 : -1.0;
    }
    const double f = values_[base + ((corner & 1) ? 1 : 0) + ((corner & 2) ? sy : 0) + ((corner & 4) ? sz : 0)];
    v += w[0] * w[1] * w[2] * f;
    g[0] += dw[0] * w[1] * w[2] * f;
    g[1] += w[0] * dw[1] * w[2] * f;
    g[2] += w[0] * w[1] * dw[2] * f;
  }
  const double outside = std::sqrt(away[0] * away[0] + away[1] * away[1] + away[2] * away[2]);
  for (int d = 0; d < 3; ++d) {
    g[d] = d < dims && away[d] == 0 ? g[d] / h_[d] : 0.0;  // clamped directions: d_h(x̂) does not vary
    if (outside > 0) g[d] += away[d] / outside;
  }
  if (value) *value = v + outside;
  if (gradient) *gradient = g;
}

double LevelSetGridObstacle::distance(const Point& x) const {
  double v;
  evaluate(x, &v, nullptr);
  return v;
}

Point LevelSetGridObstacle::gradient(const Point& x) const {
  Point g;
  evaluate(x, nullptr, &g);
  return g;
}

std::string LevelSetGridObstacle::describe() const {
  return fmt::format("level-set grid {}x{}x{} on {}–{} {}", cells_[0], cells_[1], cells_[2], str(lower_), str(upper_),
                     origin_);
}

}  // namespace cmg::contact
