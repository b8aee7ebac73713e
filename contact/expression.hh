// Scalar and vector data given by the user: a constant or a formula in the
// coordinates x, y, z (and the time t, 0 unless given), parsed with muParser.
//
// Used for Dirichlet values, tractions, body forces and sources read from
// parameter files. A constant costs no parser call; a formula costs one
// muParser evaluation (bytecode, ~50-100 ns).
//
// Limitations: evaluation writes the parser's variables, so one Expression
// object must not be evaluated from two threads at once — give each thread
// its own copy (copies are independent and re-parse the text).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace cmg::contact {

class Expression {
 public:
  /// The constant 0.
  Expression();
  /// A constant (implicit on purpose: `value = {1.0, {}, {}}` reads naturally).
  Expression(double value);                                          // NOLINT(google-explicit-constructor)
  Expression(int value) : Expression(static_cast<double>(value)) {}  // NOLINT: else 0 is ambiguous
  /// A muParser formula in x, y, z, t. Throws std::runtime_error naming the
  /// text and muParser's message if it does not parse (the caller adds the
  /// file and line). A formula without variables is folded to a constant.
  explicit Expression(const std::string& text);
  explicit Expression(const char* text) : Expression(std::string(text)) {}

  Expression(const Expression& other);
  Expression& operator=(const Expression& other);
  Expression(Expression&&) noexcept;
  Expression& operator=(Expression&&) noexcept;
  ~Expression();

  double operator()(double x, double y, double z) const { return (*this)(x, y, z, 0.0); }
  double operator()(double x, double y, double z, double t) const { return parser_ ? evaluate(x, y, z, t) : value_; }

  bool is_constant() const { return !parser_; }
  /// The constant value (only meaningful if is_constant()).
  double constant_value() const { return value_; }
  /// The text it was made from ("" for a number given as a double).
  const std::string& text() const { return text_; }
  /// Whether the formula uses t (callers may skip re-evaluation otherwise).
  bool depends_on_time() const { return uses_time_; }

 private:
  struct Parser;  // muParser stays out of this header
  double evaluate(double x, double y, double z, double t) const;
  void parse();

  std::string text_;
  double value_ = 0.0;
  bool uses_time_ = false;
  std::unique_ptr<Parser> parser_;  // null for constants
};

/// Three components x, y, z; those not given are the constant 0 (so a 2D
/// problem simply leaves z alone).
class VectorExpression {
 public:
  VectorExpression() = default;
  /// At most 3 components, else std::runtime_error.
  VectorExpression(std::initializer_list<Expression> components);
  explicit VectorExpression(const std::vector<std::string>& components);

  const Expression& operator[](int i) const { return c_[i]; }
  Expression& operator[](int i) { return c_[i]; }
  std::array<double, 3> operator()(double x, double y, double z, double t = 0.0) const {
    return {c_[0](x, y, z, t), c_[1](x, y, z, t), c_[2](x, y, z, t)};
  }
  bool is_constant() const;
  /// True if every component is the constant 0 (lets assembly skip a loop).
  bool is_zero() const;

 private:
  std::array<Expression, 3> c_;
};

}  // namespace cmg::contact
